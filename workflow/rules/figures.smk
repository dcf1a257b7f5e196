# The paper's figures and tables, drawn from the NetCDF outputs only. Every figure is
# declared by the module that draws it (dualspin.figures.catalog): its inputs, chosen
# from the configuration, its report category and its caption. One rule draws them all;
# Table 3, drawn from the reproduction table, has its own. A job reruns when an input
# changes or the code of its own drawing module does (figure_code); one thread.


rule table3_comparison:
    input:
        "results/reproduction.csv",
    output:
        report(
            multiext("reports/table3", ".csv", ".md", ".png", ".svg"),
            caption="../report/figure.rst",
            category=FIGURE_CATALOG["table3"].category,
        ),
    log:
        "results/logs/table3.log",
    priority: TABLE_PRIORITY
    threads: 1
    params:
        code=figure_code("table3"),
        caption=FIGURE_CATALOG["table3"].caption,
    shell:
        "dualspin figure table3 --out reports/table3 {input} --log {log}"


rule figure:
    input:
        lambda wildcards: figure_rule_inputs(wildcards.figure),
    output:
        report(
            multiext("reports/figures/{figure}", ".png", ".svg"),
            caption="../report/figure.rst",
            category=lambda wildcards: FIGURE_CATALOG[wildcards.figure].category,
        ),
    log:
        "results/logs/{figure}.log",
    wildcard_constraints:
        figure="|".join(DRAWN_FIGURES),
    threads: 1
    params:
        code=lambda wildcards: figure_code(wildcards.figure),
        caption=lambda wildcards: FIGURE_CATALOG[wildcards.figure].caption,
    shell:
        "dualspin figure {wildcards.figure} --out reports/figures/{wildcards.figure} "
        "{input} --log {log}"
