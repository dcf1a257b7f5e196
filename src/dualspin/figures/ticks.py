"""Axis scales that say what they show: no hidden offset, narrow bands written out.

Matplotlib's default tick labels move a common offset or power of ten into a small
text at the corner of the axis, where it is easily missed, and a band a ten-thousandth
of a degree wide then reads like a trend over degrees.  :func:`band_axis` labels an
axis so that the tick labels, read with the axis label alone, give the value:

* a band at least :data:`SMALL_BAND` wide (in the axis unit) keeps plain tick labels,
  with the offset turned off;
* a narrower band of width w is ticked in units of 10^k, k = ⌊log10 w⌋ − 1 (so the band
  spans 10–100 such units), the power written in the unit bracket, ``[10⁻⁶ deg]``,
  and the band's width on a second line of the label; a band whose centre c lies
  further than :data:`OFFSET_RATIO` · w from zero is shown as the departure from a
  reference r (c rounded to 10^(k+1)), and the label says ``δ1 − r [10^k unit]``.

Tick label t then means the value r + t · 10^k in the axis unit.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.ticker import FuncFormatter, MaxNLocator, ScalarFormatter

from .labels import axis_label
from .quantity import MINUS, power_text, times_ten, with_unit

__all__ = ["SMALL_BAND", "OFFSET_RATIO", "band_axis"]

#: Bands narrower than this, in the axis unit, are ticked in a power of ten.
SMALL_BAND = 1e-2
#: A narrow band further than this many widths from zero is shown about a reference.
OFFSET_RATIO = 100.0


def _tick(value: float) -> str:
    text = f"{round(value, 6):g}"
    return "0" if text in ("-0", "0") else text.replace("-", MINUS)


def band_axis(ax, values, name: str, units: str | None, axis: str = "y") -> dict:
    """Label ``axis`` of ``ax`` as ``name [unit]`` for data ``values`` (NaN ignored), with
    the explicit scale of the module docstring for a narrow band.

    Returns ``{"exponent": k, "reference": r, "band": w}`` (k None on a plain axis).
    """
    v = np.asarray(values, float).ravel()
    v = v[np.isfinite(v)]
    target = ax.yaxis if axis == "y" else ax.xaxis
    set_label = ax.set_ylabel if axis == "y" else ax.set_xlabel
    band = float(np.ptp(v)) if v.size else math.nan
    if not (math.isfinite(band) and 0.0 < band < SMALL_BAND):
        formatter = ScalarFormatter(useOffset=False)
        formatter.set_scientific(False)
        target.set_major_formatter(formatter)
        set_label(axis_label(name, "", units))
        return {"exponent": None, "reference": 0.0, "band": band}
    exponent = math.floor(math.log10(band)) - 1
    scale = 10.0 ** exponent
    centre = (float(v.min()) + float(v.max())) / 2
    reference = 0.0
    if abs(centre) > OFFSET_RATIO * band:
        reference = round(centre / (10 * scale)) * 10 * scale
    target.set_major_locator(MaxNLocator(nbins=6, steps=[1, 2, 2.5, 5, 10]))
    target.set_major_formatter(FuncFormatter(lambda x, _pos: _tick((x - reference) / scale)))
    decimals = max(0, -(exponent + 1))
    ref_text = f"{reference:.{decimals}f}".replace("-", MINUS)
    head = name if reference == 0.0 else f"{name} {MINUS} ({with_unit(ref_text, units)})"
    width = with_unit(times_ten(band), units)
    set_label(f"{head} [{with_unit(power_text(exponent), units)}]\n"
              f"all values in a band {width} wide")
    return {"exponent": exponent, "reference": reference, "band": band}
