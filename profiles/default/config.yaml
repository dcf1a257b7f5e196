# The workflow's default profile, found by Snakemake beside the top-level Snakefile:
# two cores and the greedy scheduler (the default ILP scheduler needs a solver binary).
cores: 2
scheduler: greedy
rerun-incomplete: true
