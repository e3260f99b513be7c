"""Equal-accuracy comparison of a thermal model with ``solve_ivp(method="BDF")`` on its own
semi-discretisation, shared by ``bench_axisym.py`` and ``bench_sector3d.py``.

The error of a run is the largest deviation of its thermocouple temperature from the
reference at every 0.5 s of the duty after the start (the start itself is the initial value
for ours and a function of it for the ODE). The reference is the same ODE solved by Radau
IIA (another method than the peer's, so the peer is not measured against itself) at rtol =
atol = 1e-10. Our step is the first of ``DT_LADDER`` (0.5 s / m) that meets the target, the
peer's rtol the first of ``RTOL_LADDER`` (from 1e-3 in steps of 1/sqrt 2; atol = rtol x 1 K);
both are then timed, best of ``repeats``, assembly included.
"""

import numpy as np
from scipy.integrate import solve_ivp
from timing import best_of, first_within

DT_LADDER = tuple(0.5 / m for m in (1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 32))
RTOL_LADDER = tuple(1e-3 * 0.5 ** (k / 2) for k in range(41))
REFERENCE_TOL = 1e-10
SPACING = 0.5   # s between the times at which the thermocouple is compared


def peer_solve(system, times, rtol, method="BDF"):
    """Thermocouple temperature [degC] at ``times`` from ``solve_ivp`` on ``system()``.

    Parameters
    ----------
    system : callable
        Builds the ODE: an object with ``rhs``, ``jac`` (sparse), ``y0``, ``span`` and
        ``thermocouple(t, Y)``; called inside, so the assembly is timed with the solve.
    times : numpy.ndarray
        Output times [s].
    rtol : float
        Relative tolerance; atol is ``rtol`` K.
    method : str
        The ``solve_ivp`` method.

    Returns
    -------
    reading : numpy.ndarray
        Thermocouple temperature at ``times`` [degC].
    sol : scipy.integrate.OdeResult
        The solver's result (``nfev``, ``njev``, ``nlu``).
    """
    ode = system()
    sol = solve_ivp(ode.rhs, ode.span, ode.y0, method=method, jac=ode.jac, rtol=rtol,
                    atol=rtol, t_eval=times)
    if sol.status != 0:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    return ode.thermocouple(sol.t, sol.y), sol


def compare(ours, system, span, target, repeats=3):
    """Tune both solvers to ``target`` and time them.

    Parameters
    ----------
    ours : callable
        ``ours(dt)`` -> our simulation's result (``time``, ``series["temperature"]``, ``steps``).
    system : callable
        Builds the peer's ODE (see :func:`peer_solve`).
    span : tuple of float
        The duty's start and end [s].
    target : float
        Largest thermocouple error allowed [K].
    repeats : int
        Timed calls of each solver at its setting.

    Returns
    -------
    dict
        Both settings, errors and times, the ladders tried and the observed order of ours.
    """
    times = np.arange(span[0] + SPACING, span[1] + 1e-9, SPACING)
    ref, _ = peer_solve(system, times, REFERENCE_TOL, method="Radau")

    def reading(res):
        return np.interp(times, res.time, res.series["temperature"])

    def ours_error(dt):
        return np.max(np.abs(reading(ours(dt)) - ref))

    def peer_error(rtol):
        return np.max(np.abs(peer_solve(system, times, rtol)[0] - ref))

    dt, e_ours, tried_ours = first_within(DT_LADDER, ours_error, target)
    rtol, e_peer, tried_peer = first_within(RTOL_LADDER, peer_error, target)
    t_ours, res = best_of(lambda: ours(dt), repeats)
    t_peer, (_, sol) = best_of(lambda: peer_solve(system, times, rtol), repeats)
    order = None
    if len(tried_ours) > 1:
        (d1, e1), (d2, e2) = tried_ours[-2:]
        order = float(np.log(e1 / e2) / np.log(d1 / d2))
    return {"ours_s": t_ours, "peer_s": t_peer, "ratio": t_peer / t_ours,
            "ours_error": e_ours, "peer_error": e_peer, "target": target,
            "met": bool(e_ours <= target and e_peer <= target),
            "ours_setting": f"dt = {dt:.4g} s ({res.steps} steps)",
            "peer_setting": f"rtol = {rtol:.3g}, atol = {rtol:.3g} K ({sol.nfev} f, "
                            f"{sol.njev} J, {sol.nlu} LU)",
            "ours_observed_order": order,
            "ladder_ours": [[float(d), e] for d, e in tried_ours],
            "ladder_peer": [[float(r), e] for r, e in tried_peer]}


def prepared(model, cfg, duty, friction, supported: set):
    """The run's effects, with ``model`` prepared: the very operators our solver uses.

    Raises NotImplementedError for an effect the peer's right-hand side does not write out.
    """
    if set(cfg.effects) - supported:
        raise NotImplementedError(f"effects {set(cfg.effects) - supported}")
    return model.prepare_run(duty, friction)
