r"""Compiled DOP853 kernels behind :func:`dualspin.engine.batch.integrate_batch`.

The Butcher tableau, the error-estimator weights ``E3``/``E5`` and the dense-output
matrix ``D`` are SciPy's (``scipy.integrate._ivp.dop853_coefficients``), copied to
:mod:`dualspin.engine._dop853_tableau` as named constants (a test holds them equal to
SciPy's bit for bit; the copy keeps ``scipy.integrate`` out of the engine's import)
and frozen into the machine code.  The step, the error norm, the step-size control,
the initial step and the 7th-order interpolant follow ``scipy/integrate/_ivp/rk.py``
(class ``DOP853``) and ``common.py`` (``select_initial_step``), so that one trajectory
here reproduces ``solve_ivp(method="DOP853")`` up to rounding.

What the machine code does per step
-----------------------------------
The cost of a step is its twelve evaluations of the right-hand side; the rest is
kept off their way:

* the stages are written out, summing only the non-zero ``a_sj`` (as Hairer's
  ``dop853.f`` does), with the stages ``K`` stage-major (rows of length ``n``);
* a driver is built for one dimension ``n`` (``_N``), so that every loop over the
  components has a constant trip count and is unrolled;
* the 8th-order solution, the two error estimates and the error norm are one pass
  over the components, and the step-size factor ``0.9 err^(−1/8)`` (three square
  roots, each correctly rounded: within rounding of the power) is computed before
  ``f(y_new)``, which does not wait for it;
* the work arrays, the parameters and the output rows are used through views that
  Numba does not reference-count (:func:`_borrowed`): each view of a counted array
  costs two atomic operations, about a tenth of a step.  Their memory is owned by
  arrays that live across the call (the arguments, the driver's work array);
* with a bound on the growth of the divergence function ``g``
  (``divergence_lipschitz`` of the system), ``g`` is evaluated only where the bound
  cannot show ``g ≤ 0``: far from the bound the check costs a distance.

How the system enters the machine code
--------------------------------------
The functions below whose names end in ``_template`` are *not* compiled as they
stand: they call the module globals ``_RHS``, ``_DIV`` and ``_SEC0`` … ``_SEC3``
(placeholders here) and read ``_N``, ``_HAS_DIV``, ``_HAS_SEC`` and ``_HAS_LIPSCHITZ``.
:func:`build_driver` copies them into a fresh namespace in which those names are the
system's own ``@njit`` functions and constants and compiles the copies, so the
right-hand side is a direct call.  Passing the ``@njit`` functions as *arguments*
instead would also work within one process, but Numba then embeds the dispatcher's
address in the code, which it refuses to write to its on-disk cache; binding them as
globals keeps the compiled driver cacheable across processes.

The on-disk cache
-----------------
Only the driver is written to Numba's on-disk cache, under a name that carries
:func:`driver_key`: a digest of the source closures (:mod:`dualspin.sources`) of
every module defining a function compiled into it, of those functions' bytecode
and frozen globals, of the dimension and events it is built for, and of the Python,
NumPy, Numba and llvmlite versions.  A driver is thus loaded only if nothing it was
built from has changed, however far away (reordering the fields of
:mod:`dualspin.model.parameters` moves the slots the right-hand side reads);
comments and docstrings do not cause a rebuild.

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

Right-hand sides that depend on time
------------------------------------
A system is autonomous by default, ``x' = f(x, p)``.  A driver built with
``time_dependent`` integrates ``x' = f(t, x, p)`` instead: the templates call the
right-hand side through ``_rhs_at(t, x, p, out)``, bound to one of two adapters, and
evaluate stage ``s`` at ``t + c_s h`` (the nodes ``C{s}`` of the tableau; the three
stages of the dense output likewise).  For an autonomous system the adapter drops the
time, whose arithmetic is then dead code: its driver computes what it computed before,
bit for bit.  Time starts at 0 in every run.

Sections
--------
A driver carries up to :data:`MAX_SECTIONS` section functions ``s_0 … s_3``, and the
call chooses at run time which one it watches (``section_index``, −1 for none).  A
system's Poincaré sections and its plain trajectories thus share one driver and one
compilation: choosing costs one integer comparison per step, against the seconds of
compiling a driver per section.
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
from numba import njit
from numba.core import cgutils
from numba.core import types as nbtypes
from numba.core.dispatcher import Dispatcher
from numba.extending import intrinsic

from ..sources import module_file, source_digest
from . import _dop853_tableau as T

__all__ = ["STATUS_OK", "STATUS_DIVERGED", "STATUS_FAILED", "build_driver", "driver_key"]

# -- the method (its coefficients are compile-time constants in _dop853_tableau) ----------
N_STAGES = 12             # stages of the 8th-order step
N_STAGES_EXTENDED = 16    # + f(y_new) (first same as last) + 3 for the dense output
INTERPOLATOR_POWER = 7    # degree of the interpolant
WORK_ROWS = N_STAGES_EXTENDED + INTERPOLATOR_POWER + 6   # K, F and six states per trajectory

# Step-size control of rk.py: h_new = h · min(MAX, max(MIN, SAFETY · err^(−1/(q+1)))), q = 7
# (the power as three square roots, in _step).
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
INITIAL_STEP_EXPONENT = 1.0 / 8.0

LIPSCHITZ_MARGIN = 1e-6  # share of |g| kept for rounding where g is not evaluated
ROOT_RTOL = 1e-12        # relative time tolerance of the event root finder
ROOT_MAX_ITER = 200    # Illinois + bisection fallback converges far sooner
MAX_SECTIONS = 4       # section functions one driver carries (_SEC0 … _SEC3)

STATUS_OK = 0          # reached t_end
STATUS_DIVERGED = 1    # divergence bound crossed or the state became non-finite
STATUS_FAILED = 2      # step size underflow or max_steps reached

# Placeholders: rebound to the system's functions in each compiled copy of the templates.
_RHS = None
_DIV = None
_SEC0 = _SEC1 = _SEC2 = _SEC3 = None     # the system's sections, unused slots _no_section
_HAS_DIV = False
_HAS_SEC = False          # the driver carries at least one section
_HAS_LIPSCHITZ = False
_N = 0        # the dimension n of the system; 0: read from the state at run time
# ... and to the compiled copies of the templates, which call each other by these names.
_rhs_at = None            # f at (t, x): one of the two adapters above
_dimension = _dense_eval = _below_bound = _step = _dense = _initial_step = None
_section_value = _event_value = _locate = _integrate_one = None


# -- system-independent kernels ------------------------------------------------------------
@intrinsic
def _borrowed(typingctx, array):
    """A view of ``array`` that holds no reference to its memory.

    Numba counts the references to an array's memory and updates the count, with an
    atomic operation, whenever a view is made, passed on or dropped.  The view made
    here has no memory-info pointer, so all of that is skipped: it must not outlive
    the array it views (here: the arguments and the work array of one trajectory).
    """
    if not isinstance(array, nbtypes.Array):
        return None

    def codegen(context, builder, signature, args):
        src = context.make_array(array)(context, builder, value=args[0])
        out = context.make_array(array)(context, builder)
        out.meminfo = cgutils.get_null_value(out.meminfo.type)
        out.parent = cgutils.get_null_value(out.parent.type)
        out.nitems = src.nitems
        out.itemsize = src.itemsize
        out.data = src.data
        out.shape = src.shape
        out.strides = src.strides
        return out._getvalue()

    return array(array), codegen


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


# -- templates calling the system (see the module docstring) -------------------------------
def _autonomous_rhs_template(t, x, p, out):
    """``f(x, p)`` into ``out``: the right-hand side of an autonomous system, the time
    ``t`` unused (its computation is dead code once inlined)."""
    _RHS(x, p, out)


def _timed_rhs_template(t, x, p, out):
    """``f(t, x, p)`` into ``out``: a right-hand side that depends on time."""
    _RHS(t, x, p, out)


def _dimension_template(y):
    """``n``: the constant ``_N`` of a driver built for one dimension, else ``y.size``."""
    return _N if _N > 0 else y.size


def _below_bound_template(x, x_ref, g_ref, weights):
    r"""Whether ``g(x) ≤ 0`` follows from ``g(x_ref) = g_ref`` and the bound on ``g``'s growth.

    With ``|g(x) − g(x′)| ≤ ‖w∘(x − x′)‖₂`` for all states, ``g(x) ≤ g_ref + ‖w∘(x − x_ref)‖₂``,
    which is ``≤ 0`` when the distance is at most ``−g_ref``; the test keeps
    ``LIPSCHITZ_MARGIN·|g_ref|`` of it for the rounding of ``g`` and of the distance.
    """
    if not (-np.inf < g_ref <= 0.0):
        return False
    d2 = 0.0
    for i in range(_dimension(x)):
        d = weights[i] * (x[i] - x_ref[i])
        d2 += d * d
    reach = g_ref * (1.0 - LIPSCHITZ_MARGIN)
    return d2 <= reach * reach


def _dense_eval_template(theta, y_old, F, out):
    """Evaluate the 7th-order interpolant at ``θ = (τ − t_old)/h`` into ``out``.

    Horner-like nesting of rk.py's ``Dop853DenseOutput``: the factors alternate
    between ``θ`` and ``1 − θ``, innermost ``F[6]``.
    """
    phi = 1.0 - theta
    for i in range(_dimension(y_old)):
        acc = F[6, i] * theta
        acc = (acc + F[5, i]) * phi
        acc = (acc + F[4, i]) * theta
        acc = (acc + F[3, i]) * phi
        acc = (acc + F[2, i]) * theta
        acc = (acc + F[1, i]) * phi
        acc = (acc + F[0, i]) * theta
        out[i] = y_old[i] + acc


def _step_template(t, y, h, p, K, y_new, tmp, rtol, atol):
    r"""One DOP853 step of size ``h`` from ``y``, ``K[0] = f(y)``; returns its error ``err``.

    Stages ``k_s = f(y + h Σ_{j<s} a_{sj} k_j)``, ``s = 2 … 12``, into ``K[1:12]`` (only
    the non-zero ``a_{sj}`` of the tableau are summed), then in one pass over the
    components the 8th-order solution ``y_new = y + h Σ_j b_j k_j``, the estimators
    ``e5 = Σ_j E5_j k_j``, ``e3 = Σ_j E3_j k_j`` and, with
    ``sc_i = atol_i + rtol·max(|y_i|, |y_new_i|)``, the sums of squares of ``e5/sc``
    and ``e3/sc`` (HNW I, §II.10):

        ``err = |h| ‖e5/sc‖² / sqrt(n (‖e5/sc‖² + 0.01 ‖e3/sc‖²))``.

    As ``h e5 = O(h⁶)`` and ``h e3 = O(h⁴)``, ``err = O(h⁸)``: hence the exponent
    ``−1/8`` of the step control.  The step is accepted when ``err < 1``.
    ``f(y_new)`` goes to ``K[12]``: it is the next step's ``k_1``.  ``err`` is +∞ when
    ``y_new`` or ``f(y_new)`` is not finite (``x·0`` is NaN exactly for non-finite ``x``).
    """
    n = _dimension(y)
    for i in range(n):
        tmp[i] = y[i] + h * (T.A2_1 * K[0, i])
    _rhs_at(t + T.C2 * h, tmp, p, K[1])
    for i in range(n):
        tmp[i] = y[i] + h * (T.A3_1 * K[0, i] + T.A3_2 * K[1, i])
    _rhs_at(t + T.C3 * h, tmp, p, K[2])
    for i in range(n):
        tmp[i] = y[i] + h * (T.A4_1 * K[0, i] + T.A4_3 * K[2, i])
    _rhs_at(t + T.C4 * h, tmp, p, K[3])
    for i in range(n):
        tmp[i] = y[i] + h * (T.A5_1 * K[0, i] + T.A5_3 * K[2, i] + T.A5_4 * K[3, i])
    _rhs_at(t + T.C5 * h, tmp, p, K[4])
    for i in range(n):
        tmp[i] = y[i] + h * (T.A6_1 * K[0, i] + T.A6_4 * K[3, i] + T.A6_5 * K[4, i])
    _rhs_at(t + T.C6 * h, tmp, p, K[5])
    for i in range(n):
        tmp[i] = y[i] + h * (T.A7_1 * K[0, i] + T.A7_4 * K[3, i] + T.A7_5 * K[4, i]
                             + T.A7_6 * K[5, i])
    _rhs_at(t + T.C7 * h, tmp, p, K[6])
    for i in range(n):
        tmp[i] = y[i] + h * (T.A8_1 * K[0, i] + T.A8_4 * K[3, i] + T.A8_5 * K[4, i]
                             + T.A8_6 * K[5, i] + T.A8_7 * K[6, i])
    _rhs_at(t + T.C8 * h, tmp, p, K[7])
    for i in range(n):
        tmp[i] = y[i] + h * (T.A9_1 * K[0, i] + T.A9_4 * K[3, i] + T.A9_5 * K[4, i]
                             + T.A9_6 * K[5, i] + T.A9_7 * K[6, i] + T.A9_8 * K[7, i])
    _rhs_at(t + T.C9 * h, tmp, p, K[8])
    for i in range(n):
        tmp[i] = y[i] + h * (T.A10_1 * K[0, i] + T.A10_4 * K[3, i] + T.A10_5 * K[4, i]
                             + T.A10_6 * K[5, i] + T.A10_7 * K[6, i] + T.A10_8 * K[7, i]
                             + T.A10_9 * K[8, i])
    _rhs_at(t + T.C10 * h, tmp, p, K[9])
    for i in range(n):
        tmp[i] = y[i] + h * (T.A11_1 * K[0, i] + T.A11_4 * K[3, i] + T.A11_5 * K[4, i]
                             + T.A11_6 * K[5, i] + T.A11_7 * K[6, i] + T.A11_8 * K[7, i]
                             + T.A11_9 * K[8, i] + T.A11_10 * K[9, i])
    _rhs_at(t + T.C11 * h, tmp, p, K[10])
    for i in range(n):
        tmp[i] = y[i] + h * (T.A12_1 * K[0, i] + T.A12_4 * K[3, i] + T.A12_5 * K[4, i]
                             + T.A12_6 * K[5, i] + T.A12_7 * K[6, i] + T.A12_8 * K[7, i]
                             + T.A12_9 * K[8, i] + T.A12_10 * K[9, i] + T.A12_11 * K[10, i])
    _rhs_at(t + T.C12 * h, tmp, p, K[11])
    err5 = 0.0
    err3 = 0.0
    finite = 0.0
    for i in range(n):
        k1, k6, k7, k8 = K[0, i], K[5, i], K[6, i], K[7, i]
        k9, k10, k11, k12 = K[8, i], K[9, i], K[10, i], K[11, i]
        b = (T.B1 * k1 + T.B6 * k6 + T.B7 * k7 + T.B8 * k8 + T.B9 * k9 + T.B10 * k10 + T.B11 * k11
             + T.B12 * k12)
        e5 = (T.E5_1 * k1 + T.E5_6 * k6 + T.E5_7 * k7 + T.E5_8 * k8 + T.E5_9 * k9 + T.E5_10 * k10
              + T.E5_11 * k11 + T.E5_12 * k12)
        e3 = (T.E3_1 * k1 + T.E3_6 * k6 + T.E3_7 * k7 + T.E3_8 * k8 + T.E3_9 * k9 + T.E3_10 * k10
              + T.E3_11 * k11 + T.E3_12 * k12)
        yi = y[i] + h * b
        y_new[i] = yi
        finite += yi * 0.0
        sc = atol[i] + max(abs(y[i]), abs(yi)) * rtol
        err5 += (e5 / sc) ** 2
        err3 += (e3 / sc) ** 2
    if err5 == 0.0 and err3 == 0.0:
        err = 0.0
        scale = np.inf
    else:
        err = abs(h) * err5 / math.sqrt((err5 + 0.01 * err3) * n)
        scale = SAFETY / math.sqrt(math.sqrt(math.sqrt(err)))
    # f(y_new) last: the step control above does not wait for it (nor it for them).
    _rhs_at(t + h, y_new, p, K[12])
    for i in range(n):
        finite += K[12, i] * 0.0
    if finite != 0.0:
        return np.inf, 0.0
    return err, scale


def _dense_template(t, y_old, y_new, h, p, K, F, tmp):
    """Coefficients ``F`` (7, n) of the interpolant on the step just accepted.

    Three extra stages (14–16 of the extended tableau, into ``K[13:16]``) are
    evaluated only for steps that need interpolation; ``F[0:3]`` make the
    interpolant match ``y`` and ``f`` at both ends (``f(y_old) = K[0]``,
    ``f(y_new) = K[12]``), ``F[3:7] = h D K``.
    """
    n = _dimension(y_old)
    for i in range(n):
        tmp[i] = y_old[i] + h * (T.A14_1 * K[0, i] + T.A14_7 * K[6, i] + T.A14_8 * K[7, i]
                                 + T.A14_9 * K[8, i] + T.A14_10 * K[9, i] + T.A14_11 * K[10, i]
                                 + T.A14_12 * K[11, i] + T.A14_13 * K[12, i])
    _rhs_at(t + T.C14 * h, tmp, p, K[13])
    for i in range(n):
        tmp[i] = y_old[i] + h * (T.A15_1 * K[0, i] + T.A15_6 * K[5, i] + T.A15_7 * K[6, i]
                                 + T.A15_8 * K[7, i] + T.A15_11 * K[10, i] + T.A15_12 * K[11, i]
                                 + T.A15_13 * K[12, i] + T.A15_14 * K[13, i])
    _rhs_at(t + T.C15 * h, tmp, p, K[14])
    for i in range(n):
        tmp[i] = y_old[i] + h * (T.A16_1 * K[0, i] + T.A16_6 * K[5, i] + T.A16_7 * K[6, i]
                                 + T.A16_8 * K[7, i] + T.A16_9 * K[8, i] + T.A16_13 * K[12, i]
                                 + T.A16_14 * K[13, i] + T.A16_15 * K[14, i])
    _rhs_at(t + T.C16 * h, tmp, p, K[15])
    for i in range(n):
        dy = y_new[i] - y_old[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2.0 * dy - h * (K[12, i] + K[0, i])
        F[3, i] = h * (T.D4_1 * K[0, i] + T.D4_6 * K[5, i] + T.D4_7 * K[6, i] + T.D4_8 * K[7, i]
                       + T.D4_9 * K[8, i] + T.D4_10 * K[9, i] + T.D4_11 * K[10, i]
                       + T.D4_12 * K[11, i] + T.D4_13 * K[12, i] + T.D4_14 * K[13, i]
                       + T.D4_15 * K[14, i] + T.D4_16 * K[15, i])
        F[4, i] = h * (T.D5_1 * K[0, i] + T.D5_6 * K[5, i] + T.D5_7 * K[6, i] + T.D5_8 * K[7, i]
                       + T.D5_9 * K[8, i] + T.D5_10 * K[9, i] + T.D5_11 * K[10, i]
                       + T.D5_12 * K[11, i] + T.D5_13 * K[12, i] + T.D5_14 * K[13, i]
                       + T.D5_15 * K[14, i] + T.D5_16 * K[15, i])
        F[5, i] = h * (T.D6_1 * K[0, i] + T.D6_6 * K[5, i] + T.D6_7 * K[6, i] + T.D6_8 * K[7, i]
                       + T.D6_9 * K[8, i] + T.D6_10 * K[9, i] + T.D6_11 * K[10, i]
                       + T.D6_12 * K[11, i] + T.D6_13 * K[12, i] + T.D6_14 * K[13, i]
                       + T.D6_15 * K[14, i] + T.D6_16 * K[15, i])
        F[6, i] = h * (T.D7_1 * K[0, i] + T.D7_6 * K[5, i] + T.D7_7 * K[6, i] + T.D7_8 * K[7, i]
                       + T.D7_9 * K[8, i] + T.D7_10 * K[9, i] + T.D7_11 * K[10, i]
                       + T.D7_12 * K[11, i] + T.D7_13 * K[12, i] + T.D7_14 * K[13, i]
                       + T.D7_15 * K[14, i] + T.D7_16 * K[15, i])


def _initial_step_template(y0, f0, p, t_end, rtol, atol, y1, f1):
    """``select_initial_step`` of SciPy (HNW I, §II.4): the first trial step [s].

    ``d0 = ‖y0/sc‖``, ``d1 = ‖f0/sc‖`` (RMS norms, ``sc = atol + rtol|y0|``);
    ``h0 = 0.01 d0/d1`` (or 1e-6 for tiny ``d0``/``d1``); one explicit Euler step
    gives ``d2 = ‖(f(y0 + h0 f0) − f0)/sc‖/h0`` and
    ``h1 = (0.01/max(d1, d2))^(1/8)``; the step is ``min(100 h0, h1, t_end)``.
    """
    n = _dimension(y0)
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
    _rhs_at(h0, y1, p, f1)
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


def _section_value_template(k, x, p):
    """``s_k(x, p)``, the value of the driver's section ``k`` (0 ≤ k < ``MAX_SECTIONS``)."""
    if k == 0:
        return _SEC0(x, p)
    if k == 1:
        return _SEC1(x, p)
    if k == 2:
        return _SEC2(x, p)
    return _SEC3(x, p)


def _event_value_template(which, sign, x, p):
    """``sign · s_which(x, p)`` (``which ≥ 0``) or ``sign · g(x, p)`` (``which < 0``); NaN
    counts as +∞ (beyond the event)."""
    if which >= 0:
        v = sign * _section_value(which, x, p)
    else:
        v = sign * _DIV(x, p)
    if v != v:
        return np.inf
    return v


def _locate_template(which, sign, p, a, fa, b, fb, t_old, h, y_old, F, buf):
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
        fc = _event_value(which, sign, buf, p)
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
                            section_direction, section_index, rtol, atol, lipschitz, max_steps,
                            samples, saved, final_state, cross_time, cross_state, work):
    """Integrate one trajectory over ``[0, t_end]``; fill its rows of the outputs.

    Returns ``(status, final_time, n_accepted, n_rejected, n_crossings)``.
    ``samples``/``saved``/``cross_*`` must arrive NaN-filled: entries after a stop
    are simply not written.
    """
    n = _dimension(x0)
    # Views without reference counts (_borrowed) of the arguments and of the work
    # array, all of which outlive this call; views of those views are uncounted too.
    work = _borrowed(work)
    K = work[:N_STAGES_EXTENDED]              # stage-major: row s is k_{s+1}
    F = work[N_STAGES_EXTENDED:N_STAGES_EXTENDED + INTERPOLATOR_POWER]
    r = N_STAGES_EXTENDED + INTERPOLATOR_POWER
    y, y_new, tmp, y_stop, buf = work[r], work[r + 1], work[r + 2], work[r + 3], work[r + 4]
    x_ref = work[r + 5]                       # where g was last evaluated
    f = K[0]                                  # f(y): the first stage of every step
    _copy(x0, y)
    p, atol, lipschitz = _borrowed(p), _borrowed(atol), _borrowed(lipschitz)
    samples, saved, final_state = _borrowed(samples), _borrowed(saved), _borrowed(final_state)
    cross_time, cross_state = _borrowed(cross_time), _borrowed(cross_state)
    sample_time, save_time = _borrowed(sample_time), _borrowed(save_time)
    save_order = _borrowed(save_order)
    n_samples = sample_time.size
    n_saved = save_time.size
    max_crossings = cross_time.size
    i_sample = 0
    i_save = 0
    n_cross = 0
    n_acc = 0
    n_rej = 0

    _rhs_at(0.0, y, p, f)
    stop = not _all_finite(f)
    g_prev = -1.0
    g_prev_known = True                        # g_prev is g(y), evaluated
    if _HAS_DIV:
        g_prev = _DIV(y, p)
        if not (g_prev <= 0.0):
            stop = True
    g_ref = g_prev
    _copy(y, x_ref)
    while i_sample < n_samples and sample_time[i_sample] <= 0.0:
        _copy(y, samples[i_sample])
        i_sample += 1
    while i_save < n_saved and save_time[i_save] <= 0.0:
        _copy(y, saved[save_order[i_save]])
        i_save += 1
    _copy(y, final_state)
    if stop:
        return STATUS_DIVERGED, 0.0, 0, 0, 0
    watch = _HAS_SEC and section_index >= 0    # a section is watched
    s_prev = 0.0
    if watch:
        s_prev = _section_value(section_index, y, p)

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
            err, scale = _step(t, y, h, p, K, y_new, tmp, rtol, atol)
            nonfinite = not math.isfinite(err)
            if err < 1.0:
                factor = min(MAX_FACTOR, scale)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                break
            # A non-finite trial (err = inf, scale = 0) shrinks by MIN_FACTOR, as in rk.py.
            h_abs *= max(MIN_FACTOR, scale)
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
        g_new_known = True
        if _HAS_DIV:
            if _HAS_LIPSCHITZ and _below_bound(y_new, x_ref, g_ref, lipschitz):
                g_new_known = False
            else:
                g_new = _DIV(y_new, p)
                diverged = not (g_new <= 0.0)
                if _HAS_LIPSCHITZ:
                    g_ref = g_new
                    _copy(y_new, x_ref)
        crossing = False
        s_new = 0.0
        if watch:
            s_new = _section_value(section_index, y_new, p)
            crossing = (n_cross < max_crossings and t_new >= transient
                        and _crosses(s_prev, s_new, section_direction))
        if (diverged or crossing or (i_sample < n_samples and sample_time[i_sample] < t_new)
                or (i_save < n_saved and save_time[i_save] < t_new)):
            _dense(t, y, y_new, h, p, K, F, tmp)

        t_stop = t_new
        if diverged:
            if not g_prev_known:
                g_prev = _DIV(y, p)
            gb = g_new if g_new == g_new else np.inf
            t_stop = _locate(-1, 1.0, p, t, g_prev, t_new, gb, t, h, y, F, buf)
            _dense_eval((t_stop - t) / h, y, F, y_stop)
            if watch:
                # The section is watched up to the divergence, not to the step's end.
                s_new = _section_value(section_index, y_stop, p)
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
            tc = _locate(section_index, sign, p, t, sign * s_prev, t_stop, sign * s_new, t, h, y, F, buf)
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
        for i in range(n):                    # first same as last
            K[0, i] = K[N_STAGES, i]
        g_prev = g_new
        g_prev_known = g_new_known

    _copy(y, final_state)
    return STATUS_OK, t_end, n_acc, n_rej, n_cross


def _driver_template(params, x0, order, t_end, transient, sample_time, save_time, save_order,
                     section_direction, section_index, rtol, atol, lipschitz, max_steps,
                     samples, saved, final_time, final_state, status, n_steps, n_rejected,
                     cross_time, cross_state, n_crossings):
    """The trajectories ``order[j]`` of a chunk, in turn.

    The driver runs without the GIL (``nogil``): the batch integrator calls it from
    one thread per core, each with its own ``order`` (every ``threads``-th trajectory,
    so that each thread's share spans the whole chunk: costs in a parameter sweep are
    correlated with the index), and each writes only its own rows of the outputs.
    Threads of Python instead of a ``prange`` loop: Numba's parallel transformation
    costs a quarter of a driver's compile time and starts its thread pool in every
    process that loads the driver, while a call of a few long trajectories gains
    nothing from it.  ``lipschitz`` holds the
    weights of the bound on the divergence function's growth (read only by a driver
    built with ``lipschitz``).  Each trajectory has a work array of its own
    (``WORK_ROWS`` rows of ``n``), alive across its integration.
    """
    for j in range(order.size):
        i = order[j]
        work = np.empty((WORK_ROWS, _dimension(x0[i])))
        st, tf, na, nr, nc = _integrate_one(
            params[i], x0[i], t_end, transient, sample_time, save_time, save_order,
            section_direction, section_index, rtol, atol, lipschitz, max_steps, samples[i], saved[i],
            final_state[i], cross_time[i], cross_state[i], work)
        status[i] = st
        final_time[i] = tf
        n_steps[i] = na
        n_rejected[i] = nr
        n_crossings[i] = nc


_TEMPLATES = {
    "_dimension": _dimension_template,
    "_dense_eval": _dense_eval_template,
    "_below_bound": _below_bound_template,
    "_step": _step_template,
    "_dense": _dense_template,
    "_initial_step": _initial_step_template,
    "_section_value": _section_value_template,
    "_event_value": _event_value_template,
    "_locate": _locate_template,
    "_integrate_one": _integrate_one_template,
}


_INLINED = ("_dimension", "_dense_eval", "_below_bound", "_step", "_dense")

#: The adapter that calls the system's right-hand side, by whether it takes the time.
_RHS_ADAPTERS = {False: _autonomous_rhs_template, True: _timed_rhs_template}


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


def _dimension_constant(dimension) -> int:
    """``dimension`` as the constant ``_N`` of a driver: an integer >= 1, or 0 for None."""
    if dimension is None:
        return 0
    if isinstance(dimension, bool) or not isinstance(dimension, (int, np.integer)) or dimension < 1:
        raise ValueError(f"dimension = {dimension!r}: must be None or an integer >= 1 "
                         "(the number of states)")
    return int(dimension)


def _sections(sections) -> tuple:
    """``sections`` (None, one ``@njit`` function or a sequence of them) as a tuple of at
    most :data:`MAX_SECTIONS` functions."""
    if sections is None:
        return ()
    out = tuple(sections) if isinstance(sections, (tuple, list)) else (sections,)
    if len(out) > MAX_SECTIONS:
        raise ValueError(f"{len(out)} sections: a driver carries at most {MAX_SECTIONS}")
    return out


def driver_key(rhs, divergence=None, sections=(), dimension=None, lipschitz=False,
               time_dependent=False) -> str | None:
    """SHA-256 (hex) of everything the compiled driver of one system depends on.

    That is: the source closure (:func:`dualspin.sources.source_digest`) of every
    module defining a function compiled into the driver — the system's ``rhs``,
    ``divergence`` and ``sections``, every ``@njit`` function they call, this module's
    templates and helpers — so a change in any module those import (the parameter
    slots that :mod:`dualspin.model.parameters` fixes, say) counts; the bytecode of
    those functions and the values of the globals Numba freezes into them (slot
    indices, the Butcher tableau); which events are watched; the ``dimension`` the
    driver is specialised to (None: any); whether the right-hand side takes the time;
    and the Python, NumPy, Numba and llvmlite versions.  Comments, docstrings and formatting do not count.
    None when no such key can be given (see :func:`_kernel_code`): the driver is then
    not cached on disk.
    """
    div = _never_diverges if divergence is None else divergence
    secs = _sections(sections)
    code = _kernel_code([rhs, div, *(secs or (_no_section,)), *_TEMPLATES.values(),
                         _RHS_ADAPTERS[bool(time_dependent)], _driver_template])
    if code is None:
        return None
    modules, texts = code
    parts = [f"python {sys.version}", f"numpy {np.__version__}",
             f"numba {numba.__version__}", f"llvmlite {llvmlite.__version__}",
             f"divergence {divergence is not None} sections {len(secs)}",
             f"dimension {_dimension_constant(dimension)}",
             f"lipschitz {bool(lipschitz) and divergence is not None}",
             f"time {bool(time_dependent)}"]
    try:
        for root in sorted(modules):
            names = sorted(modules[root])
            parts.append(f"closure {' '.join(names)} {source_digest(*names, root=root)}")
    except (OSError, SyntaxError, UnicodeDecodeError):
        return None                      # the source on disk is unreadable: do not cache
    parts.extend(texts)
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()


def build_driver(rhs, divergence=None, sections=(), dimension=None, lipschitz=False,
                 time_dependent=False):
    """Compile (or load from Numba's on-disk cache) the batch driver for one system.

    ``dimension`` is the number of states ``n`` the driver is built for: it enters
    the machine code as a constant, so that every loop over the components has a
    fixed trip count (unrolled and vectorised); the driver then accepts states of
    that size only.  None builds a driver for any ``n``, read from the state.
    Returns ``(driver, disk_cached)``.  The compiled copy's qualified name carries
    :func:`driver_key`, so a driver is loaded from the cache only if nothing it
    depends on has changed since it was written, and every system has its own
    cache entry.  Without a key (``disk_cached`` False) the driver is compiled in
    every process.  Compilation is lazy: it happens at the first call.
    ``sections`` (one ``@njit`` function or up to :data:`MAX_SECTIONS` of them) are the
    section functions the driver can watch; its ``section_index`` argument chooses
    one (−1: none).  With ``time_dependent`` the right-hand side is
    ``rhs(t, x, p, out)``, called at the time of each stage (``t + c_s h``); the
    divergence and section functions stay functions of ``(x, p)``.
    """
    div = _never_diverges if divergence is None else divergence
    secs = _sections(sections)
    slots = secs + (_no_section,) * (MAX_SECTIONS - len(secs))
    namespace = dict(globals())
    n = _dimension_constant(dimension)
    namespace.update(_RHS=rhs, _DIV=div, _HAS_DIV=divergence is not None,
                     _HAS_SEC=bool(secs), _N=n,
                     _HAS_LIPSCHITZ=bool(lipschitz) and divergence is not None,
                     **{f"_SEC{k}": fn for k, fn in enumerate(slots)})
    key = driver_key(rhs, divergence, secs, dimension, lipschitz, time_dependent)
    disk_cached = key is not None
    digest = key[:24] if key is not None else "uncached"
    label = (re.sub(r"\W", "_", getattr(rhs, "__name__", "rhs"))[:40] + f"_n{n}"
             + ("_t" if time_dependent else ""))
    templates = {"_rhs_at": _RHS_ADAPTERS[bool(time_dependent)], **_TEMPLATES}
    for name, template in templates.items():
        fn = types.FunctionType(template.__code__, namespace, name)
        fn.__qualname__ = f"{name}_{label}_{digest}"
        fn.__doc__ = template.__doc__
        namespace[name] = njit(fn, inline="always" if name in _INLINED or name == "_rhs_at"
                               else "never")
    fn = types.FunctionType(_driver_template.__code__, namespace, "_driver")
    fn.__qualname__ = f"dop853_batch_{label}_{digest}"
    fn.__doc__ = _driver_template.__doc__
    return njit(cache=disk_cached, nogil=True)(fn), disk_cached
