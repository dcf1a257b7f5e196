"""The report's fixed prose: what each figure shows, what the paper says about it, the
titles of the paper's sections, and the plain explanation of the Hopf question.

Numbers never appear here: the paper's values come from the paper data file and the
reproduced ones from the pipeline's outputs.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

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


FIGURE_INFO = (
    FigureInfo("fig3", "Fig. 3 — phase trajectories under steady wind",
               "δ1–δ2 paths over 7 s from the default initial state for the four wind sets of "
               "the paper, each against the no-wind path.",
               "The vertical wind w_y2 shifts the centre of the trajectory along δ1 and shrinks "
               "the δ1 amplitude; the lateral wind w_z2 shifts it along δ2 and grows the δ2 "
               "amplitude; the shift is about proportional to the wind speed; the rocket resists "
               "the same wind better at FP1 than at FP2.",
               r"Fig\. 3(?![0-9])", ("fig3",)),
    FigureInfo("fig4", "Fig. 4 — equilibrium angles of attack versus wind speed",
               "The equilibrium followed by Newton continuation in each wind component, with the "
               "least-squares slope through the origin.",
               "The equilibrium moves about linearly with the wind speed (FP1 up to 10 m s⁻¹, FP2 up "
               "to 40 m s⁻¹): w_y2 > 0 moves δ1 negative, w_z2 > 0 moves δ2 negative.",
               r"Fig\. 4(?![0-9])", ("fig4",)),
    FigureInfo("table3", "Table 3 — eigenvalues of the Jacobian at the equilibrium",
               "Paper (open markers) against reproduction (dots) in the complex plane.",
               "Every equilibrium under wind is a stable focus: two complex pairs with negative "
               "real parts, printed to two decimals.",
               r"Table 3", ("table3",)),
    FigureInfo("fig6", "Fig. 6 — δ1–ρ projection sequence",
               "δ1 sampled after the transient (the paper's 7-s protocol) for every air density, "
               "with the Hopf point from the eigenvalues and the paper's reading.",
               "Above the critical density the projection collapses to a point near δ1 = 0; below "
               "it the projection spreads further as ρ falls, which the paper reads as a Hopf "
               "bifurcation in ρ.",
               r"Fig\. 6(?![0-9])", ("fig6",)),
    FigureInfo("fig7", "Fig. 7 — the 'limit cycle' at ρ = 0.35 kg m⁻³",
               "The motion over the paper's 7-s window beside a long run at the same density.",
               "At ρ = 0.35 kg m⁻³ the trajectory is a limit cycle, a periodic solution born at the "
               "Hopf bifurcation, of the amplitude in the table.",
               r"Fig\. 7(?![0-9])", ("fig7",)),
    FigureInfo("fig8", "Fig. 8 — δ1–ρ sequences under wind",
               "The sequence of Fig. 6 at w_y2 = 0, 20 and 40 m s⁻¹, each with its own Hopf point.",
               "The three sequences look alike: the wind does not move the critical density.",
               r"Fig\. 8(?![0-9])", ("fig6", "fig8")),
    FigureInfo("fig9", "Fig. 9 — δ1–w_y2 projection sequence, linear aerodynamics",
               "δ1 sampled after the transient for every vertical wind speed at FP1.",
               "No wind speed makes the sequence diverge: with geometric nonlinearity only, wind "
               "alone does not cause a bifurcation.",
               r"Fig\. 9(?![0-9])", ("fig9",)),
    FigureInfo("fig10", "Fig. 10 — instability from the cubic static moment",
               "Sequences in m_z2 at 60 m s⁻¹ wind (a, b) and in the wind at m_z2 = 30 (c, d), with "
               "the critical values found by bisection and the paper's.",
               "Beyond a critical m_z2 (or wind speed) the amplitude grows rapidly and the motion "
               "diverges; the lateral wind w_z2 destabilises at a lower value than the vertical "
               "wind w_y2.",
               r"Fig\. 10(?![0-9])", ("fig10",)),
    FigureInfo("fig11", "Fig. 11 — instability from the cubic damping moment",
               "Sequences in m_zz2 at 60 m s⁻¹ wind (a, b) and in the wind at m_zz2 = −25 (c, d), "
               "with the critical values found by bisection and the paper's.",
               "A negative cubic damping term makes the motion diverge beyond a critical value; "
               "again w_z2 destabilises before w_y2.",
               r"Fig\. 11(?![0-9])", ("fig11",)),
    FigureInfo("fig12", "Fig. 12 — the motion near the static-moment threshold",
               "The δ1–δ2 path and the total angle of attack at m_z2 = 22.7, w_y2 = 60 m s⁻¹, with δc "
               "and δm.",
               "The oscillation amplitude δm comes close to δc = sqrt(−m_z0/m_z2), where the total "
               "static moment changes sign; a little more wind or m_z2 gives δm > δc and the "
               "static moment stops restoring: the motion diverges.",
               r"Fig\. 12(?![0-9])", ("fig12",)),
    FigureInfo("hopf", "Hopf analysis — eigenvalues and periodic orbits along ρ",
               "Not a figure of the paper: the real parts of the equilibrium's eigenvalues along "
               "ρ, and the amplitude of the equilibrium and of the periodic orbits continued from "
               "the Hopf point, solid where stable.",
               "The paper reads a Hopf bifurcation with a stable limit cycle off its projection "
               "sequences; it reports no eigenvalue crossing or Lyapunov coefficient.",
               r"^hopf\.", ()),
)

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
