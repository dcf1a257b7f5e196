# The paper's figures and tables, drawn from the NetCDF outputs only.


rule fig3_phase_trajectories:
    input:
        study_outputs("phase_trajectories"),
    output:
        report(multiext("reports/figures/fig3", ".png", ".svg"),
               caption="../report/fig3.rst", category="4.1 Phase trajectories"),
    params:
        code=CODE_VERSION,
    log:
        "results/logs/fig3.log",
    shell:
        "dualspin figure fig3 --out reports/figures/fig3 {input} 2> {log}"


rule fig4_equilibrium_branches:
    input:
        study_outputs("equilibrium_branch"),
    output:
        report(multiext("reports/figures/fig4", ".png", ".svg"),
               caption="../report/fig4.rst", category="4.1 Equilibria"),
    params:
        code=CODE_VERSION,
    log:
        "results/logs/fig4.log",
    shell:
        "dualspin figure fig4 --out reports/figures/fig4 {input} 2> {log}"


rule table3_comparison:
    input:
        "results/reproduction.csv",
    output:
        report(multiext("reports/table3", ".csv", ".md", ".png", ".svg"),
               caption="../report/table3.rst", category="4.1 Equilibria"),
    params:
        code=CODE_VERSION,
    log:
        "results/logs/table3.log",
    shell:
        "dualspin figure table3 --out reports/table3 {input} 2> {log}"
