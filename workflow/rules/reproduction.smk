# Merge every study's claims with the paper's values into one table.


rule reproduction_table:
    input:
        all_study_outputs(),
    output:
        "results/reproduction.csv",
    log:
        "results/logs/reproduction.log",
    priority: TABLE_PRIORITY
    threads: 1
    params:
        code=module_code("dualspin.reproduction", "dualspin.io.netcdf"),
    shell:
        "dualspin reproduction --out {output} {input} --log {log}"
