"""What a process imports: each job of the workflow pays for its own imports only.

Every check runs in a fresh interpreter, which is the only place where what an import
brings in can be seen.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from conftest import ROOT

#: Packages that cost tenths of a second each to import.
HEAVY = ("numpy", "numba", "scipy", "xarray", "pandas", "matplotlib")


def _fresh(code: str) -> dict:
    """Run ``code`` in a new interpreter; it ends with ``result = ...`` (JSON-able).

    Returns that result and, under ``"heavy"``, the heavy packages then imported.
    """
    script = (f"import json, sys\n{code}\n"
              f"heavy = sorted({{m.split('.')[0] for m in sys.modules}} & set({HEAVY!r}))\n"
              "print(json.dumps({'result': result, 'heavy': heavy}))\n")
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=120, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_the_command_line_is_parsed_without_scientific_imports():
    out = _fresh("from dualspin.cli import build_parser\n"
                 "args = build_parser().parse_args(['run', 'eigenvalues', 'fp1_calm', '--slice', "
                 "'s.json', '--out', 'o.nc'])\n"
                 "result = args.study")
    assert out == {"result": "eigenvalues", "heavy": []}


def test_the_engine_imports_what_is_used_and_keeps_its_names():
    out = _fresh("import dualspin.engine as engine\n"
                 "before = sorted({m.split('.')[0] for m in sys.modules} & {'numpy', 'numba', "
                 "'scipy'})\n"
                 "from dualspin.engine import classify_equilibrium, System\n"
                 "loaded = sorted(m for m in sys.modules if m.startswith('dualspin.engine.'))\n"
                 "names = [n for n in engine.__all__ if not hasattr(engine, n)]\n"
                 "result = [before, loaded, names]")
    before, loaded, missing = out["result"]
    assert before == []
    assert loaded == ["dualspin.engine.stability", "dualspin.engine.system"]
    assert missing == []                       # every public name still resolves


def test_one_study_imports_its_own_module_only():
    out = _fresh("from dualspin.studies import STUDY_FUNCTIONS\n"
                 "names = list(STUDY_FUNCTIONS)\n"
                 "function = STUDY_FUNCTIONS['eigenvalues']\n"
                 "studies = sorted(m for m in sys.modules if m.startswith('dualspin.studies.'))\n"
                 "result = [names, function.__name__, studies, 'matplotlib' in sys.modules]")
    names, function, studies, matplotlib = out["result"]
    assert names == ["phase_trajectories", "equilibrium_branch", "eigenvalues", "calibration",
                     "projection_sequence", "threshold", "hopf", "critical_trajectory",
                     "stability_factors", "wind_direction", "boundary", "disturbance",
                     "monte_carlo"]
    assert function == "equilibrium_eigenvalues"
    # the catalog reads the other studies' declarations from their source, not by import
    assert studies == ["dualspin.studies.catalog", "dualspin.studies.common",
                       "dualspin.studies.eigenvalues", "dualspin.studies.outcomes"]
    assert not matplotlib


def test_where_a_study_or_figure_lives_is_known_without_importing_it():
    out = _fresh("from dualspin.figures import FIGURES\n"
                 "from dualspin.studies import STUDY_FUNCTIONS\n"
                 "result = [FIGURES.module('fig6'), STUDY_FUNCTIONS.module('hopf'), list(FIGURES)]")
    fig6, hopf, figures = out["result"]
    assert (fig6, hopf) == ("dualspin.figures.sequences", "dualspin.studies.hopf")
    assert figures[:3] == ["fig3", "fig4", "table3"] and len(figures) == 17
    assert out["heavy"] == []


def test_files_and_errors_cost_no_xarray():
    out = _fresh("from dualspin.io import InputError, atomic_path, code_version\n"
                 "from dualspin.engine import trajectories\n"
                 "result = code_version('dualspin.units')")
    assert len(out["result"]) == 16
    assert "xarray" not in out["heavy"] and "scipy" not in out["heavy"]


def test_the_cost_estimate_reads_the_studies_settings_without_importing_them():
    names = ("POINTS_PER_ROUND", "MAX_POINTS", "BISECTION_POINTS", "LADDER_FACTOR",
             "CRITICAL_POINTS", "THRESHOLD_TOLERANCE", "LONG_DT", "PORTRAIT_DT", "MAX_CROSSINGS")
    out = _fresh(f"from dualspin import cost\nresult = [getattr(cost, n) for n in {names!r}]")
    assert not {"numba", "scipy", "xarray"} & set(out["heavy"])
    # The values are the engine's defaults and the studies' own constants.
    import inspect

    from dualspin.engine.sequences import projection_sequence
    from dualspin.engine.thresholds import (converged_critical_values, critical_values,
                                            probes_per_round)
    from dualspin.model.compiled import PARAMETER_NAMES
    from dualspin.studies import critical, hopf, sequence

    def default(function, name):
        return inspect.signature(function).parameters[name].default

    assert out["result"] == [default(projection_sequence, "points_per_round"),
                             default(projection_sequence, "max_points"),
                             probes_per_round(1, threads=1),
                             default(converged_critical_values, "factor"),
                             probes_per_round(1, threads=1), critical.THRESHOLD_TOLERANCE,
                             hopf.LONG_DT, hopf.PORTRAIT_DT, sequence.MAX_CROSSINGS]
    assert default(converged_critical_values, "points") is None      # probes_per_round
    assert default(critical_values, "points") is None
    from dualspin import cost

    assert cost._M == len(PARAMETER_NAMES)


def test_a_literal_the_estimate_cannot_read_is_named(tmp_path):
    from dualspin import cost

    with pytest.raises(ValueError, match=r"no literal constant 'NOT_THERE' \(dualspin.cost"):
        cost._literal("dualspin.studies.sequence", "NOT_THERE")
    with pytest.raises(ValueError, match=r"no literal argument 'nope' of projection_sequence\(\)"):
        cost._literal("dualspin.engine.sequences", "nope", "projection_sequence")


def test_the_workflow_reads_the_driver_registry_without_numpy():
    out = _fresh("from dualspin.studies.kernels import KERNELS, kernels_for\n"
                 "result = [kernels_for('hopf', {}), [k.code_modules() for k in KERNELS.values()]]")
    assert out["result"][0] == ["rocket4", "rocket4_variational"]
    assert out["heavy"] == []
