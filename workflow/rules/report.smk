# The self-contained HTML reproduction report: the table, every figure made, the study
# outputs' provenance and the configuration of the run (passed whole, as JSON: the
# report shows every value's provenance and source, so an edit to those texts reruns it).


rule html_report:
    input:
        table="results/reproduction.csv",
        figures=report_figures(),
        datasets=all_study_outputs(),
    output:
        "reports/report.html",
    log:
        "results/logs/report.log",
    threads: 1
    params:
        config=lambda wildcards: json.dumps(config, sort_keys=True),
        code=module_code("dualspin.report"),
    shell:
        "dualspin report --out {output} --table {input.table} --figures {input.figures} "
        "--datasets {input.datasets} --config-json {params.config:q} --log {log}"
