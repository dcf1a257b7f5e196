"""How large a disturbance the rocket survives: the search along a ray of initial states,
and the critical amplitude against the unstable cycle of the Hopf analysis."""

from __future__ import annotations

import math

import numpy as np
import pytest

from config_edits import edited
from dualspin import case_inputs
from dualspin.config import validate
from dualspin.engine.batch import integrate_batch
from dualspin.model.compiled import parameter_vector
from dualspin.studies.common import rocket_compiled_system
from dualspin.studies.disturbance import disturbance_study
from dualspin.studies.hopf import hopf_study

DENSITY = 0.295       # kg m-3, between the Hopf point and the fold of cycles


@pytest.fixture(scope="module")
def margin(config):
    c = edited(config, (("studies", "disturbance", "cases", "fp1_density", "vary"),
                        {"parameter": "density", "start": DENSITY, "stop": DENSITY + 0.001,
                         "step": 0.002, "unit": "kg m-3"}),
               (("studies", "disturbance", "cases", "fp1_density", "phases"), 2))
    return disturbance_study(case_inputs.case_slice(validate(c), "disturbance", "fp1_density"))


def test_the_critical_amplitude_divides_escaping_from_surviving_runs(config, margin):
    """Integrated afresh: 1 % below the critical amplitude (phase 0, along the mode) the
    run stays inside the escape angle for the whole duration, 1 % above it it leaves."""
    lower = float(margin["critical_by_phase"].values[0, 0])
    p = case_inputs.parameters_for(config, "FP1").replace(density=DENSITY)
    from dualspin.studies.disturbance import _directions
    from dualspin.studies.common import rocket_system
    from dualspin.model import load_model

    d = _directions(load_model("rocket4"), rocket_system(), p, "density", DENSITY, np.zeros(4),
                    np.zeros(1), "mode")[0]
    escape = math.radians(margin.attrs["escape_deg"])
    pv = parameter_vector(p, escape)
    x0 = np.array([math.radians(lower) * f * d for f in (0.99, 1.01)])
    sol = integrate_batch(rocket_compiled_system(), pv, x0, margin.attrs["duration"])
    assert sol.status.tolist() == [0, 1]       # reached the end, escaped (diverged)


def test_near_the_fold_the_critical_amplitude_follows_the_unstable_cycle(config, margin):
    """Between the Hopf point and the fold the unstable cycle bounds the equilibrium's
    basin: a disturbance along the critical mode escapes from about its amplitude (the
    run's length adds a little, the slow escape near the cycle)."""
    hopf = hopf_study(case_inputs.case_slice(config, "hopf", "fp1_rho"))
    rho, amp = hopf["cycle_density"].values, hopf["cycle_amplitude"].values
    unstable = hopf["cycle_stable"].values == 0
    cycle = float(np.interp(DENSITY, rho[unstable], amp[unstable]))
    critical = float(margin["critical"].values[0])
    assert cycle < critical < 1.15 * cycle


def test_a_bad_state_direction_is_refused(config):
    from dualspin.engine.thresholds import critical_values

    pv = parameter_vector(case_inputs.parameters_for(config, "FP1"), 0.5)
    with pytest.raises(ValueError, match="state_direction must be finite and non-zero"):
        critical_values(rocket_compiled_system(), pv, "A", 0.0, 0.3, np.zeros(4), 1.0,
                        tolerance=0.01, state_direction=np.zeros(4))


def test_the_disturbance_figure_draws_with_and_without_the_hopf_output(margin, tmp_path):
    from dualspin.figures import FIGURES
    from dualspin.io import InputError

    FIGURES["disturbance"]([margin], tmp_path / "d")
    assert (tmp_path / "d.png").stat().st_size > 10_000
    with pytest.raises(InputError, match="no disturbance output"):
        FIGURES["disturbance"]([], tmp_path / "none")
