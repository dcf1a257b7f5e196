# The workflow's default profile, found by Snakemake beside the top-level Snakefile:
# two cores and the greedy scheduler (the default ILP scheduler needs a solver binary).
# `jobs`, not `cores`: Snakemake 9 given both (`cores` here and `-j2` on the command line)
# stops counting the jobs' threads against the cores, and would run two 2-thread jobs at
# once on two cores; with `jobs` alone, `-jN` is N cores in all.
jobs: 2
scheduler: greedy
rerun-incomplete: true
# The console shows one screen (the run's header) and then one line per job: the job's
# own result line (its standard output) and the notices on its standard error (kernels
# compiled or loaded, warnings, errors with the path of the job's log). Snakemake's
# per-job blocks and step counts are left out; any --quiet on the command line replaces
# this, e.g. `snakemake -j2 --quiet host` shows them again, `-n -p --quiet host` lists
# the jobs and their commands.
quiet: [rules, progress]
