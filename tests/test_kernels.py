"""The registry of compiled integration drivers: every study case integrates with exactly
the drivers it declares, and a warm-up compiles the very machine code the study runs."""

from __future__ import annotations

import logging

import pytest

from dualspin import case_inputs
from dualspin import config as cfg
from dualspin.engine import batch
from dualspin.sources import source_closure
from dualspin.studies import STUDY_FUNCTIONS
from dualspin.studies.catalog import case_modules
from dualspin.studies.kernels import KERNELS, kernels_for, warm_up
from workflow_run import TINY

TINY_CASES = [(study, case) for study, block in cfg.load_config(TINY)["studies"].items()
              for case in block["cases"]]


class _Records(logging.Handler):
    def __init__(self):
        super().__init__(logging.INFO)
        self.kernels = []

    def emit(self, record):
        if getattr(record, "kernels", None) is not None:
            self.kernels.append(record.kernels)


@pytest.mark.parametrize("study, case", TINY_CASES)
def test_a_case_integrates_with_the_drivers_it_declares_as_warmed_up(study, case, monkeypatch):
    config = cfg.load_config(TINY)
    spec = config["studies"][study]["cases"][case]
    # Drivers built afresh in this test: the warm-up loads them, and any other
    # driver or signature the study used would be built (and logged) again.
    monkeypatch.setattr(batch, "_DRIVERS", {})
    monkeypatch.setattr(batch, "_WATCHED", {})
    calls = []
    original = batch._WatchedDriver.__call__

    def call(self, *args):
        calls.append(self.label)
        return original(self, *args)

    monkeypatch.setattr(batch._WatchedDriver, "__call__", call)
    declared = kernels_for(study, spec)
    for name in declared:
        assert warm_up(name).how in ("compiled", "loaded")
    warmed, calls[:] = set(calls), []
    assert len(warmed) == len(declared)
    records = _Records()
    batch.log.addHandler(records)
    monkeypatch.setattr(batch.log, "level", logging.INFO)
    try:
        STUDY_FUNCTIONS[study](case_inputs.case_slice(config, study, case))
    finally:
        batch.log.removeHandler(records)
    assert set(calls) == warmed, f"{study}/{case} integrates with {set(calls)}"
    assert records.kernels == []            # nothing compiled or loaded: all warmed up


def _user(kernel) -> dict:
    """A case specification that uses ``kernel``: its model."""
    return {"model": kernel.model}


def test_every_driver_is_declared_by_the_studies_it_names():
    for name, kernel in KERNELS.items():
        assert kernel.studies and set(kernel.studies) <= set(STUDY_FUNCTIONS), name
        assert kernel.used_by(kernel.studies[0], _user(kernel))
        assert not kernel.used_by("eigenvalues", _user(kernel))
        other = "brusselator" if kernel.model == "rocket4" else "rocket4"
        assert not kernel.used_by(kernel.studies[0], {**_user(kernel), "model": other})
    # One driver for a model's trajectories and all its sections.
    assert kernels_for("projection_sequence", {"component": "delta2"}) == ["rocket4"]
    assert kernels_for("projection_sequence", {"component": "delta1"}) == ["rocket4"]
    assert kernels_for("hopf", {}) == ["rocket4", "rocket4_variational"]
    assert kernels_for("hopf", {"model": "brusselator"}) == ["brusselator",
                                                             "brusselator_variational"]
    assert kernels_for("eigenvalues", {}) == []


def test_a_drivers_code_is_part_of_the_code_of_every_study_using_it():
    """So that a new stamp (its name carries the driver's code version) only ever comes
    with a change that reruns the studies using it anyway."""
    for name, kernel in KERNELS.items():
        driver = set(source_closure(*kernel.code_modules()))
        for study in kernel.studies:
            job = set(source_closure(*case_modules(study, _user(kernel)), "dualspin.io.netcdf"))
            assert driver <= job, (name, study, sorted(driver - job))


def test_an_unknown_driver_is_named_with_the_known_ones():
    with pytest.raises(KeyError, match="kernel 'nope': must be one of rocket4, "):
        warm_up("nope")


def test_loading_the_cached_drivers_compiles_none_and_keeps_the_process_safe_to_fork():
    """What the job server does before it forks its jobs: the drivers that the on-disk
    cache holds are loaded (the rocket's, warmed up first in another process), one that
    it does not hold raises NotCached instead of compiling, and Numba's threading layer
    is not launched (its worker threads would not survive a fork)."""
    import subprocess
    import sys

    subprocess.run([sys.executable, "-c", "from dualspin.studies.kernels import warm_up; "
                    "warm_up('rocket4')"], check=True, capture_output=True)
    script = (
        "import numpy as np\n"
        "from numba import njit\n"
        "import numba.np.ufunc.parallel as parallel\n"
        "from dualspin.engine.batch import CompiledSystem, NotCached, cached_only, "
        "integrate_batch\n"
        "from dualspin.studies.kernels import load_cached\n"
        "loaded = [w.name for w in load_cached(['rocket4'])]\n"
        "@njit\n"
        "def never_compiled(x, p, out):\n"
        "    out[0] = -p[0] * x[0]\n"
        "system = CompiledSystem(rhs=never_compiled, state_names=('x',), "
        "parameter_names=('k',))\n"
        "try:\n"
        "    with cached_only():\n"
        "        integrate_batch(system, np.ones(1), np.ones(1), 1.0)\n"
        "    refused = False\n"
        "except NotCached:\n"
        "    refused = True\n"
        "print(loaded, refused, parallel._is_initialized)\n")
    out = subprocess.run([sys.executable, "-c", script], check=True, capture_output=True,
                         text=True).stdout.strip().splitlines()[-1]
    assert out == "['rocket4'] True False"
