r"""The compiled integration drivers of the studies: which case uses which, and their warm-up.

A *driver* is the DOP853 integrator of :func:`dualspin.engine.batch.integrate_batch`
compiled together with one system's kernels: its right-hand side, its divergence
function and its Poincaré sections (the call chooses which section it watches, if
any).  A model has two: ``<model>`` for its trajectories and sections, and
``<model>_variational`` for its variational equations.  Compiling one takes seconds
(10–14 s on a 2-core machine); Numba's on-disk cache then holds it for every later
process, which loads it in tenths of a second.  Two jobs that start together on a
fresh machine would both compile the driver they share.  The workflow therefore
compiles every driver its cases need in a job of its own (``dualspin kernels NAME``)
before the study jobs that use it start: the drivers compile side by side, each once,
and no study job compiles.

:data:`KERNELS` is the registry, one :class:`Kernel` per driver, derived from two
declarations read from the source (so that the workflow reads the registry,
:func:`kernels_for` and :meth:`Kernel.code_modules`, without importing NumPy or
Numba): each model of :mod:`dualspin.model.catalog` with its Poincaré sections, and
what each study of :mod:`dualspin.studies.catalog` integrates with (its declaration's
``integrates``: ``trajectories``, ``sections``, ``variational``).  A new model or study
adds its drivers by being declared; a test runs every study and holds the registry to
the drivers each one integrates with.

A warm-up integrates one trajectory of the system over :data:`WARM_UP_TIME` from the
zero state with every parameter 1 (values that keep every division of the rocket's
equations finite; the values do not matter, the argument types do): the same call as
a study's, so that exactly the machine code the studies run is compiled and cached.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

from ..model.catalog import DEFAULT_MODEL, model_catalog
from .catalog import study_catalog

__all__ = ["Kernel", "KERNELS", "INTEGRATES", "kernels_for", "warm_up", "WarmUp",
           "WARM_UP_TIME", "load_cached"]

#: Simulated time of a warm-up trajectory [s]: a few steps, enough to run every kernel.
WARM_UP_TIME = 1e-3

_COMMON = "dualspin.studies.common"
_BATCH = "dualspin.engine.batch"
_VARIATIONAL = "dualspin.engine.variational"
#: What a study may integrate with, as its declaration names it (``integrates``).
INTEGRATES = ("trajectories", "sections", "variational")


@dataclass(frozen=True)
class Kernel:
    """One compiled driver and the cases that integrate with it.

    Attributes
    ----------
    model:
        The model whose kernels it compiles (:mod:`dualspin.model.catalog`).
    module:
        The module that builds the model (its code is the driver's).
    studies:
        The studies (configuration names) whose cases of this model integrate with it.
    variational:
        The driver of the model's variational equations
        (:func:`dualspin.engine.variational.variational_system`), which the
        periodic-orbit analysis integrates.
    """

    model: str
    module: str
    studies: tuple[str, ...]
    variational: bool = False

    def used_by(self, study: str, spec: dict) -> bool:
        """Whether case ``spec`` (its block under ``studies.<study>.cases``) of ``study``
        integrates with this driver: the study integrates with it and the case runs its
        model."""
        return study in self.studies and spec.get("model", DEFAULT_MODEL) == self.model

    def code_modules(self) -> tuple[str, ...]:
        """The modules whose code the driver is built from (the warm-up's code version):
        the model's, the studies' system builder, the integrator, and the variational
        equations if it integrates them."""
        modules = [self.module, _COMMON, _BATCH]
        if self.variational:
            modules.append(_VARIATIONAL)
        return tuple(modules)

    def describe(self) -> str:
        """One line: what the driver integrates and which cases use it."""
        what = (f"model {self.model}" + (" (variational equations)" if self.variational
                                          else " (trajectories and Poincaré sections)"))
        return f"{what}; for {', '.join(self.studies)}"


def _kernels() -> dict[str, Kernel]:
    """Two drivers per model: ``<model>`` (its trajectories and all its sections), for
    the studies that integrate trajectories or sections, and ``<model>_variational``
    for those that integrate its variational equations."""
    by_kind = {kind: tuple(name for name, study in study_catalog().items()
                           if kind in study.integrates) for kind in INTEGRATES}
    plain = tuple(name for name, study in study_catalog().items()
                  if {"trajectories", "sections"} & set(study.integrates))
    out: dict[str, Kernel] = {}
    for name, model in model_catalog().items():
        if plain:
            out[name] = Kernel(name, model.module, plain)
        if by_kind["variational"]:
            out[f"{name}_variational"] = Kernel(name, model.module, by_kind["variational"],
                                                variational=True)
    return out


#: Driver name -> the driver (names are file names of the workflow's stamps).
KERNELS: dict[str, Kernel] = _kernels()


def kernels_for(study: str, spec: dict) -> list[str]:
    """Names of the drivers case ``spec`` of ``study`` integrates with, in registry order."""
    return [name for name, kernel in KERNELS.items() if kernel.used_by(study, spec)]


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

    from ..model.catalog import load_model
    from .common import model_autonomous_system, model_compiled_system

    kernel = KERNELS[name]
    model = load_model(kernel.model)
    if kernel.variational:
        from ..engine.variational import variational_system

        system = variational_system(model_autonomous_system(model), model.jacobian_compiled)
    else:
        system = model_compiled_system(model)
    # A section, if the model has one: the driver is the same for all and for none.
    section = next(iter(model.sections.values()), None) if not kernel.variational else None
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


def load_cached(names=None) -> list[WarmUp]:
    """Load into this process every driver of ``names`` (default: all of :data:`KERNELS`)
    that Numba's on-disk cache holds, compiling none (:func:`dualspin.engine.batch.cached_only`).

    The job server does this before it forks its jobs, which then find their drivers in
    memory instead of each loading its own from disk (0.1–0.2 s a job, measured).  The warm-ups
    integrate one trajectory, on the calling thread: Numba's threading layer is not
    launched, so the process stays safe to fork.
    """
    from ..engine.batch import NotCached, cached_only

    done = []
    for name in (KERNELS if names is None else names):
        with cached_only():
            try:
                done.append(warm_up(name))
            except NotCached:
                continue
    return done
