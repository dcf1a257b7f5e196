"""One legend per figure, built from what is drawn, and plain-text notes beside it.

A legend entry stands for a mark on the canvas: :func:`figure_legend` collects the
labelled artists of the given axes, keeps those that draw something (a line or marker
with at least one finite point, a visible patch or collection), and lists each label
once for the whole figure.  A style entry that stands for several coloured curves (a
grey dashed line meaning "unstable") is a proxy handle, given only when
:func:`style_drawn` finds that style among the drawn lines.  What is absent (no Hopf
point, no class change) and values that differ between panels go into a note
(:func:`note`), plain text placed beside the panel, never into an entry without a mark.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence

import numpy as np
from matplotlib.collections import Collection
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

__all__ = ["is_drawn", "drawn_entries", "figure_legend", "style_drawn", "note", "NOTE_STYLE",
           "coinciding_curves"]

#: Markers smaller than this [pt] get this size in the legend, so that they can be seen.
LEGEND_MARKER_SIZE = 4.0
#: Text style of the notes.
NOTE_STYLE = {"fontsize": 6.5, "color": "0.15", "linespacing": 1.35}


def is_drawn(artist) -> bool:
    """Whether ``artist`` puts something on the canvas: a visible line or marker with at
    least one finite point, or a visible patch or non-empty collection."""
    if not artist.get_visible():
        return False
    if isinstance(artist, Line2D):
        x = np.asarray(artist.get_xdata(), float)
        y = np.asarray(artist.get_ydata(), float)
        return bool(x.size and y.size and np.any(np.isfinite(x) & np.isfinite(y)))
    if isinstance(artist, Collection):
        return any(len(p.vertices) for p in artist.get_paths())
    return isinstance(artist, Patch)


def drawn_entries(axes: Iterable) -> dict[str, object]:
    """Label -> first drawn artist with that label, over ``axes`` in order (labels that
    start with ``_`` are matplotlib's "no legend" labels and are skipped)."""
    entries: dict[str, object] = {}
    for ax in axes:
        for artist in (*ax.lines, *ax.patches, *ax.collections):
            label = str(artist.get_label())
            if label and not label.startswith("_") and label not in entries \
                    and is_drawn(artist):
                entries[label] = artist
    return entries


def style_drawn(axes: Iterable, *, linestyle: str | None = None,
                marker: str | None = None) -> bool:
    """Whether some drawn line of ``axes`` has this line style and/or this marker
    (``linestyle="none"`` matches marker-only lines)."""
    for ax in axes:
        for line in ax.lines:
            if not is_drawn(line):
                continue
            style = line.get_linestyle()
            if linestyle is not None and style != _LINESTYLES.get(linestyle, linestyle):
                continue
            if marker is not None and line.get_marker() != marker:
                continue
            return True
    return False


_LINESTYLES = {"-": "-", "solid": "-", "--": "--", "dashed": "--", ":": ":", "dotted": ":",
               "-.": "-.", "dashdot": "-.", "none": "None", "None": "None", "": "None"}


def _readable(handle):
    """A copy of a point-cloud handle with a marker large enough to see in the legend."""
    if isinstance(handle, Line2D) and handle.get_linestyle() == "None" \
            and handle.get_markersize() < LEGEND_MARKER_SIZE:
        return Line2D([], [], linestyle="none", marker=handle.get_marker(),
                      ms=LEGEND_MARKER_SIZE, color=handle.get_color(),
                      mfc=handle.get_markerfacecolor(), mec=handle.get_markeredgecolor(),
                      mew=max(handle.get_markeredgewidth(), 0.6), label=handle.get_label())
    return handle


def figure_legend(fig, axes: Sequence, *, proxies: Sequence = (), loc="outside lower center",
                  ncols: int = 2, title: str | None = None, exclude: Iterable[str] = ()):
    """The figure's one legend: every label drawn on ``axes`` once, then ``proxies``
    (handles standing for a style, given by the caller only where that style is drawn).
    Returns the legend, or None when there is nothing to list."""
    skip = set(exclude)
    entries = {label: a for label, a in drawn_entries(axes).items() if label not in skip}
    for proxy in proxies:
        entries.setdefault(str(proxy.get_label()), proxy)
    if not entries:
        return None
    handles = [_readable(h) for h in entries.values()]
    return fig.legend(handles, list(entries), loc=loc, ncols=min(ncols, len(entries)),
                      title=title, title_fontsize="small")


CORNERS = ("upper left", "lower left", "upper right", "lower right")


def note(ax, lines: Sequence[str], where: str = "below"):
    """Write ``lines`` as a note beside ``ax``: centred under the x-axis label (``below``),
    to the right of the panel (``right``), or in a white box inside one of its corners
    (:data:`CORNERS`).  Returns the text artist, or None for no lines."""
    lines = [line for line in lines if line]
    if not lines:
        return None
    text = "\n".join(lines)
    if where == "right":
        return ax.annotate(text, xy=(1.0, 1.0), xycoords="axes fraction", xytext=(8, 0),
                           textcoords="offset points", ha="left", va="top", **NOTE_STYLE)
    if where in CORNERS:
        top, left = where.startswith("upper"), where.endswith("left")
        return ax.annotate(text, xy=(0.0 if left else 1.0, 1.0 if top else 0.0),
                           xycoords="axes fraction",
                           xytext=(4 if left else -4, -4 if top else 4),
                           textcoords="offset points", ha="left" if left else "right",
                           va="top" if top else "bottom", zorder=6,
                           bbox={"boxstyle": "round,pad=0.3", "fc": "white", "ec": "0.8",
                                 "alpha": 0.9}, **NOTE_STYLE)
    if where != "below":
        raise ValueError(f"note: where must be below, right or one of {', '.join(CORNERS)}, "
                         f"not {where!r}")
    anchor = ax.xaxis.label if ax.xaxis.label.get_text() else ax
    return ax.annotate(text, xy=(0.5, 0.0), xycoords=anchor, xytext=(0, -5),
                       textcoords="offset points", ha="center", va="top", **NOTE_STYLE)


def coinciding_curves(curves, fraction: float = 0.01) -> list[tuple[str, str, float]]:
    """The pairs of ``curves`` (name, x, y) that lie on top of each other at the scale of
    the plot: over the x range both cover, |y_a − y_b| (each linearly interpolated at
    the x values of both) stays within ``fraction`` of the span of all y values.
    Returns (name_a, name_b, largest |y_a − y_b|) for each such pair."""
    clean = []
    for name, x, y in curves:
        x, y = np.asarray(x, float), np.asarray(y, float)
        ok = np.isfinite(x) & np.isfinite(y)
        order = np.argsort(x[ok])
        clean.append((name, x[ok][order], y[ok][order]))
    values = [y for _, _, y in clean if y.size]
    span = float(np.ptp(np.concatenate(values))) if values else 0.0
    out = []
    for (na, xa, ya), (nb, xb, yb) in itertools.combinations(clean, 2):
        if not (xa.size and xb.size) or span <= 0:
            continue
        lo, hi = max(xa[0], xb[0]), min(xa[-1], xb[-1])
        x = np.union1d(xa[(xa >= lo) & (xa <= hi)], xb[(xb >= lo) & (xb <= hi)])
        if x.size < 2:
            continue
        diff = float(np.max(np.abs(np.interp(x, xa, ya) - np.interp(x, xb, yb))))
        if diff <= fraction * span:
            out.append((na, nb, diff))
    return out
