"""The gap workflow's trace simulations, one trace at a time or several in parallel.

Every evaluation of a fit simulates each trace once with the model's effects; those
simulations are independent, so ``TracePool`` runs them in forked processes. The children
inherit the clutch, the friction and the traces when the pool starts (a plain ``mu(v, T, p)``
of a script need not pickle, nor effects registered in this process only), so a job is a
trace's id and the effects' parameters, and a result three arrays. An effect registered after
the children started (a discrepancy term the workflow proposes) starts them anew. A simulation
does not depend on the process it runs in: the workflow's numbers are those of a serial run.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import warnings
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from wetclutch.simulate import MODELS, ClutchConfig, FrictionRangeWarning, for_trace
from wetclutch.simulate.thermal.effects import EFFECTS

Run = tuple[np.ndarray, np.ndarray, np.ndarray]

# what the forked children inherit: the pool's clutch, friction, step, model and traces
_INHERITED: dict = {}


def simulate_trace(cfg: ClutchConfig, trace, effects: dict[str, dict], mu, step: float,
                   model: str) -> Run:
    """Simulated time [s], torque [N m] and thermocouple temperature [degC] of one trace's
    duty with ``effects`` (friction-range warnings silenced: the gap workflow reports the
    friction's range itself)."""
    cfg = for_trace(cfg, trace.dataset).with_effects(effects)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FrictionRangeWarning)
        r = MODELS[model](cfg, trace.duty, mu, dt=step)
    return r.time, r.series["torque"], r.series["temperature"]


def _child(job: tuple[str, dict[str, dict]]) -> Run:
    trace_id, effects = job
    s = _INHERITED
    return simulate_trace(s["cfg"], s["traces"][trace_id], effects, s["mu"], s["step"],
                          s["model"])


def default_workers() -> int:
    """The processes a pool uses by default: the cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:   # not on Linux
        return os.cpu_count() or 1


class TracePool:
    """Forked worker processes that simulate traces of one clutch, friction, step and model.

    Used as a context manager: its processes run inside it, on Linux (where ``fork`` is safe)
    and with more than one worker; :meth:`serves` says whether they do, so that a caller
    simulates in its own process otherwise.

    Parameters
    ----------
    cfg : wetclutch.simulate.ClutchConfig
        The clutch every job simulates.
    mu : object
        The friction.
    step : float
        The simulations' time step [s].
    model : str
        The thermal model (a key of ``wetclutch.simulate.MODELS``).
    traces : list
        The traces (``wetclutch.workflows.gap._model.Trace``) jobs may name.
    workers : int, optional
        Processes (default: the cores available).
    """

    def __init__(self, cfg: ClutchConfig, mu, step: float, model: str, traces: list,
                 workers: int | None = None):
        self.cfg, self.mu, self.step, self.model = cfg, mu, step, model
        self.traces = {tr.id: tr for tr in traces}
        self.workers = min(default_workers() if workers is None else workers, len(traces))
        self._executor: ProcessPoolExecutor | None = None
        self._known: frozenset[str] = frozenset()   # the effects the children know

    def _fork(self) -> None:
        _INHERITED.update(cfg=self.cfg, mu=self.mu, step=self.step, model=self.model,
                          traces=self.traces)
        self._known = frozenset(EFFECTS)
        self._executor = ProcessPoolExecutor(self.workers,
                                             mp_context=multiprocessing.get_context("fork"))

    def __enter__(self) -> TracePool:
        # fork is Linux's default and safe there; elsewhere it can deadlock, and spawn would
        # have to pickle the friction
        if self.workers > 1 and sys.platform.startswith("linux"):
            self._fork()
        return self

    def __exit__(self, *exc) -> None:
        if self._executor is not None:
            self._executor.shutdown(cancel_futures=True)
            self._executor = None
            _INHERITED.clear()

    def serves(self, cfg: ClutchConfig, mu, step: float, model: str) -> bool:
        """Whether the pool is running and its children simulate this clutch and friction."""
        return (self._executor is not None and cfg is self.cfg and mu is self.mu
                and step == self.step and model == self.model)

    def map(self, traces: list, effects: dict[str, dict]) -> list[Run]:
        """Each trace of ``traces`` simulated with ``effects``, in the pool's processes.

        Parameters
        ----------
        traces : list
            Traces of the pool's.
        effects : dict
            The effects and their parameters.

        Returns
        -------
        list of tuple
            Per trace: time [s], torque [N m], thermocouple temperature [degC].
        """
        if not self._known.issuperset(effects):
            self._executor.shutdown()
            self._fork()
        return list(self._executor.map(_child, [(tr.id, effects) for tr in traces]))
