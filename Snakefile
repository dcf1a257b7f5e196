# dualspin: reproduce Chen, Wang & Yang (2025), Aerospace 12(8) 675, from the model up.
#
#   snakemake -j2                            everything (results/, reports/) for config/config.yaml
#   snakemake -j2 --configfile my.yaml       the cases of my.yaml, in place of config/config.yaml
#   snakemake -j2 --configfile a.yaml b.yaml a.yaml and b.yaml merged, b.yaml's values winning
#   snakemake -j4 --set-threads run_study=4  four threads for each study job (default 1)
#   snakemake --report reports/snakemake-report.html
#
# The science lives in config/config.yaml; every job writes one NetCDF file under results/.
# The configuration is read with dualspin.config.load_config and validated before any job
# (workflow/rules/common.smk). Each study job reads its own slice of it,
# results/slices/<study>/<case>.json (the numbers, without provenance and source texts),
# and reruns only when those numbers or its study's code change; a figure or table job
# reruns when its inputs or its own module change. Comments and docstrings rerun nothing.
# `snakemake -jN` uses N cores in all: a job's thread count (Snakemake's `threads`) is
# also the size of its numba pool.

from snakemake.utils import min_version

min_version("9.0")


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/studies.smk"
include: "workflow/rules/reproduction.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/report.smk"


rule all:
    default_target: True
    input:
        final_outputs(),
