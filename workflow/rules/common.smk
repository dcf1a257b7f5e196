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


def final_outputs():
    out = ["results/reproduction.csv"]
    out += multiext("reports/table3", ".csv", ".md", ".png", ".svg")
    if cases("phase_trajectories"):
        out += multiext("reports/figures/fig3", ".png", ".svg")
    if cases("equilibrium_branch"):
        out += multiext("reports/figures/fig4", ".png", ".svg")
    return out
