"""A guard for the tests of the compiled path of the periodic-orbit analysis."""

from __future__ import annotations

import scipy.integrate

from dualspin.engine import shooting


def refuse_scipy_integration(monkeypatch) -> None:
    """Make any call of SciPy's solve_ivp an error: the compiled path must not use it."""
    def refuse(*args, **kwargs):
        raise AssertionError("solve_ivp called on a system with a compiled counterpart")

    monkeypatch.setattr(scipy.integrate, "solve_ivp", refuse)
    monkeypatch.setattr(shooting, "solve_ivp", refuse, raising=False)   # a name bound at import
