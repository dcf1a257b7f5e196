# Shared helpers: the run's configuration (read and validated before any job), case
# lists, the configuration slice of each job and what each job's code is.

import copy
import json
import os
import sys
from functools import lru_cache
from pathlib import Path

from dualspin import jobserver as dualspin_jobserver

# -- the job server ---------------------------------------------------------------------
# A run on this machine starts a dualspin.jobserver for its jobs: each `dualspin` command
# then runs in a forked copy of one process that has imported the package once, instead
# of importing xarray, SciPy, Numba and Matplotlib itself (about 0.8 s of CPU per job).
# Every job is still its own process with its own output, log and exit status. Not with
# a cluster executor (the jobs run elsewhere), nor with DUALSPIN_NO_JOB_SERVER=1 set.
#
# The server is spawned while Snakemake reads the workflow, once the configuration is
# valid (its two seconds of imports then overlap with the building of the DAG) and named to the jobs in `onstart`, once the
# run turns out to execute them here; otherwise it is stopped there. A command that only
# reads the workflow (a dry run, a listing, lint) spawns none.
JOB_SERVER_LOG = "results/logs/jobserver.log"
_READ_ONLY = set(
    "-n --dry-run --dryrun --lint --list -l --list-rules --list-target-rules --dag "
    "--rulegraph --filegraph --summary -S --detailed-summary -D --unlock "
    "--cleanup-metadata --list-changes --lc --list-input-changes --li "
    "--list-code-changes --lp --list-params-changes --print-compilation "
    "--containerize --report".split()
)
_job_server = []  # (process, socket path)


def _job_server_wanted():
    return not os.environ.get("DUALSPIN_NO_JOB_SERVER")


def _only_reads():
    return any(
        arg.split("=")[0] in _READ_ONLY
        or (
            arg.startswith("-")
            and not arg.startswith("--")
            and "n" in arg[1:]
            and arg[1:].isalpha()
        )
        for arg in sys.argv[1:]
    )


def spawn_job_server():
    if _job_server_wanted() and not _job_server:
        Path(JOB_SERVER_LOG).parent.mkdir(parents=True, exist_ok=True)
        _job_server.append(dualspin_jobserver.spawn(JOB_SERVER_LOG))


def start_job_server():
    if workflow.local_exec and _job_server_wanted():
        spawn_job_server()
        dualspin_jobserver.publish(_job_server[0][1])
    else:
        stop_job_server()


def stop_job_server():
    while _job_server:
        process, path = _job_server.pop()
        dualspin_jobserver.stop(process, path=path)


from snakemake.exceptions import WorkflowError
from snakemake.utils import update_config

from dualspin import case_inputs as dualspin_case_inputs
from dualspin import config as dualspin_config
from dualspin import cost as dualspin_cost
from dualspin.figures import FIGURES
from dualspin.figures.catalog import figure_catalog
from dualspin.io import atomic_path, code_version
from dualspin.studies import STUDY_FUNCTIONS
from dualspin.studies.catalog import case_modules, study_catalog
from dualspin.studies.kernels import KERNELS, kernels_for

SCHEMA = Path(workflow.basedir) / "workflow" / "schemas" / "config.schema.yaml"
DEFAULT_CONFIGFILE = "config/config.yaml"


def run_config():
    """The configuration of this run.

    ``config/config.yaml``, or in its place the files given with ``--configfile``, merged
    in the order given (a later file's value wins; mappings merge key by key, lists are
    replaced). Each complete file is read and validated by ``dualspin.config.load_config``
    (so a key given twice, an unknown key or a bad value is refused, naming the file's
    key); a file without every required block is an overlay (``config/full.yaml``), read
    strictly and checked in the merge; ``--config key=value`` goes on top, and the merge
    is validated again.
    """
    files = [str(path) for path in workflow.overwrite_configfiles] or [
        DEFAULT_CONFIGFILE
    ]
    merged = {}
    settings = copy.deepcopy(dict(workflow.config_settings.config))
    try:
        for path in files:
            if not Path(path).is_file():
                raise dualspin_config.ConfigError(
                    f"configuration file {path!r}: not found (from {os.getcwd()})"
                )
            update_config(merged, dualspin_config.load_config_or_overlay(path, SCHEMA))
        if len(files) == 1 and not settings:
            return merged  # one file, validated as it was read: nothing was merged
        update_config(merged, settings)
        return dualspin_config.validate(merged, SCHEMA)
    except dualspin_config.ConfigError as exc:
        raise WorkflowError(str(exc)) from None


# Snakemake has already merged any --configfile into `config` with its own loader; the
# run uses exactly the configuration read above instead.
_run_config = run_config()
config.clear()
config.update(_run_config)
# The configuration is valid: spawn the job server (above) while the rest is read; not in
# the Snakemake that a cluster job runs inside its allocation (not the main process).
if workflow.is_main_process and not _only_reads():
    spawn_job_server()


# Studies whose cases run as chunk jobs and a merge (their declaration names a merge).
CHUNKED_STUDIES = [name for name, decl in study_catalog().items() if decl.merges]
PLAIN_STUDIES = [name for name in STUDY_FUNCTIONS if name not in CHUNKED_STUDIES]


def chunk_count(study, case):
    """The number of chunk jobs of a case: its ``chunks``, else the study's."""
    block = config["studies"][study]
    return int(block["cases"][case].get("chunks", block.get("chunks", 1)))


def chunk_outputs(wildcards):
    """The chunk files a merge job reads, in chunk order."""
    n = chunk_count(wildcards.study, wildcards.case)
    return [
        f"results/chunks/{wildcards.study}/{wildcards.case}/{k}-of-{n}.nc"
        for k in range(1, n + 1)
    ]


def cases(study):
    """Case names of one study, in configuration order (the order of figure panels)."""
    return list(config.get("studies", {}).get(study, {}).get("cases", {}))


def study_outputs(study):
    return expand("results/{study}/{case}.nc", study=study, case=cases(study))


def all_study_outputs():
    return [path for study in STUDY_FUNCTIONS for path in study_outputs(study)]


# -- configuration slices ------------------------------------------------------------
# Each job reads results/slices/<study>/<case>.json: its configuration slice with the
# provenance, source and description strings left out (dualspin.case_inputs.numeric_slice),
# the numbers its result depends on. The files are written here, when the Snakefile is
# read, and only where their content changes, so that a slice's modification time moves
# exactly when its numbers do and Snakemake reruns exactly the jobs whose numbers
# changed. A dry run writes nothing: there the slice's digest among the job's params
# shows a change, and a slice file not written yet is left out of the job's inputs.

WRITES_SLICES = workflow.is_main_process and not getattr(
    workflow.output_settings, "dryrun", False
)


def slice_path(study, case):
    return f"results/slices/{study}/{case}.json"


@lru_cache(maxsize=None)
def _numeric_slice(study, case):
    return dualspin_case_inputs.numeric_slice(
        dualspin_case_inputs.case_slice(config, study, case)
    )


def slice_text(study, case):
    """The job's slice as the JSON text of its file (sorted keys)."""
    return json.dumps(_numeric_slice(study, case), sort_keys=True, indent=1) + "\n"


def slice_sha256(study, case):
    """SHA-256 of the job's slice, the ``config_sha256`` its NetCDF file will carry."""
    return dualspin_case_inputs.slice_sha256(_numeric_slice(study, case))


def write_slice(study, case):
    """Write the slice file of one job unless it already holds exactly this content."""
    path, text = Path(slice_path(study, case)), slice_text(study, case)
    if path.is_file() and path.read_text(encoding="utf-8") == text:
        return
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def slice_input(wildcards):
    """The slice file a study, chunk or merge job reads (in a dry run only once it exists)."""
    path = slice_path(wildcards.study, wildcards.case)
    return [path] if WRITES_SLICES or Path(path).is_file() else []


if WRITES_SLICES:
    for _study in config.get("studies", {}):
        for _case in cases(_study):
            write_slice(_study, _case)


# -- the code each job depends on ----------------------------------------------------
# A job's params carry a digest of the modules it runs (dualspin.io.code_version: the
# module and every in-package module it imports, comments and docstrings aside), so an
# edit reruns the jobs whose code it changes and no others.


@lru_cache(maxsize=None)
def module_code(*modules):
    return code_version(*modules)


def study_code(study, case):
    """The code of a simulation job: its study's module, its case's model and the NetCDF
    writer."""
    return module_code(
        *case_modules(study, case_spec(study, case)), "dualspin.io.netcdf"
    )


def figure_code(name):
    """The code of a figure or table job: the module of its drawing function."""
    return module_code(FIGURES.module(name))


# -- integration kernels -------------------------------------------------------------
# Each compiled integration driver the run's cases use is compiled (or loaded from
# Numba's cache) by a job of its own, before the study jobs that use it start
# (dualspin.studies.kernels: which case uses which driver). Its stamp file carries the
# code version of the driver's modules in its name: an edit to them asks for a new
# stamp, so the driver is compiled again once, before the jobs that use it, which
# rerun anyway (their own code digest covers the same modules). Otherwise the stamp
# stays, older than the results, and reruns nothing.


def kernel_stamp(name):
    """The stamp file of driver ``name``: ``results/kernels/<name>.<code version>.txt``."""
    return f"results/kernels/{name}.{module_code(*KERNELS[name].code_modules())}.txt"


def case_spec(study, case):
    return config["studies"][study]["cases"][case]


def kernel_stamps(wildcards):
    """The stamps of the drivers a study or chunk job integrates with."""
    spec = case_spec(wildcards.study, wildcards.case)
    return [kernel_stamp(name) for name in kernels_for(wildcards.study, spec)]


def remove_stale_stamps():
    """Stamps (and their logs) of earlier code versions: no job reads them any more."""
    for name in KERNELS:
        current = Path(kernel_stamp(name)).name.removesuffix(".txt")
        for folder, suffix in (
            ("results/kernels", ".txt"),
            ("results/logs/kernels", ".log"),
        ):
            for path in Path(folder).glob(f"{name}.*{suffix}"):
                if path.name != current + suffix:
                    path.unlink(missing_ok=True)


if WRITES_SLICES:
    remove_stale_stamps()


# -- the order of the jobs ------------------------------------------------------------
# Snakemake starts the ready jobs of highest priority first. A run takes longest when
# a long job starts last, with the other cores idle: so the drivers first (every
# integrating study waits for its own), then the study jobs by their estimated wall time
# (dualspin.cost, the longest first), then the reproduction table and Table 3 (the
# report waits on them), then the figures and the report.
KERNEL_PRIORITY = 1.0e6
TABLE_PRIORITY = 0.5


@lru_cache(maxsize=None)
def _estimated_seconds():
    costs = dualspin_cost.estimate(config).cases
    return {(c.study, c.case): min(c.wall_time, KERNEL_PRIORITY / 2) for c in costs}


def study_priority(wildcards):
    """1 + the estimated wall time of the job [s] (0 for a study the estimate omits)."""
    return 1.0 + _estimated_seconds().get((wildcards.study, wildcards.case), 0.0)


def chunk_priority(wildcards):
    """A chunk job's share of its case's estimated wall time, as :func:`study_priority`."""
    seconds = _estimated_seconds().get((wildcards.study, wildcards.case), 0.0)
    return 1.0 + seconds / max(1, int(wildcards.chunks))


def kernel_priority(wildcards):
    """Above every study job; among the drivers, the one the longest study job waits for
    first."""
    users = [
        seconds
        for (study, case), seconds in _estimated_seconds().items()
        if KERNELS[wildcards.kernel].used_by(study, case_spec(study, case))
    ]
    return KERNEL_PRIORITY + max(users, default=0.0)


# -- figure inputs and final targets -------------------------------------------------


# Every figure as its module declares it (dualspin.figures.catalog); the rule `figure`
# draws those with study inputs, the rule `table3_comparison` the table.
FIGURE_CATALOG = figure_catalog()
DRAWN_FIGURES = [name for name, decl in FIGURE_CATALOG.items() if decl.inputs]


def figure_rule_inputs(name):
    """The study outputs figure ``name`` reads, in its declared order (the panels' order)."""
    return FIGURE_CATALOG[name].input_paths(config)


def figure_names():
    """The figures the configuration gives something to draw, in the paper's order."""
    return [name for name in DRAWN_FIGURES if FIGURE_CATALOG[name].is_drawn(config)]


def report_figures():
    """The PNG images the HTML report embeds: Table 3 and every figure made."""
    return ["reports/table3.png"] + [
        f"reports/figures/{name}.png" for name in figure_names()
    ]


def final_outputs():
    """Every study output, the reproduction table, Table 3, the figures and the report.

    The study outputs are targets of their own so that a result deleted by hand is made
    again (and what reads it redone) even where everything downstream is present.
    """
    out = all_study_outputs() + ["results/reproduction.csv"]
    out += multiext("reports/table3", ".csv", ".md", ".png", ".svg")
    for name in figure_names():
        out += multiext(f"reports/figures/{name}", ".png", ".svg")
    out.append("reports/report.html")
    return out


onstart:
    start_job_server()


onsuccess:
    stop_job_server()


onerror:
    stop_job_server()
