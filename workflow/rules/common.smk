# Shared helpers: configuration validation (before any job), case lists, slices.

import json
from pathlib import Path

from snakemake.exceptions import WorkflowError

from dualspin import config as dualspin_config
from dualspin.io import code_version

SCHEMA = Path(workflow.basedir) / "workflow" / "schemas" / "config.schema.yaml"

try:
    dualspin_config.validate(config, SCHEMA)
except dualspin_config.ConfigError as exc:
    raise WorkflowError(str(exc)) from None

# Part of every job's params: a change to the package's code reruns the jobs.
CODE_VERSION = code_version()


def cases(study):
    """Case names of one study, in configuration order (the order of figure panels)."""
    return list(config.get("studies", {}).get(study, {}).get("cases", {}))


def study_outputs(study):
    return expand("results/{study}/{case}.nc", study=study, case=cases(study))


def all_study_outputs():
    return [path for study in dualspin_config.STUDIES for path in study_outputs(study)]


def case_json(study, case):
    """The job's self-contained configuration slice, as JSON for the command line."""
    return json.dumps(dualspin_config.case_slice(config, study, case), sort_keys=True)


def figure_inputs(study, *figures):
    """``results/{study}/{case}.nc`` of the cases whose ``figure`` key (a name or a list
    of names) is one of ``figures``, in configuration order (the order of the panels)."""
    out = []
    for case, spec in config.get("studies", {}).get(study, {}).get("cases", {}).items():
        keys = spec.get("figure", [])
        keys = [keys] if isinstance(keys, str) else list(keys)
        if any(name in keys for name in figures):
            out.append(f"results/{study}/{case}.nc")
    return out


def figure_names():
    """The figures whose cases the configuration defines, in the paper's order."""
    sequences = lambda *names: figure_inputs("projection_sequence", *names)
    made = {
        "fig3": cases("phase_trajectories"),
        "fig4": cases("equilibrium_branch"),
        "fig6": sequences("fig6"),
        "fig7": cases("hopf"),
        "fig8": sequences("fig8"),
        "fig9": sequences("fig9"),
        "fig10": sequences("fig10"),
        "fig11": sequences("fig11"),
        "fig12": figure_inputs("critical_trajectory", "fig12"),
        "hopf": cases("hopf"),
    }
    return [name for name, inputs in made.items() if inputs]


def report_figures():
    """The PNG images the HTML report embeds: Table 3 and every figure made."""
    return ["reports/table3.png"] + [f"reports/figures/{name}.png" for name in figure_names()]


def final_outputs():
    out = ["results/reproduction.csv"]
    out += multiext("reports/table3", ".csv", ".md", ".png", ".svg")
    for name in figure_names():
        out += multiext(f"reports/figures/{name}", ".png", ".svg")
    out.append("reports/report.html")
    return out
