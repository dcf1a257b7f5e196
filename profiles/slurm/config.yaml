# The workflow on a SLURM cluster, through snakemake-executor-plugin-slurm
# (`pip install -e ".[slurm]"`). Give it as the workflow profile, in place of
# profiles/default (a workflow profile takes precedence over a --profile):
#
#   snakemake --workflow-profile profiles/slurm
#   snakemake --workflow-profile profiles/slurm results/monte_carlo/fp2_mz2_30.nc
#
# and the cluster's partition and account, if it needs them, on the command line, e.g.
# `--default-resources slurm_partition=short slurm_account=proj42 runtime=60 mem_mb=2000`
# (a command-line --default-resources replaces the list below as a whole).
#
# Every job of the workflow becomes one SLURM job of one task. A study job gets as many
# CPUs as its `threads` (1 unless `--set-threads run_study=N` or run_chunk=N); the Monte
# Carlo is split into `chunks` jobs (config/config.yaml), which run side by side on as
# many nodes as the cluster grants. The job server of local runs is not used: each job
# imports the package itself. Results, logs and the Numba cache of the compiled drivers
# (beside the package's sources) must be on a file system the nodes share.
executor: slurm
jobs: 100
scheduler: greedy
rerun-incomplete: true
# Output files appear on a shared file system with a delay.
latency-wait: 30
default-resources:
  runtime: 60
  mem_mb: 2000
quiet: [rules, progress]
