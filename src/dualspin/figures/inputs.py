"""Input checks of the figures: errors that name the file, the figure and what is missing.

Input: a study Dataset (read from a NetCDF file or built in memory), the name of the
figure function that needs it (``who``) and which of its inputs it is (``label``).
Output: nothing, or an :class:`~dualspin.io.InputError` (a ValueError) whose message
opens with the file the Dataset was read from (when it was read from one), then the
figure, then what the input lacks.  No Matplotlib: the figures' data modules check their
inputs with it before anything is drawn.
"""

from __future__ import annotations

from collections.abc import Iterable

from ..io import InputError, source_of

__all__ = ["input_error", "require_variables"]


def input_error(who: str, message: str, ds=None) -> InputError:
    """An :class:`~dualspin.io.InputError` for figure ``who``: opens with the file ``ds``
    was read from (when there is one), then ``message``."""
    source = source_of(ds) if ds is not None else ""
    return InputError(f"{source + ': ' if source else ''}{who}: {message}")


def require_variables(ds, names: Iterable[str], who: str, label: str) -> None:
    """Raise :class:`~dualspin.io.InputError` (a ValueError) naming what ``ds`` lacks
    among variables/attributes.

    ``names`` lists variable or coordinate names; an entry ``"attrs:x"`` asks for the
    attribute ``x``.  The message opens with the file ``ds`` was read from (when it was
    read from one); ``who`` (the figure function) and ``label`` (which input) follow.
    """
    missing = []
    for name in names:
        if name.startswith("attrs:"):
            if name.removeprefix("attrs:") not in ds.attrs:
                missing.append(f"attribute {name.removeprefix('attrs:')}")
        elif name not in ds.variables:
            missing.append(name)
    if missing:
        source = source_of(ds)
        raise InputError(f"{source + ': ' if source else ''}{who}: {label} lacks "
                         f"{', '.join(missing)}")
