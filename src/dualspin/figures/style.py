"""The publication style shared by every figure, and the figure output (the input checks
are :mod:`dualspin.figures.inputs`).

Figures are built on :class:`matplotlib.figure.Figure` with an Agg canvas, so they
never touch pyplot's global state or the interactive backend.  Sizes are for a
journal page: :data:`COLUMN_WIDTH` for one column, :data:`PAGE_WIDTH` for two.
The colour cycle is the Okabe–Ito palette, which stays distinguishable under the
common forms of colour-vision deficiency.
"""

from __future__ import annotations

import contextlib
import os
import re
from collections.abc import Iterator

import matplotlib
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..io import atomic_path

__all__ = ["COLUMN_WIDTH", "PAGE_WIDTH", "OKABE_ITO", "REFERENCE_GREY", "RC", "styled",
           "new_figure", "panel_label", "save", "feature_point_key"]

#: Width of one journal column and of the full page [inch].
COLUMN_WIDTH = 3.5
PAGE_WIDTH = 7.2

#: Okabe–Ito colours (black omitted: it is kept for reference markers).
OKABE_ITO = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442"]

#: Colour of reference curves (e.g. the no-wind run).
REFERENCE_GREY = "#7f7f7f"

#: rcParams of the style; applied while a figure is built and saved.
RC = {
    "font.family": "serif",
    "font.serif": ["DejaVu Serif"],
    "mathtext.fontset": "dejavuserif",
    "font.size": 8.0,
    "axes.titlesize": 8.0,
    "axes.labelsize": 8.0,
    "xtick.labelsize": 7.0,
    "ytick.labelsize": 7.0,
    "legend.fontsize": 6.5,
    "legend.frameon": True,
    "legend.framealpha": 0.85,
    "legend.edgecolor": "0.8",
    "legend.handlelength": 2.2,
    "axes.prop_cycle": matplotlib.cycler(color=OKABE_ITO),
    "axes.linewidth": 0.6,
    "axes.grid": True,
    "grid.linewidth": 0.4,
    "grid.color": "0.88",
    "axes.axisbelow": True,
    "lines.linewidth": 0.9,
    "lines.markersize": 4.0,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "svg.fonttype": "path",
}

#: Raster resolution of the PNG output [dots per inch].
PNG_DPI = 200


@contextlib.contextmanager
def styled() -> Iterator[None]:
    """Apply :data:`RC` for the duration of the block (build and save inside it)."""
    with matplotlib.rc_context(RC):
        yield


def new_figure(width: float, height: float) -> Figure:
    """An empty figure of ``width`` × ``height`` inches on an Agg canvas, laid out by
    matplotlib's constrained layout.  Call inside :func:`styled`."""
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def panel_label(ax, index: int) -> None:
    """Write the panel label ``(a)``, ``(b)``, ... at the top-left corner above ``ax``."""
    ax.set_title(f"({chr(ord('a') + index)})", loc="left", fontweight="bold")


def save(fig: Figure, out_base: str | os.PathLike) -> None:
    """Write ``out_base.png`` (200 dpi) and ``out_base.svg``, each atomically.

    The layout is computed once, for the PNG, and the SVG keeps it: both files show
    the same layout, and the second save does not lay the figure out again (a third
    of a figure job's time).  Both are the figure's canvas as it is: constrained layout
    keeps every artist inside it (a legend below the axes as a figure legend
    ``"outside lower center"``), so no tight bounding box, which costs a further draw
    per file, is needed.  Parent directories are created; a failed write leaves
    any earlier file in place.
    """
    base = os.fspath(out_base)
    with styled():
        for fmt, extra in (("png", {"dpi": PNG_DPI}), ("svg", {})):
            with atomic_path(f"{base}.{fmt}") as tmp:
                fig.savefig(tmp, format=fmt, **extra)
            fig.set_layout_engine("none")         # freeze the layout just drawn


def feature_point_key(name: str) -> tuple:
    """Sort key ordering feature points by number: FP1, FP2, ..., FP10."""
    return tuple(int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name))
