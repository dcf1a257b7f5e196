# One job per (study, case): config slice in, one NetCDF file out.
# Studies: phase_trajectories (Fig. 3), equilibrium_branch (Fig. 4), eigenvalues (Table 3),
# calibration (parameters the paper omits), projection_sequence (Figs. 6, 8-11),
# threshold (section 4.4), hopf (section 4.3, Fig. 7), critical_trajectory (Fig. 12).


wildcard_constraints:
    study="|".join(dualspin_config.STUDIES),
    case="[A-Za-z0-9][A-Za-z0-9_-]*",


rule run_study:
    output:
        "results/{study}/{case}.nc",
    params:
        slice=lambda wc: case_json(wc.study, wc.case),
        code=CODE_VERSION,
    log:
        "results/logs/{study}/{case}.log",
    shell:
        "dualspin run {wildcards.study} {wildcards.case} --slice {params.slice:q} "
        "--out {output} 2> {log}"
