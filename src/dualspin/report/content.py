"""The report's fixed prose: the titles of the paper's sections, the verdicts and checks in
words, and the plain explanation of the Hopf question; what each figure shows and what
the paper says about it come from the figure's own module (:data:`FIGURE_INFO`).

Numbers never appear here: the paper's values come from the paper data file and the
reproduced ones from the pipeline's outputs.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..figures.catalog import figure_catalog

__all__ = ["FigureInfo", "FIGURE_INFO", "SECTION_TITLES", "VERDICT_TEXT", "HOPF_PROTOCOL",
           "HOPF_RIGOROUS", "CHECK_TEXT", "SIGN_TEXT", "section_key", "figure_info",
           "check_text"]


@dataclass(frozen=True)
class FigureInfo:
    """One figure of the report.

    ``claims`` is a regular expression matched against a claim's paper section (e.g.
    ``4.3 Fig. 6``) or, for claims the paper does not list, against its id;
    ``figures`` names the ``figure`` attributes of the Datasets drawn in it.
    """

    name: str
    title: str
    shows: str
    paper: str
    claims: str
    figures: tuple[str, ...] = ()
    category: str = ""


#: Every figure of the report, in the paper's order, from the declarations of the figure
#: modules (:mod:`dualspin.figures.catalog`).
FIGURE_INFO = tuple(FigureInfo(d.name, d.title, d.shows, d.paper, d.claims, d.figures,
                               d.category)
                    for d in figure_catalog().values())

#: Leading number of a paper section -> its title in the report.
SECTION_TITLES = {
    "4.1": "§4.1 Wind-induced response: phase trajectories, equilibria, Table 3",
    "4.2": "§4.2 The projection-sequence method",
    "4.3": "§4.3 Bifurcation in air density",
    "4.4.1": "§4.4.1 Instability from the nonlinear static moment",
    "4.4.2": "§4.4.2 Instability from the nonlinear damping moment",
    "4.4.3": "§4.4.3 Causes of the instability",
}

#: Verdict -> what it means, for the legend of the table.
VERDICT_TEXT = {
    "reproduced": "within the tolerance, or the direction or check the paper states holds",
    "deviates": "outside the tolerance, or the stated direction or check fails",
    "recorded": "computed, with no paper value to compare",
    "pending": "a claim of the paper that no configured study computes",
    "consistent": "a check of the pipeline against itself (not the paper's) that holds",
    "inconsistent": "a check of the pipeline against itself that fails",
}

#: The checks of the table in words, by claim id: (pattern, what holds, how the value is
#: shown).  The table prints "w_z2 destabilises first: yes" and the value after it
#: (``{value}`` stands for the value with its unit); an empty template marks a value
#: that only codes the outcome (1 for yes), which is then not printed.
CHECK_TEXT = (
    (r"^eig\..*\.class$", "stable focus", ""),
    (r"\.wz_first$", "w_z2 destabilises first", "lateral minus vertical {value}"),
    (r"\.no_divergence$", "no run diverges", "{value} diverged"),
    (r"^equilibrium\.fp1_resists_better$", "FP1 resists the wind better",
     "shift at FP2 / FP1 {value}"),
)

#: A direction the paper states, by the sign of its code (−1, 0, +1).
SIGN_TEXT = {-1: "negative", 0: "zero", 1: "positive"}

HOPF_PROTOCOL = (
    "The paper integrates the motion for 7 s, drops the first part as transient, samples δ1 at "
    "a fixed interval and sets the samples of successive densities side by side (Fig. 6). Where "
    "the samples stop collapsing to one point it reads a Hopf bifurcation, and the oscillation "
    "it sees at ρ = 0.35 kg m⁻³ it calls a limit cycle (Fig. 7). In a 7-s window, though, an "
    "oscillation that dies away slowly looks just like one that goes on for ever, so this "
    "reading cannot tell a Hopf bifurcation from weak damping.")

HOPF_RIGOROUS = (
    "A Hopf bifurcation happens where a complex pair of eigenvalues of the equilibrium crosses "
    "the imaginary axis: its real part, the damping rate of that mode, changes sign. The first "
    "Lyapunov coefficient l1 at that point says which kind it is: for l1 < 0 (supercritical) a "
    "small stable limit cycle grows out of the equilibrium, which is what the paper describes; "
    "for l1 > 0 (subcritical) the cycle born there is unstable and no small stable oscillation "
    "exists. The hopf study follows the equilibrium in ρ with its eigenvalues, locates the "
    "crossing by root finding, computes l1, continues the periodic orbits from the Hopf point by "
    "shooting (their stability from the Floquet multipliers, folds where the branch turns), and "
    "runs the motion at ρ = 0.35 kg m⁻³ far beyond 7 s to see whether the oscillation lasts.")


def section_key(section: str) -> tuple:
    """Sort key of a section label such as ``4.4.1 Fig. 10``: its number, as integers."""
    number = section.split(" ", 1)[0]
    if not re.fullmatch(r"\d+(\.\d+)*", number):
        return (999,)
    return tuple(int(p) for p in number.split("."))


def figure_info(name: str) -> FigureInfo:
    """The :class:`FigureInfo` of figure ``name``; a plain one for figures not listed."""
    for info in FIGURE_INFO:
        if info.name == name:
            return info
    return FigureInfo(name, name, "", "", r"(?!)", (name,))


def check_text(claim: str) -> tuple[str, str] | None:
    """(what holds, value template) of a check of :data:`CHECK_TEXT`; None if not one."""
    for pattern, holds, value in CHECK_TEXT:
        if re.search(pattern, claim):
            return holds, value
    return None
