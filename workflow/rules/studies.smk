# One job per (study, case): its configuration slice in (results/slices/, written by
# common.smk), one NetCDF file out.
# Studies: phase_trajectories (Fig. 3), equilibrium_branch (Fig. 4), eigenvalues (Table 3),
# calibration (parameters the paper omits), projection_sequence (Figs. 6, 8-11),
# threshold (section 4.4), hopf (section 4.3, Fig. 7), critical_trajectory (Fig. 12), and
# beyond the paper stability_factors, wind_direction, boundary, disturbance and the
# chunked monte_carlo (rules run_chunk and merge_chunks below).


wildcard_constraints:
    chunk="[0-9]+",
    chunks="[0-9]+",
    case="[A-Za-z0-9][A-Za-z0-9_-]*",
    kernel="|".join(KERNELS),
    code="[0-9a-f]+",


# The integration driver `kernel` compiled once, before the study jobs that use it
# (common.smk, kernel_stamp); one thread: the drivers compile side by side.
rule compile_kernels:
    output:
        "results/kernels/{kernel}.{code}.txt",
    log:
        "results/logs/kernels/{kernel}.{code}.log",
    priority: kernel_priority
    threads: 1
    shell:
        "dualspin kernels {wildcards.kernel} --out {output} --log {log}"


# A study job's numba pool (the batched integrations) has as many threads as Snakemake
# gives the job, 1 unless `--set-threads run_study=N`; Snakemake caps it at --cores and
# sets the BLAS pools (OMP_NUM_THREADS, ...) to the same count.
# Every job of the workflow writes its details to its log (`--log`, the study's progress
# with timestamps; an error's traceback) and its one result line to standard output,
# which Snakemake passes to the console; its standard error carries only the notices
# (kernels being compiled, warnings, an error's paragraph with the path of the log).
rule run_study:
    input:
        slice=slice_input,
        kernels=kernel_stamps,
    output:
        "results/{study}/{case}.nc",
    log:
        "results/logs/{study}/{case}.log",
    wildcard_constraints:
        study="|".join(PLAIN_STUDIES),
    priority: study_priority
    threads: 1
    params:
        slice=lambda wc: slice_path(wc.study, wc.case),
        config_sha256=lambda wc: slice_sha256(wc.study, wc.case),
        code=lambda wc: study_code(wc.study, wc.case),
    shell:
        "NUMBA_NUM_THREADS={threads} dualspin run {wildcards.study} {wildcards.case} "
        "--slice {params.slice} --out {output} --log {log}"


# A chunked study (monte_carlo): each case is `chunks` jobs (the study's setting), each a
# range of its trajectories, and one merge job. A chunk's file name carries its number
# and the count, so a new count makes new chunks; each trajectory depends on its index
# alone, so the merged result is the same whatever the count, and a failed chunk reruns
# alone. Under a cluster executor each chunk is a cluster job of its own.
rule run_chunk:
    input:
        slice=slice_input,
        kernels=kernel_stamps,
    output:
        "results/chunks/{study}/{case}/{chunk}-of-{chunks}.nc",
    log:
        "results/logs/chunks/{study}/{case}/{chunk}-of-{chunks}.log",
    wildcard_constraints:
        study="|".join(CHUNKED_STUDIES),
    priority: chunk_priority
    threads: 1
    params:
        slice=lambda wc: slice_path(wc.study, wc.case),
        config_sha256=lambda wc: slice_sha256(wc.study, wc.case),
        code=lambda wc: study_code(wc.study, wc.case),
    shell:
        "NUMBA_NUM_THREADS={threads} dualspin run {wildcards.study} {wildcards.case} "
        "--chunk {wildcards.chunk}/{wildcards.chunks} --slice {params.slice} "
        "--out {output} --log {log}"


rule merge_chunks:
    input:
        slice=slice_input,
        chunks=chunk_outputs,
    output:
        "results/{study}/{case}.nc",
    log:
        "results/logs/{study}/{case}.log",
    wildcard_constraints:
        study="|".join(CHUNKED_STUDIES),
    threads: 1
    params:
        slice=lambda wc: slice_path(wc.study, wc.case),
        code=lambda wc: study_code(wc.study, wc.case),
    shell:
        "dualspin merge {wildcards.study} {wildcards.case} --slice {params.slice} "
        "--out {output} --log {log} {input.chunks}"
