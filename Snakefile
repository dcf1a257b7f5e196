# dualspin: reproduce Chen, Wang & Yang (2025), Aerospace 12(8) 675, from the model up.
#
#   snakemake -j2                         everything (results/, reports/)
#   snakemake -j2 --configfile my.yaml    another set of feature points and cases
#   snakemake --report reports/snakemake-report.html
#
# The science lives in config/config.yaml; every job writes one NetCDF file under results/.

from snakemake.utils import min_version

min_version("9.0")


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/studies.smk"
include: "workflow/rules/reproduction.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/report.smk"


rule all:
    input:
        final_outputs(),
    default_target: True
