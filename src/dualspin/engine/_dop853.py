r"""Compiled DOP853 kernels behind :func:`dualspin.engine.batch.integrate_batch`.

The Butcher tableau, the error-estimator weights ``E3``/``E5`` and the dense-output
matrix ``D`` are SciPy's (``scipy.integrate._ivp.dop853_coefficients``), read once
at import and frozen into the machine code as constants.  The step, the error norm,
the step-size control, the initial step and the 7th-order interpolant follow
``scipy/integrate/_ivp/rk.py`` (class ``DOP853``) and ``common.py``
(``select_initial_step``) line by line, so that one trajectory here reproduces
``solve_ivp(method="DOP853")`` up to rounding.

How the system enters the machine code
--------------------------------------
The functions below whose names end in ``_template`` are *not* compiled as they
stand: they call the module globals ``_RHS``, ``_DIV`` and ``_SEC`` (placeholders
here).  :func:`build_driver` copies them into a fresh namespace in which those
names are the system's own ``@njit`` functions and compiles the copies, so the
right-hand side is a direct, inlinable call.  Passing the ``@njit`` functions as
*arguments* instead would also work within one process, but Numba then embeds the
dispatcher's address in the code, which it refuses to write to its on-disk cache;
binding them as globals keeps the compiled driver cacheable across processes.

The on-disk cache
-----------------
Only the driver is written to Numba's on-disk cache, under a name that carries
:func:`driver_key`: a digest of the source closures (:mod:`dualspin.sources`) of
every module defining a function compiled into it, of those functions' bytecode
and frozen globals, and of the Python, NumPy, Numba and llvmlite versions.  A
driver is thus loaded only if nothing it was built from has changed, however far
away (reordering the fields of :mod:`dualspin.model.parameters` moves the slots
the right-hand side reads); comments and docstrings do not cause a rebuild.

The rule that keeps this true: **a kernel that is compiled into a driver — a
right-hand side, a divergence or section function, any helper they call, the
helpers below — is a plain** ``@njit`` **without** ``cache=True``.  The driver's
cache entry holds their machine code; a callee with a cache of its own would,
when the driver is rebuilt, be loaded from Numba's cache, which checks only the
stamp of the callee's own file and so can hand back code built on stale
constants.  Closures and functions without a source file give a driver compiled
in every process (``disk_cached`` False).

Per-step event handling (all on the dense output of the accepted step
``[t, t + h]``, ``θ = (τ − t)/h``):

* divergence ``g(x, p) > 0`` (or ``g`` non-finite) at the end of the step: the
  first root of ``g`` in the step is located by the Illinois variant of regula
  falsi, to ``|Δτ| ≤ 1e-12 |t + h|``;
* sample and save times inside the step are interpolated;
* a sign change of the section function ``s(x, p)`` between the ends of the step
  (in the requested direction) is located in the same way.
"""

from __future__ import annotations

import hashlib
import math
import re
import sys
import types
from pathlib import Path

import llvmlite
import numba
import numpy as np
from numba import njit, prange
from numba.core.dispatcher import Dispatcher
from scipy.integrate._ivp import dop853_coefficients as _coefficients

from ..sources import module_file, source_digest

__all__ = ["STATUS_OK", "STATUS_DIVERGED", "STATUS_FAILED", "build_driver", "driver_key"]

# -- Butcher tableau (compile-time constants) ----------------------------------------------
N_STAGES = int(_coefficients.N_STAGES)                        # 12 stages of the 8th-order step
N_STAGES_EXTENDED = int(_coefficients.N_STAGES_EXTENDED)      # + FSAL + 3 for dense output
INTERPOLATOR_POWER = int(_coefficients.INTERPOLATOR_POWER)    # 7: degree of the interpolant
A = np.ascontiguousarray(_coefficients.A, dtype=np.float64)   # (16, 16), lower triangular
B = np.ascontiguousarray(_coefficients.B, dtype=np.float64)   # (12,)
E3 = np.ascontiguousarray(_coefficients.E3, dtype=np.float64)  # (13,) 3rd-order estimator
E5 = np.ascontiguousarray(_coefficients.E5, dtype=np.float64)  # (13,) 5th-order estimator
D = np.ascontiguousarray(_coefficients.D, dtype=np.float64)   # (4, 16) dense-output rows 3..6

# Step-size control of rk.py: h_new = h · min(MAX, max(MIN, SAFETY · err^(−1/(q+1)))), q = 7.
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
ERROR_EXPONENT = -1.0 / 8.0
INITIAL_STEP_EXPONENT = 1.0 / 8.0

ROOT_RTOL = 1e-12      # relative time tolerance of the event root finder
ROOT_MAX_ITER = 200    # Illinois + bisection fallback converges far sooner

STATUS_OK = 0          # reached t_end
STATUS_DIVERGED = 1    # divergence bound crossed or the state became non-finite
STATUS_FAILED = 2      # step size underflow or max_steps reached

# Placeholders: rebound to the system's functions in each compiled copy of the templates.
_RHS = None
_DIV = None
_SEC = None
_HAS_DIV = False
_HAS_SEC = False
# ... and to the compiled copies of the templates, which call each other by these names.
_stages = _step = _dense = _initial_step = _event_value = _locate = _integrate_one = None


# -- system-independent kernels ------------------------------------------------------------
@njit
def _all_finite(x):
    for i in range(x.size):
        if not math.isfinite(x[i]):
            return False
    return True


@njit
def _ulp(t):
    """``nextafter(t, +inf) − t`` for ``t ≥ 0``: SciPy's ``min_step`` is ten of these."""
    return np.nextafter(t, np.inf) - t


@njit
def _crosses(s_old, s_new, direction):
    """Sign change of the section function over a step, in ``direction`` (+1, −1, 0 both)."""
    up = s_old < 0.0 and s_new >= 0.0
    down = s_old > 0.0 and s_new <= 0.0
    return (up and direction >= 0) or (down and direction <= 0)


@njit
def _copy(src, dst):
    # An explicit loop: slice assignment expands to far more IR (broadcast checks)
    # in a function compiled once per system.
    for i in range(src.size):
        dst[i] = src[i]


@njit
def _error_norm(K, h, y, y_new, rtol, atol):
    r"""DOP853's combined error estimate (HNW I, §II.10).

    With ``sc_i = atol_i + rtol·max(|y_i|, |y_new_i|)``, ``e5 = Σ_j E5_j K_j`` and
    ``e3 = Σ_j E3_j K_j`` (sums of squares over the components ``i``):

        ``err = |h| ‖e5/sc‖² / sqrt(n (‖e5/sc‖² + 0.01 ‖e3/sc‖²))``.

    As ``h e5 = O(h⁶)`` and ``h e3 = O(h⁴)``, ``err = O(h⁸)``: hence the exponent
    ``−1/8`` of the step control.  The step is accepted when ``err < 1``.
    """
    n = y.size
    err5 = 0.0
    err3 = 0.0
    for i in range(n):
        sc = atol[i] + max(abs(y[i]), abs(y_new[i])) * rtol
        e5 = 0.0
        e3 = 0.0
        for j in range(N_STAGES + 1):
            e5 += E5[j] * K[j, i]
            e3 += E3[j] * K[j, i]
        err5 += (e5 / sc) ** 2
        err3 += (e3 / sc) ** 2
    if err5 == 0.0 and err3 == 0.0:
        return 0.0
    return abs(h) * err5 / math.sqrt((err5 + 0.01 * err3) * n)


@njit
def _dense_eval(theta, y_old, F, out):
    """Evaluate the 7th-order interpolant at ``θ = (τ − t_old)/h`` into ``out``.

    Horner-like nesting of rk.py's ``Dop853DenseOutput``: the factors alternate
    between ``θ`` and ``1 − θ``, innermost ``F[6]``.
    """
    for i in range(y_old.size):
        acc = 0.0
        for k in range(INTERPOLATOR_POWER - 1, -1, -1):
            acc += F[k, i]
            if (INTERPOLATOR_POWER - 1 - k) % 2 == 0:
                acc *= theta
            else:
                acc *= 1.0 - theta
        out[i] = y_old[i] + acc


# -- templates calling the system (see the module docstring) -------------------------------
def _stages_template(y, h, p, K, tmp, first, last):
    """Stages ``K[s] = f(y + h Σ_{j<s} A[s, j] K[j])`` for ``first ≤ s < last``."""
    n = y.size
    for s in range(first, last):
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += A[s, j] * K[j, i]
            tmp[i] = y[i] + acc * h
        _RHS(tmp, p, K[s])


def _step_template(y, f, h, p, K, y_new, f_new, tmp):
    """One DOP853 step of size ``h`` from ``(y, f = f(y))``: stages into ``K[0:13]``.

    Writes the 8th-order solution into ``y_new`` and ``f(y_new)`` into ``f_new`` and
    ``K[12]`` (first same as last: it is the next step's ``f``).
    """
    n = y.size
    for i in range(n):
        K[0, i] = f[i]
    _stages(y, h, p, K, tmp, 1, N_STAGES)
    for i in range(n):
        acc = 0.0
        for j in range(N_STAGES):
            acc += B[j] * K[j, i]
        y_new[i] = y[i] + h * acc
    _RHS(y_new, p, f_new)
    for i in range(n):
        K[N_STAGES, i] = f_new[i]


def _dense_template(y_old, y_new, f_new, h, p, K, F, tmp):
    """Coefficients ``F`` (7, n) of the interpolant on the step just accepted.

    Three extra stages (rows 13–15 of the extended tableau) are evaluated only
    for steps that need interpolation; ``F[0:3]`` make the interpolant match
    ``y`` and ``f`` at both ends, ``F[3:7] = h D K``.
    """
    n = y_old.size
    _stages(y_old, h, p, K, tmp, N_STAGES + 1, N_STAGES_EXTENDED)
    for i in range(n):
        dy = y_new[i] - y_old[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2.0 * dy - h * (f_new[i] + K[0, i])
        for r in range(INTERPOLATOR_POWER - 3):
            acc = 0.0
            for j in range(N_STAGES_EXTENDED):
                acc += D[r, j] * K[j, i]
            F[3 + r, i] = h * acc


def _initial_step_template(y0, f0, p, t_end, rtol, atol, y1, f1):
    """``select_initial_step`` of SciPy (HNW I, §II.4): the first trial step [s].

    ``d0 = ‖y0/sc‖``, ``d1 = ‖f0/sc‖`` (RMS norms, ``sc = atol + rtol|y0|``);
    ``h0 = 0.01 d0/d1`` (or 1e-6 for tiny ``d0``/``d1``); one explicit Euler step
    gives ``d2 = ‖(f(y0 + h0 f0) − f0)/sc‖/h0`` and
    ``h1 = (0.01/max(d1, d2))^(1/8)``; the step is ``min(100 h0, h1, t_end)``.
    """
    n = y0.size
    d0 = 0.0
    d1 = 0.0
    for i in range(n):
        sc = atol[i] + abs(y0[i]) * rtol
        d0 += (y0[i] / sc) ** 2
        d1 += (f0[i] / sc) ** 2
    d0 = math.sqrt(d0 / n)
    d1 = math.sqrt(d1 / n)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, t_end)
    for i in range(n):
        y1[i] = y0[i] + h0 * f0[i]
    _RHS(y1, p, f1)
    d2 = 0.0
    for i in range(n):
        sc = atol[i] + abs(y0[i]) * rtol
        d2 += ((f1[i] - f0[i]) / sc) ** 2
    d2 = math.sqrt(d2 / n) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** INITIAL_STEP_EXPONENT
    h = min(100.0 * h0, h1, t_end)
    # A non-finite f(y0 + h0 f0) must not poison the controller: fall back to h0
    # and let the rejection logic shrink the step.
    if not (h > 0.0 and math.isfinite(h)):
        h = h0
    return h


def _event_value_template(use_section, sign, x, p):
    """``sign · s(x, p)`` or ``sign · g(x, p)``; NaN counts as +∞ (beyond the event)."""
    if use_section:
        v = sign * _SEC(x, p)
    else:
        v = sign * _DIV(x, p)
    if v != v:
        return np.inf
    return v


def _locate_template(use_section, sign, p, a, fa, b, fb, t_old, h, y_old, F, buf):
    """Root of the event function on ``[a, b]`` ⊂ step, with ``fa ≤ 0 < fb`` (after ``sign``).

    Illinois method (regula falsi whose retained end has its value halved when it
    is kept twice) on the dense output, falling back to bisection whenever the
    secant point is not strictly inside the bracket (e.g. an infinite value).
    Stops when the bracket is shorter than ``1e-12 |b|``; returns the end with the
    smaller ``|value|``.
    """
    tol = ROOT_RTOL * abs(b)
    side = 0
    for _ in range(ROOT_MAX_ITER):
        if b - a <= tol:
            break
        c = (a * fb - b * fa) / (fb - fa)
        if not (a < c < b):
            c = 0.5 * (a + b)
            if not (a < c < b):
                break
        _dense_eval((c - t_old) / h, y_old, F, buf)
        fc = _event_value(use_section, sign, buf, p)
        if fc > 0.0:
            b, fb = c, fc
            if side == 1:
                fa *= 0.5
            side = 1
        elif fc < 0.0:
            a, fa = c, fc
            if side == -1:
                fb *= 0.5
            side = -1
        else:
            return c
    if abs(fb) < abs(fa):
        return b
    return a


def _integrate_one_template(p, x0, t_end, transient, sample_time, save_time, save_order,
                            section_direction, rtol, atol, max_steps,
                            samples, saved, final_state, cross_time, cross_state):
    """Integrate one trajectory over ``[0, t_end]``; fill its rows of the outputs.

    Returns ``(status, final_time, n_accepted, n_rejected, n_crossings)``.
    ``samples``/``saved``/``cross_*`` must arrive NaN-filled: entries after a stop
    are simply not written.
    """
    n = x0.size
    K = np.empty((N_STAGES_EXTENDED, n))
    F = np.empty((INTERPOLATOR_POWER, n))
    y = np.empty(n)
    _copy(x0, y)
    y_new = np.empty(n)
    f = np.empty(n)
    f_new = np.empty(n)
    tmp = np.empty(n)
    y_stop = np.empty(n)
    buf = np.empty(n)
    n_samples = sample_time.size
    n_saved = save_time.size
    max_crossings = cross_time.size
    i_sample = 0
    i_save = 0
    n_cross = 0
    n_acc = 0
    n_rej = 0

    _RHS(y, p, f)
    stop = not _all_finite(f)
    g_prev = -1.0
    if _HAS_DIV:
        g_prev = _DIV(y, p)
        if not (g_prev <= 0.0):
            stop = True
    while i_sample < n_samples and sample_time[i_sample] <= 0.0:
        _copy(y, samples[i_sample])
        i_sample += 1
    while i_save < n_saved and save_time[i_save] <= 0.0:
        _copy(y, saved[save_order[i_save]])
        i_save += 1
    _copy(y, final_state)
    if stop:
        return STATUS_DIVERGED, 0.0, 0, 0, 0
    s_prev = 0.0
    if _HAS_SEC:
        s_prev = _SEC(y, p)

    t = 0.0
    h_abs = _initial_step(y, f, p, t_end, rtol, atol, tmp, buf)
    while t < t_end:
        min_step = 10.0 * _ulp(t)
        if h_abs < min_step:
            h_abs = min_step
        rejected = False
        nonfinite = False
        failed = False
        # Trial steps until one is accepted (rk.py, RungeKutta._step_impl).
        while True:
            if h_abs < min_step:
                failed = True
                break
            if n_acc + n_rej >= max_steps:
                failed = True
                nonfinite = False
                break
            t_new = t + h_abs
            if t_new > t_end:
                t_new = t_end
            h = t_new - t
            h_abs = h
            _step(y, f, h, p, K, y_new, f_new, tmp)
            if _all_finite(y_new) and _all_finite(f_new):
                err = _error_norm(K, h, y, y_new, rtol, atol)
                nonfinite = not math.isfinite(err)
            else:
                err = np.inf
                nonfinite = True
            if err < 1.0:
                if err == 0.0:
                    factor = MAX_FACTOR
                else:
                    factor = min(MAX_FACTOR, SAFETY * err ** ERROR_EXPONENT)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                break
            # A non-finite trial (err = inf) shrinks by MIN_FACTOR, as in rk.py.
            h_abs *= max(MIN_FACTOR, SAFETY * err ** ERROR_EXPONENT)
            rejected = True
            n_rej += 1
        if failed:
            # The state is that of the last accepted (finite) step.  Shrinking to
            # underflow because every trial went non-finite is a divergence.
            _copy(y, final_state)
            if nonfinite:
                return STATUS_DIVERGED, t, n_acc, n_rej, n_cross
            return STATUS_FAILED, t, n_acc, n_rej, n_cross
        n_acc += 1

        # The events of this step decide whether the dense output (three more
        # evaluations of f) is needed; it is computed at most once per step.
        diverged = False
        g_new = -1.0
        if _HAS_DIV:
            g_new = _DIV(y_new, p)
            diverged = not (g_new <= 0.0)
        crossing = False
        s_new = 0.0
        if _HAS_SEC:
            s_new = _SEC(y_new, p)
            crossing = (n_cross < max_crossings and t_new >= transient
                        and _crosses(s_prev, s_new, section_direction))
        if (diverged or crossing or (i_sample < n_samples and sample_time[i_sample] < t_new)
                or (i_save < n_saved and save_time[i_save] < t_new)):
            _dense(y, y_new, f_new, h, p, K, F, tmp)

        t_stop = t_new
        if diverged:
            gb = g_new if g_new == g_new else np.inf
            t_stop = _locate(False, 1.0, p, t, g_prev, t_new, gb, t, h, y, F, buf)
            _dense_eval((t_stop - t) / h, y, F, y_stop)
            if _HAS_SEC:
                # The section is watched up to the divergence, not to the step's end.
                s_new = _SEC(y_stop, p)
                crossing = (n_cross < max_crossings and t_stop >= transient
                            and _crosses(s_prev, s_new, section_direction))

        while i_sample < n_samples and sample_time[i_sample] <= t_stop:
            ts = sample_time[i_sample]
            if ts == t_new and not diverged:
                _copy(y_new, samples[i_sample])
            else:
                _dense_eval((ts - t) / h, y, F, samples[i_sample])
            i_sample += 1
        while i_save < n_saved and save_time[i_save] <= t_stop:
            ts = save_time[i_save]
            row = save_order[i_save]
            if ts == t_new and not diverged:
                _copy(y_new, saved[row])
            else:
                _dense_eval((ts - t) / h, y, F, saved[row])
            i_save += 1

        if crossing:
            sign = 1.0 if s_prev < 0.0 else -1.0
            tc = _locate(True, sign, p, t, sign * s_prev, t_stop, sign * s_new, t, h, y, F, buf)
            # The crossing found in the step that contains the end of the transient
            # may itself precede it.
            if tc >= transient:
                cross_time[n_cross] = tc
                _dense_eval((tc - t) / h, y, F, cross_state[n_cross])
                n_cross += 1
        s_prev = s_new

        if diverged:
            _copy(y_stop, final_state)
            return STATUS_DIVERGED, t_stop, n_acc, n_rej, n_cross
        t = t_new
        y, y_new = y_new, y
        f, f_new = f_new, f
        g_prev = g_new

    _copy(y, final_state)
    return STATUS_OK, t_end, n_acc, n_rej, n_cross


def _driver_template(params, x0, order, t_end, transient, sample_time, save_time, save_order,
                     section_direction, rtol, atol, max_steps, samples, saved, final_time,
                     final_state, status, n_steps, n_rejected, cross_time, cross_state,
                     n_crossings):
    """All trajectories ``order[j]`` of a chunk, in parallel over ``j``.

    Numba's ``prange`` hands each thread one contiguous block of ``j``; ``order``
    interleaves the trajectories so that each block spans the whole chunk (costs
    in a parameter sweep are correlated with the index).
    """
    for j in prange(order.size):
        i = order[j]
        st, tf, na, nr, nc = _integrate_one(
            params[i], x0[i], t_end, transient, sample_time, save_time, save_order,
            section_direction, rtol, atol, max_steps, samples[i], saved[i], final_state[i],
            cross_time[i], cross_state[i])
        status[i] = st
        final_time[i] = tf
        n_steps[i] = na
        n_rejected[i] = nr
        n_crossings[i] = nc


_TEMPLATES = {
    "_stages": _stages_template,
    "_step": _step_template,
    "_dense": _dense_template,
    "_initial_step": _initial_step_template,
    "_event_value": _event_value_template,
    "_locate": _locate_template,
    "_integrate_one": _integrate_one_template,
}


@njit
def _never_diverges(x, p):
    return -1.0


@njit
def _no_section(x, p):
    return 1.0


def _module_root(name: str, file: Path) -> Path:
    """Directory of the top-level package of module ``name`` loaded from ``file``.

    The file itself for a module outside any package (a script, a test file).
    """
    depth = name.count(".")
    if file.name == "__init__.py":
        return file.parents[depth]
    return file if depth == 0 else file.parents[depth - 1]


def _code_text(code: types.CodeType, doc: str | None = None) -> list[str]:
    """Bytecode, names and constants of ``code`` and of the code objects nested in it.

    A function's docstring ``doc`` (its first constant) is left out.
    """
    out = [f"code {code.co_name} {code.co_code.hex()} {' '.join(code.co_names)}"]
    for k, const in enumerate(code.co_consts):
        if k == 0 and const is doc:
            continue
        if isinstance(const, types.CodeType):
            out.extend(_code_text(const))
        elif isinstance(const, frozenset):          # its repr's order varies with the hash seed
            out.append(f"const frozenset {sorted(map(repr, const))}")
        else:
            out.append(f"const {const!r}")
    return out


def _names(code: types.CodeType) -> set[str]:
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            names |= _names(const)
    return names


def _frozen(value) -> str | None:
    """Text of a global that Numba freezes into the machine code; None for anything else."""
    if isinstance(value, np.ndarray):
        data = hashlib.sha256(np.ascontiguousarray(value).tobytes()).hexdigest()
        return f"array {value.dtype.str} {value.shape} {data}"
    if isinstance(value, (bool, int, float, complex, str, bytes, np.generic)) or value is None:
        return repr(value)
    if isinstance(value, tuple):
        items = [_frozen(v) for v in value]
        return None if None in items else "(" + ", ".join(items) + ")"
    return None


def _kernel_code(functions) -> tuple[dict[Path, set[str]], list[str]] | None:
    """The modules and the code of ``functions`` and of every ``@njit`` function they call.

    Follows the globals each function names (``f`` or ``module.f``) to the
    dispatchers it calls.  Returns ``({top-level package dir: {module, ...}}, texts)``
    with the bytecode of each function and the values of the globals it freezes, or
    None when the code cannot be tied to a source file: a closure, a function made
    outside a file (``exec``, an interactive session) or one whose module's file on
    disk is not the file it was compiled from.
    """
    todo = list(functions)
    seen: set = set()
    modules: dict[Path, set[str]] = {}
    texts: list[str] = []
    while todo:
        fn = todo.pop(0)
        fn = getattr(fn, "py_func", fn)
        if fn in seen:
            continue
        seen.add(fn)
        if fn.__closure__:
            return None
        name = fn.__module__ or ""
        file = getattr(sys.modules.get(name), "__file__", None)
        if not name or file is None:
            return None
        file = Path(file).resolve()
        root = _module_root(name, file)
        found = module_file(name, root)
        if (Path(fn.__code__.co_filename).resolve() != file or found is None
                or found.resolve() != file):
            return None
        modules.setdefault(root, set()).add(name)
        texts.append(f"function {name}.{fn.__qualname__}")
        texts.extend(_code_text(fn.__code__, fn.__doc__))
        names = _names(fn.__code__)
        for gname in sorted(names & fn.__globals__.keys()):
            value = fn.__globals__[gname]
            found_in = [(gname, value)]
            if isinstance(value, types.ModuleType):
                found_in = [(f"{gname}.{attr}", vars(value)[attr])
                            for attr in sorted(names & vars(value).keys())]
            for label, item in found_in:
                if isinstance(item, Dispatcher):
                    texts.append(f"calls {label}")
                    todo.append(item)
                elif (text := _frozen(item)) is not None:
                    texts.append(f"global {label} = {text}")
    return modules, texts


def driver_key(rhs, divergence=None, section=None) -> str | None:
    """SHA-256 (hex) of everything the compiled driver of one system depends on.

    That is: the source closure (:func:`dualspin.sources.source_digest`) of every
    module defining a function compiled into the driver — the system's ``rhs``,
    ``divergence`` and ``section``, every ``@njit`` function they call, this module's
    templates and helpers — so a change in any module those import (the parameter
    slots that :mod:`dualspin.model.parameters` fixes, say) counts; the bytecode of
    those functions and the values of the globals Numba freezes into them (slot
    indices, the Butcher tableau); which events are watched; and the Python, NumPy,
    Numba and llvmlite versions.  Comments, docstrings and formatting do not count.
    None when no such key can be given (see :func:`_kernel_code`): the driver is then
    not cached on disk.
    """
    div = _never_diverges if divergence is None else divergence
    sec = _no_section if section is None else section
    code = _kernel_code([rhs, div, sec, *_TEMPLATES.values(), _driver_template])
    if code is None:
        return None
    modules, texts = code
    parts = [f"python {sys.version}", f"numpy {np.__version__}",
             f"numba {numba.__version__}", f"llvmlite {llvmlite.__version__}",
             f"divergence {divergence is not None} section {section is not None}"]
    try:
        for root in sorted(modules):
            names = sorted(modules[root])
            parts.append(f"closure {' '.join(names)} {source_digest(*names, root=root)}")
    except (OSError, SyntaxError, UnicodeDecodeError):
        return None                      # the source on disk is unreadable: do not cache
    parts.extend(texts)
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()


def build_driver(rhs, divergence=None, section=None):
    """Compile (or load from Numba's on-disk cache) the batch driver for one system.

    Returns ``(driver, disk_cached)``.  The compiled copy's qualified name carries
    :func:`driver_key`, so a driver is loaded from the cache only if nothing it
    depends on has changed since it was written, and every system has its own
    cache entry.  Without a key (``disk_cached`` False) the driver is compiled in
    every process.  Compilation is lazy: it happens at the first call.
    """
    div = _never_diverges if divergence is None else divergence
    sec = _no_section if section is None else section
    namespace = dict(globals())
    namespace.update(_RHS=rhs, _DIV=div, _SEC=sec, _HAS_DIV=divergence is not None,
                     _HAS_SEC=section is not None)
    key = driver_key(rhs, divergence, section)
    disk_cached = key is not None
    digest = key[:24] if key is not None else "uncached"
    label = re.sub(r"\W", "_", getattr(rhs, "__name__", "rhs"))[:40]
    for name, template in _TEMPLATES.items():
        fn = types.FunctionType(template.__code__, namespace, name)
        fn.__qualname__ = f"{name}_{label}_{digest}"
        fn.__doc__ = template.__doc__
        namespace[name] = njit(fn)
    fn = types.FunctionType(_driver_template.__code__, namespace, "_driver")
    fn.__qualname__ = f"dop853_batch_{label}_{digest}"
    fn.__doc__ = _driver_template.__doc__
    return njit(cache=disk_cached, parallel=True)(fn), disk_cached
