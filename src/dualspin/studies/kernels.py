r"""The compiled integration drivers of the studies: which case uses which, and their warm-up.

A *driver* is the DOP853 integrator of :func:`dualspin.engine.batch.integrate_batch`
compiled together with one system's kernels: its right-hand side, its divergence
function and, if it records one, its Poincaré section.  Compiling one takes seconds
(6–7 s on an idle machine); Numba's on-disk cache then holds it for every later
process, which loads it in tenths of a second.  Two jobs that start together on a
fresh machine would both compile the driver they share.  The workflow therefore
compiles every driver its cases need in a job of its own (``dualspin kernels NAME``)
before the study jobs that use it start: the drivers compile side by side, each once,
and no study job compiles.

:data:`KERNELS` is the registry, one :class:`Kernel` per driver: the function that
builds its system, its section function, and the cases that integrate with it.  The
functions are named by dotted strings and imported only when a driver is warmed up
(:func:`warm_up`), so that the workflow reads the registry (:func:`kernels_for`,
:meth:`Kernel.code_modules`) without importing NumPy or Numba.  A new driver is one
entry; a test runs every study and holds the registry to the drivers each one
integrates with.

A warm-up integrates one trajectory of the system over :data:`WARM_UP_TIME` from the
zero state with every parameter 1 (values that keep every division of the rocket's
equations finite; the values do not matter, the argument types do): the same call as
a study's, so that exactly the machine code the studies run is compiled and cached.
"""

from __future__ import annotations

import importlib
import logging
import time
from dataclasses import dataclass
from typing import Any

__all__ = ["Kernel", "KERNELS", "kernels_for", "warm_up", "WarmUp", "WARM_UP_TIME"]

#: Simulated time of a warm-up trajectory [s]: a few steps, enough to run every kernel.
WARM_UP_TIME = 1e-3

_ROCKET = "dualspin.studies.common:rocket_compiled_system"
_ROCKET_WITH_JACOBIAN = "dualspin.studies.common:rocket_system"
_BATCH = "dualspin.engine.batch"
_VARIATIONAL = "dualspin.engine.variational"


@dataclass(frozen=True)
class Kernel:
    """One compiled driver and the cases that integrate with it.

    Attributes
    ----------
    system:
        ``"module:function"`` of a function without arguments that returns the system:
        a :class:`~dualspin.engine.batch.CompiledSystem`, or with ``variational`` an
        engine :class:`~dualspin.engine.system.System` with a compiled counterpart.
    studies:
        The studies (configuration names) whose cases integrate with this driver.
    section:
        ``"module:function"`` of the ``@njit`` section function ``s(x, p)``, or None.
    variational:
        The driver of the system's variational equations
        (:func:`dualspin.engine.variational.variational_system`), which the
        periodic-orbit analysis integrates.
    case:
        ``(key, value)`` pairs a case's specification must hold to use the driver
        (``(("component", "delta1"),)``: the δ1 sequences); empty for every case.
    """

    system: str
    studies: tuple[str, ...]
    section: str | None = None
    variational: bool = False
    case: tuple[tuple[str, str], ...] = ()

    def used_by(self, study: str, spec: dict) -> bool:
        """Whether case ``spec`` (its block under ``studies.<study>.cases``) of ``study``
        integrates with this driver."""
        return study in self.studies and all(spec.get(key) == value for key, value in self.case)

    def code_modules(self) -> tuple[str, ...]:
        """The modules whose code the driver is built from (the warm-up's code version):
        those of the system and the section, the integrator, and the variational
        equations if it integrates them."""
        modules = [self.system.split(":")[0]]
        if self.section is not None:
            modules.append(self.section.split(":")[0])
        modules.append(_BATCH)
        if self.variational:
            modules.append(_VARIATIONAL)
        return tuple(dict.fromkeys(modules))

    def describe(self) -> str:
        """One line: what the driver integrates and which cases use it."""
        what = self.system.split(":")[1] + (" (variational equations)" if self.variational else "")
        if self.section is not None:
            what += f", section {self.section.split(':')[1]}"
        cases = " and ".join(f"{key} = {value}" for key, value in self.case)
        return f"{what}; for {', '.join(self.studies)}" + (f" cases with {cases}" if cases else "")


#: Driver name -> the driver (names are file names of the workflow's stamps).
KERNELS: dict[str, Kernel] = {
    "rocket": Kernel(_ROCKET, ("phase_trajectories", "threshold", "hopf", "critical_trajectory")),
    "rocket_section_delta1": Kernel(_ROCKET, ("projection_sequence",),
                                    section="dualspin.model.compiled:rocket_delta1_rate_compiled",
                                    case=(("component", "delta1"),)),
    "rocket_section_delta2": Kernel(_ROCKET, ("projection_sequence",),
                                    section="dualspin.model.compiled:rocket_delta2_rate_compiled",
                                    case=(("component", "delta2"),)),
    "rocket_variational": Kernel(_ROCKET_WITH_JACOBIAN, ("hopf",), variational=True),
}


def kernels_for(study: str, spec: dict) -> list[str]:
    """Names of the drivers case ``spec`` of ``study`` integrates with, in registry order."""
    return [name for name, kernel in KERNELS.items() if kernel.used_by(study, spec)]


def _resolve(reference: str) -> Any:
    module, _, attribute = reference.partition(":")
    return getattr(importlib.import_module(module), attribute)


@dataclass(frozen=True)
class WarmUp:
    """What a warm-up did: whether the driver was ``"compiled"`` or ``"loaded"`` from the
    on-disk cache (``"ready"``: this process had it already), and how long the warm-up
    took [s]."""

    name: str
    how: str
    seconds: float


class _KernelRecords(logging.Handler):
    """Keeps the integrator's compile and load records (attribute ``kernels``)."""

    def __init__(self) -> None:
        super().__init__(logging.INFO)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        if getattr(record, "kernels", None) in ("compiled", "loaded"):
            self.records.append(record)


def warm_up(name: str) -> WarmUp:
    """Build the driver ``name`` of :data:`KERNELS` and compile it, or load it from the cache.

    Raises :class:`KeyError` naming the known drivers for an unknown ``name``.
    """
    if name not in KERNELS:
        raise KeyError(f"kernel {name!r}: must be one of {', '.join(KERNELS)}")
    import numpy as np

    from ..engine import batch

    kernel = KERNELS[name]
    system = _resolve(kernel.system)()
    if kernel.variational:
        from ..engine.variational import variational_system

        system = variational_system(system.compiled, system.jacobian_compiled)
    section = _resolve(kernel.section) if kernel.section is not None else None
    records = _KernelRecords()
    level = batch.log.level
    batch.log.addHandler(records)
    if not batch.log.isEnabledFor(logging.INFO):      # the records are read here
        batch.log.setLevel(logging.INFO)
    start = time.perf_counter()
    try:
        batch.integrate_batch(system, np.ones(system.n_parameters), np.zeros(system.dimension),
                              WARM_UP_TIME, section=section,
                              max_crossings=1 if section is not None else 0)
    finally:
        batch.log.removeHandler(records)
        batch.log.setLevel(level)
    how = records.records[-1].kernels if records.records else "ready"
    return WarmUp(name, how, time.perf_counter() - start)
