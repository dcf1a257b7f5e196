# Merge every study's claims with the paper's values into one table.


rule reproduction_table:
    input:
        all_study_outputs(),
    output:
        "results/reproduction.csv",
    params:
        code=CODE_VERSION,
    log:
        "results/logs/reproduction.log",
    shell:
        "dualspin reproduction --out {output} {input} 2> {log}"
