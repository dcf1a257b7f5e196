"""Argument checks shared by the analyses of the engine.

Every entry point of the engine refuses bad input at once with a :class:`ValueError`
that names the argument, the offending value (and index, for arrays) and what is
allowed, before any work is done: a NaN or an infinity in a parameter grid, a state,
a tolerance or one of the system's parameters never reaches an iteration, where it
would loop, or surface later as a misleading failure.

The parameters ``p`` of a system are opaque to the engine; :func:`nonfinite_parameters`
looks into the common containers (mappings, dataclasses, named tuples, arrays) so that
the message can name the parameter.  For any other object the right-hand side itself
is the witness (:func:`require_finite_rhs`).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Mapping
from typing import Any

import numpy as np

from .system import System

__all__ = ["finite_grid", "finite_state", "finite_number", "positive_number", "whole_number",
           "nonfinite_parameters", "require_finite_parameters", "require_finite_rhs"]


def _is_number(v: Any) -> bool:
    return isinstance(v, (numbers.Real, np.floating, np.integer)) and not isinstance(v, bool)


def finite_grid(values, what: str = "values", *, monotone: bool = True) -> np.ndarray:
    """``values`` as a non-empty 1-D float array, finite and (if asked) strictly monotone.

    The message names ``what``, the first offending index and its value.
    """
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} = {values!r}: must be a 1-D array of numbers") from exc
    if arr.ndim != 1 or arr.size < 1:
        raise ValueError(f"{what} must be a non-empty 1-D array of numbers, got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        k = int(bad[0])
        raise ValueError(f"{what}[{k}] = {float(arr[k])!r}: every value must be a finite number "
                         f"({bad.size} of {arr.size} are not)")
    if monotone and arr.size > 1:
        steps = np.diff(arr)
        if steps[0] == 0:
            raise ValueError(f"{what}[1] = {float(arr[1])!r} equals {what}[0]: the values must be "
                             "strictly monotone")
        sign = 1.0 if steps[0] > 0 else -1.0
        wrong = np.flatnonzero(~(sign * steps > 0))
        if wrong.size:
            k = int(wrong[0]) + 1
            order = "increasing" if sign > 0 else "decreasing"
            raise ValueError(f"{what}[{k}] = {float(arr[k])!r} after {what}[{k - 1}] = "
                             f"{float(arr[k - 1])!r}: the values must be strictly monotone "
                             f"({order}, as the first step)")
    return arr


def finite_state(system: System, x, what: str) -> np.ndarray:
    """``x`` as a float array of shape ``(n,)`` with finite entries, ``n`` the dimension."""
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} = {x!r}: must be {system.dimension} finite numbers") from exc
    if arr.shape != (system.dimension,):
        raise ValueError(f"{what} = {arr.tolist()}: must be {system.dimension} finite numbers "
                         f"({', '.join(system.state_names)}), got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        k = int(bad[0])
        raise ValueError(f"{what} = {arr.tolist()}: component {k} ({system.state_names[k]}) is "
                         f"{float(arr[k])!r}; all {system.dimension} must be finite numbers")
    return arr


def finite_number(value, what: str) -> float:
    """``value`` as a finite float."""
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} = {value!r}: must be a finite number") from exc
    if not math.isfinite(v):
        raise ValueError(f"{what} = {value!r}: must be a finite number")
    return v


def positive_number(value, what: str, *, unit: str = "") -> float:
    """``value`` as a finite float ``> 0``."""
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} = {value!r}: must be a finite number > 0{unit}") from exc
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{what} = {value!r}: must be a finite number > 0{unit}")
    return v


def whole_number(value, what: str, minimum: int) -> int:
    """``value`` as an integer ``>= minimum`` (a float must be integral)."""
    ok = _is_number(value) and math.isfinite(float(value)) and float(value) == int(value)
    if not ok or int(value) < minimum:
        raise ValueError(f"{what} = {value!r}: must be an integer >= {minimum}")
    return int(value)


def nonfinite_parameters(p: Any) -> list[tuple[str, Any]]:
    """``(name, value)`` of the parameters of ``p`` that are NaN or infinite.

    Looks into a mapping, a dataclass or a named tuple (one level; array-valued
    entries count when any element is not finite).  Returns ``[]`` for any other
    object, whose parameters the engine cannot see.
    """
    if isinstance(p, Mapping):
        items = list(p.items())
    elif dataclasses.is_dataclass(p) and not isinstance(p, type):
        items = [(f.name, getattr(p, f.name)) for f in dataclasses.fields(p)]
    elif isinstance(p, tuple) and hasattr(p, "_asdict"):
        items = list(p._asdict().items())
    else:
        return []
    bad = []
    for name, v in items:
        if _is_number(v):
            if not math.isfinite(float(v)):
                bad.append((str(name), float(v)))
        elif isinstance(v, np.ndarray) and v.dtype.kind in "fc" and not np.all(np.isfinite(v)):
            bad.append((str(name), v))
    return bad


def require_finite_parameters(p: Any, what: str = "p") -> None:
    """Raise :class:`ValueError` naming every non-finite parameter of ``p``."""
    bad = nonfinite_parameters(p)
    if bad:
        listed = ", ".join(f"{name!r} = {value!r}" for name, value in bad)
        noun, verb = ("parameter", "is") if len(bad) == 1 else ("parameters", "are")
        raise ValueError(f"{noun} {listed} of {what} {verb} not finite: every parameter must "
                         "be a finite number")


def require_finite_rhs(system: System, p: Any, x: np.ndarray, what: str) -> np.ndarray:
    """``f(x, p)``, or a :class:`ValueError` if it is not finite at the finite state ``x``.

    The message names the non-finite parameters when ``p`` shows them; otherwise it
    says that the right-hand side is not finite at ``x``.
    """
    require_finite_parameters(p)
    with np.errstate(all="ignore"):
        f = np.asarray(system.rhs(x, p), dtype=float)
    if not np.all(np.isfinite(f)):
        raise ValueError(f"the right-hand side f({what}) = {f.tolist()} is not finite at "
                         f"{what} = {np.asarray(x).tolist()}: a parameter or the state is outside "
                         "the domain of the system")
    return f
