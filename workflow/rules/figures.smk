# The paper's figures and tables, drawn from the NetCDF outputs only. A job reruns when
# an input changes or the code of its own drawing module does (figure_code); one thread.


rule fig3_phase_trajectories:
    input:
        study_outputs("phase_trajectories"),
    output:
        report(
            multiext("reports/figures/fig3", ".png", ".svg"),
            caption="../report/fig3.rst",
            category="4.1 Phase trajectories",
        ),
    log:
        "results/logs/fig3.log",
    threads: 1
    params:
        code=figure_code("fig3"),
    shell:
        "dualspin figure fig3 --out reports/figures/fig3 {input} --log {log}"


rule fig4_equilibrium_branches:
    input:
        study_outputs("equilibrium_branch"),
    output:
        report(
            multiext("reports/figures/fig4", ".png", ".svg"),
            caption="../report/fig4.rst",
            category="4.1 Equilibria",
        ),
    log:
        "results/logs/fig4.log",
    threads: 1
    params:
        code=figure_code("fig4"),
    shell:
        "dualspin figure fig4 --out reports/figures/fig4 {input} --log {log}"


rule table3_comparison:
    input:
        "results/reproduction.csv",
    output:
        report(
            multiext("reports/table3", ".csv", ".md", ".png", ".svg"),
            caption="../report/table3.rst",
            category="4.1 Equilibria",
        ),
    log:
        "results/logs/table3.log",
    priority: TABLE_PRIORITY
    threads: 1
    params:
        code=figure_code("table3"),
    shell:
        "dualspin figure table3 --out reports/table3 {input} --log {log}"


# §4.3-4.4: projection sequences (Figs. 6, 8-11), the Hopf analysis (Fig. 7 and the
# rigorous one) and the trajectory near the threshold (Fig. 12). Each figure's cases are
# those of the configuration whose `figure` key names it; the hopf analyses (every case)
# mark the Hopf point on Figs. 6 and 8, the threshold sets the critical values on 10, 11.


rule fig6_density_sequence:
    input:
        sequences=figure_inputs("projection_sequence", "fig6"),
        hopf=study_outputs("hopf"),
    output:
        report(
            multiext("reports/figures/fig6", ".png", ".svg"),
            caption="../report/fig6.rst",
            category="4.3 Bifurcation in air density",
        ),
    log:
        "results/logs/fig6.log",
    threads: 1
    params:
        code=figure_code("fig6"),
    shell:
        "dualspin figure fig6 --out reports/figures/fig6 {input} --log {log}"


rule fig7_limit_cycle:
    input:
        study_outputs("hopf"),
    output:
        report(
            multiext("reports/figures/fig7", ".png", ".svg"),
            caption="../report/fig7.rst",
            category="4.3 Bifurcation in air density",
        ),
    log:
        "results/logs/fig7.log",
    threads: 1
    params:
        code=figure_code("fig7"),
    shell:
        "dualspin figure fig7 --out reports/figures/fig7 {input} --log {log}"


rule fig8_wind_density_sequences:
    input:
        # Fig. 8 sets the no-wind sequence of Fig. 6 beside the windy ones.
        sequences=figure_inputs("projection_sequence", "fig6", "fig8"),
        hopf=study_outputs("hopf"),
    output:
        report(
            multiext("reports/figures/fig8", ".png", ".svg"),
            caption="../report/fig8.rst",
            category="4.3 Bifurcation in air density",
        ),
    log:
        "results/logs/fig8.log",
    threads: 1
    params:
        code=figure_code("fig8"),
    shell:
        "dualspin figure fig8 --out reports/figures/fig8 {input} --log {log}"


rule fig9_wind_sequence:
    input:
        figure_inputs("projection_sequence", "fig9"),
    output:
        report(
            multiext("reports/figures/fig9", ".png", ".svg"),
            caption="../report/fig9.rst",
            category="4.3 Bifurcation in air density",
        ),
    log:
        "results/logs/fig9.log",
    threads: 1
    params:
        code=figure_code("fig9"),
    shell:
        "dualspin figure fig9 --out reports/figures/fig9 {input} --log {log}"


rule fig10_static_moment_sequences:
    input:
        sequences=figure_inputs("projection_sequence", "fig10"),
        thresholds=figure_inputs("threshold", "fig10"),
    output:
        report(
            multiext("reports/figures/fig10", ".png", ".svg"),
            caption="../report/fig10.rst",
            category="4.4.1 Static-moment nonlinearity",
        ),
    log:
        "results/logs/fig10.log",
    threads: 1
    params:
        code=figure_code("fig10"),
    shell:
        "dualspin figure fig10 --out reports/figures/fig10 {input} --log {log}"


rule fig11_damping_moment_sequences:
    input:
        sequences=figure_inputs("projection_sequence", "fig11"),
        thresholds=figure_inputs("threshold", "fig11"),
    output:
        report(
            multiext("reports/figures/fig11", ".png", ".svg"),
            caption="../report/fig11.rst",
            category="4.4.2 Damping nonlinearity",
        ),
    log:
        "results/logs/fig11.log",
    threads: 1
    params:
        code=figure_code("fig11"),
    shell:
        "dualspin figure fig11 --out reports/figures/fig11 {input} --log {log}"


rule fig12_critical_trajectory:
    input:
        figure_inputs("critical_trajectory", "fig12"),
    output:
        report(
            multiext("reports/figures/fig12", ".png", ".svg"),
            caption="../report/fig12.rst",
            category="4.4.1 Static-moment nonlinearity",
        ),
    log:
        "results/logs/fig12.log",
    threads: 1
    params:
        code=figure_code("fig12"),
    shell:
        "dualspin figure fig12 --out reports/figures/fig12 {input} --log {log}"


rule hopf_analysis_figure:
    input:
        study_outputs("hopf"),
    output:
        report(
            multiext("reports/figures/hopf", ".png", ".svg"),
            caption="../report/hopf.rst",
            category="4.3 Bifurcation in air density",
        ),
    log:
        "results/logs/hopf.log",
    threads: 1
    params:
        code=figure_code("hopf"),
    shell:
        "dualspin figure hopf --out reports/figures/hopf {input} --log {log}"
