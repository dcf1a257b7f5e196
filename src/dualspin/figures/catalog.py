"""What each figure is, read from the module that draws it, without importing it.

A figure module declares its figures in one module-level literal, ``FIGURE_DECLARATIONS``:
a dict from the figure's name to its fields,

.. code-block:: python

    FIGURE_DECLARATIONS = {
        "fig9": {
            "draws": "wind_sequence",               # the function, (datasets, out_base)
            "order": 9,                             # place in the paper (the report's order)
            "inputs": [{"study": "projection_sequence", "figure": ["fig9"]}],
            "category": "4.3 Bifurcation in air density",
            "title": "Fig. 9 — ...",  "shows": "...",  "paper": "...",
            "claims": "Fig\\\\. 9(?![0-9])",         # the claims shown beside it (a regex)
            "caption": "...",                       # reStructuredText, for Snakemake's report
        },
    }

``inputs`` lists the study outputs the figure reads, in order: every case of
``study``, or with ``figure`` only the cases whose ``figure`` key names one of those
figures, and with ``model`` (``{"study": "hopf", "model": "rocket4"}``) only the cases
of that model.  The figure is drawn when its first selection has a case.  Being a literal,
the declaration is read from the source (:func:`dualspin.sources.module_literal`): the
workflow and the report learn every figure, its inputs and its caption without
importing Matplotlib, and a new figure is one module (plus the ``figure`` keys of its
cases in the configuration).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from ..model.catalog import DEFAULT_MODEL
from ..sources import NO_LITERAL, declared_in_package, module_literal

__all__ = ["InputSelection", "FigureDeclaration", "DECLARATIONS_NAME", "read_declarations",
           "figure_catalog"]

#: The name of the literal a figure module declares its figures in.
DECLARATIONS_NAME = "FIGURE_DECLARATIONS"

_REQUIRED = ("draws", "order", "inputs", "category", "title", "shows", "paper", "claims",
             "caption")


@dataclass(frozen=True)
class InputSelection:
    """Study outputs a figure reads: every case of ``study``, or (``figures`` given) the
    cases whose ``figure`` key names one of ``figures``; with ``model``, only the cases
    of that model (``rocket4`` for a case that names none)."""

    study: str
    figures: tuple[str, ...] | None = None
    model: str | None = None

    def cases(self, config: dict) -> list[str]:
        """The selected case names of a validated configuration, in its order."""
        block = config.get("studies", {}).get(self.study, {}).get("cases", {})
        if self.model is not None:
            block = {case: spec for case, spec in block.items()
                     if spec.get("model", DEFAULT_MODEL) == self.model}
        if self.figures is None:
            return list(block)
        chosen = []
        for case, spec in block.items():
            keys = spec.get("figure", [])
            keys = [keys] if isinstance(keys, str) else list(keys)
            if any(name in keys for name in self.figures):
                chosen.append(case)
        return chosen

    def paths(self, config: dict) -> list[str]:
        """``results/<study>/<case>.nc`` of the selected cases."""
        return [f"results/{self.study}/{case}.nc" for case in self.cases(config)]


@dataclass(frozen=True)
class FigureDeclaration:
    """One figure: where it is drawn, what it reads, and what the report says of it."""

    name: str
    module: str                     # dotted name of the drawing module
    draws: str                      # the drawing function's name in it
    order: float
    inputs: tuple[InputSelection, ...]
    category: str
    title: str
    shows: str
    paper: str
    claims: str
    caption: str
    figures: tuple[str, ...]        # the ``figure`` attributes of the Datasets it draws

    def input_paths(self, config: dict) -> list[str]:
        """Every study output the figure reads, selection by selection."""
        return [p for selection in self.inputs for p in selection.paths(config)]

    def is_drawn(self, config: dict) -> bool:
        """Whether the configuration gives the figure anything to draw: its first
        selection has a case (a figure without inputs, such as a table, always is)."""
        return not self.inputs or bool(self.inputs[0].cases(config))


def _error(path: Path, message: str) -> ValueError:
    return ValueError(f"{path}: {DECLARATIONS_NAME} {message}")


def _selection(path: Path, name: str, entry) -> InputSelection:
    if not (isinstance(entry, dict) and isinstance(entry.get("study"), str)
            and set(entry) <= {"study", "figure", "model"}
            and isinstance(entry.get("model", ""), str)):
        raise _error(path, f"{name!r}: an input must be {{'study': NAME[, 'figure': [NAMES]]"
                           f"[, 'model': NAME]}}, got {entry!r}")
    figures = entry.get("figure")
    if figures is not None and not (isinstance(figures, list | tuple) and figures
                                    and all(isinstance(f, str) for f in figures)):
        raise _error(path, f"{name!r}: 'figure' must be a non-empty list of figure names, "
                           f"got {figures!r}")
    return InputSelection(entry["study"], tuple(figures) if figures is not None else None,
                          entry.get("model"))


def _declaration(path: Path, module: str, name: str, fields) -> FigureDeclaration:
    if not isinstance(fields, dict):
        raise _error(path, f"{name!r}: must map field names to values, got {fields!r}")
    missing = [key for key in _REQUIRED if key not in fields]
    unknown = sorted(set(fields) - set(_REQUIRED) - {"figures"})
    if missing or unknown:
        raise _error(path, f"{name!r}: " + "; ".join(
            part for part in (f"missing {missing}" if missing else "",
                              f"unknown {unknown}" if unknown else "") if part))
    inputs = tuple(_selection(path, name, entry) for entry in fields["inputs"])
    own = tuple(dict.fromkeys(f for s in inputs if s.figures for f in s.figures)) or (name,)
    return FigureDeclaration(
        name=name, module=module, draws=fields["draws"], order=float(fields["order"]),
        inputs=inputs, category=fields["category"], title=fields["title"],
        shows=fields["shows"], paper=fields["paper"], claims=fields["claims"],
        caption=fields["caption"].strip(), figures=tuple(fields.get("figures", own)))


def read_declarations(path: str | Path, module: str) -> list[FigureDeclaration]:
    """The figures module ``module`` (its source file ``path``) declares; [] if none."""
    path = Path(path)
    value = module_literal(path, DECLARATIONS_NAME)
    if value is NO_LITERAL:
        return []
    if not isinstance(value, dict):
        raise _error(path, f"must be a dict of figure name -> fields, got {type(value)}")
    return [_declaration(path, module, name, fields) for name, fields in value.items()]


@lru_cache(maxsize=None)
def figure_catalog(package_dir: str | None = None) -> dict[str, FigureDeclaration]:
    """Every figure the modules of the figures package declare, in the paper's order.

    ``package_dir`` defaults to this package's directory.  Raises :class:`ValueError`
    naming the files when two modules declare the same figure.
    """
    folder = Path(package_dir) if package_dir else Path(__file__).resolve().parent
    return declared_in_package(folder, __package__, read_declarations, "figure")
