r"""Engagement of a wet clutch: squeeze film, permeable lining, asperity contact and drive line.

The thesis leaves the engagement of automatic-transmission clutches, where the oil film is
squeezed out while the discs come together, as future work (Marklund 2008, chapter 10; the
full-film engagement of Fig. A.2). This model builds it from the toolkit's parts:

* **Film** (``wetclutch.simulate.film``): the averaged Reynolds equation with the squeeze term on
the
  pads of the groove pattern (p = 0 in the grooves), the lining's flow factors (E.32-E.33) and
  the Darcy flow through the porous lining (``12 K d``), Beavers-Joseph slip as an option.
* **Contact** (``wetclutch.simulate.film``): the nominal contact pressure ``p_c(s)`` from the
contact
  solver's load-separation table in the flow-factor dataset (Greenwood-Williamson as an option).
* **Force balance** at every instant: applied force F(t) = film load + contact load
  ``p_c A_net``, so the separation obeys ``ds/dt = -(F - p_c A_net) / (12 eta S(s) hbar'(s))``.
* **Torque** per interface: boundary friction at the contact pressure (the fitted ``Friction``,
  E.36) ``sum mu(v, T, p_c) p_c r dA`` plus the viscous shear (E.35) ``sum eta omega (d + 3 e)
  r^2 dA`` over the pads' rings; N interfaces give N times it.
* **Drive line**: a flywheel of inertia I at an initial speed against a standing disc (the SAE
  No. 2 test), or two inertias with a drive torque on the first. Lock-up when the slip falls
  below 0.1 % of its initial value; then the discs stick while the static capacity
  ``mu_s p_c sum r dA`` (``mu_s`` = the friction at zero speed unless given) carries the torque
  the drive line asks of the clutch.

Film and drive line are integrated with SciPy's Radau (an adaptive, stiff, fifth-order implicit
Runge-Kutta method: the film's time constant near contact is microseconds, the engagement's
about a second). **Heat**: with the thermal model (the axisymmetric model) the mechanics is
integrated over each thermal step, and the friction and viscous heat of every ring is integrated
over the step (Gauss-Legendre on the integrator's dense output, scaled to the integrated energies
so the ledger closes exactly). By default the thermal steps are error-controlled (``_adaptive``):
over each step the temperatures vary linearly from the step's start to those extrapolated to its
end, the difference between the extrapolated and the computed interface temperatures is the
step's error, and a step above ``thermal_tolerance`` (0.1 K) is undone and halved. With a fixed
``thermal_step`` the core's own loop (``wetclutch.simulate.thermal.simulate`` with this model as
its ``load``) holds the temperatures at their extrapolated end values over each step, as before
(``docs/engagement.md`` shows the convergence of both). Viscosity follows the fluid's law at each
ring's film temperature (the area mean in the squeeze).

Equation, table, figure and paper (A-E) numbers are those of Marklund (2008).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from wetclutch.simulate._clutch import ClutchConfig
from wetclutch.simulate._duty import DutyCycle
from wetclutch.simulate.film._asperity import contact_separation
from wetclutch.simulate.film._squeeze import Lining, Pad, SqueezeFilm, pads_of
from wetclutch.simulate.thermal import _core as core
from wetclutch.simulate.thermal._axisym import AxisymModel
from wetclutch.simulate.thermal.effects import get
from wetclutch.simulate.thermal.effects._base import MODEL_HOOKS
from wetclutch.wcdata import InputError

LOCKUP = 1e-3        # lock-up: slip below this share of the initial slip
START = 0.05         # the engagement starts when the force first exceeds this share of its last
THERMAL_TOLERANCE = 0.1  # K, the local error allowed per thermal step (``run``)
FIRST_STEP = 1e-3    # s, the first error-controlled thermal step
MAX_STEP = 0.1       # s, the largest
MIN_STEP = 1e-6      # s, the smallest (accepted above the tolerance, with a warning)
SAMPLE = 1e-3        # s, spacing of the result's samples
GAUSS = np.polynomial.legendre.leggauss(4)


@dataclass(frozen=True)
class Apply:
    """The applied axial force F(t) [N], piecewise linear, held beyond its ends.

    Parameters
    ----------
    time : numpy.ndarray
        Times [s], increasing.
    force : numpy.ndarray
        Axial force [N] at ``time``, >= 0.

    Raises
    ------
    InputError
        Times that do not increase, a negative force or one that never exceeds zero.
    """

    time: np.ndarray
    force: np.ndarray

    def __post_init__(self):
        t, f = np.asarray(self.time, float), np.asarray(self.force, float)
        if t.size < 1 or t.shape != f.shape or np.any(np.diff(t) <= 0):
            raise InputError("the apply profile's times must increase, one force per time")
        if not np.all(np.isfinite(f)) or np.any(f < 0):
            raise InputError("the apply profile's forces must be finite and >= 0")
        if f.max() <= 0:
            raise InputError("the apply profile never reaches a contact load (its force stays 0)")
        if f[-1] <= 0:
            raise InputError("the apply profile must end loaded: its last force is 0 (the "
                             "engagement's reference is the force it ends at)")

    @classmethod
    def pressure(cls, pressure: float, area: float, ramp: float = 0.02) -> Apply:
        """A constant apply pressure [Pa] on ``area`` [m2], reached by a linear ramp [s].

        Parameters
        ----------
        pressure : float
            Apply pressure [Pa], positive.
        area : float
            Area it acts on [m2].
        ramp : float
            Rise time from zero [s] (0: a step).

        Returns
        -------
        Apply
        """
        if not (pressure > 0 and math.isfinite(pressure)):
            raise InputError(f"--pressure must be positive, found {pressure:g} Pa")
        if not (ramp >= 0 and math.isfinite(ramp)):
            raise InputError(f"--ramp must be >= 0, found {ramp:g} s")
        force = pressure * area
        if ramp <= 0:
            return cls(np.array([0.0]), np.array([force]))
        return cls(np.array([0.0, ramp]), np.array([0.0, force]))

    def __call__(self, t: float) -> float:
        return float(np.interp(t, self.time, self.force))

    @property
    def final(self) -> float:
        """The last force [N]."""
        return float(self.force[-1])

    @property
    def start(self) -> float:
        """First time [s] the force exceeds 5 % of its last value."""
        f = np.asarray(self.force, float)
        level = START * self.final
        k = int(np.argmax(f > level))
        if k == 0:
            return float(self.time[0])
        t0, t1, f0, f1 = self.time[k - 1], self.time[k], f[k - 1], f[k]
        return float(t0 + (level - f0) / (f1 - f0) * (t1 - t0))


@dataclass(frozen=True)
class DriveLine:
    """The inertias either side of the clutch.

    Parameters
    ----------
    inertia : float
        Inertia of the driven side (the flywheel) [kg m2], positive.
    speed : float
        Its initial speed [rad s-1], positive; the other side starts at rest.
    inertia_2 : float, optional
        Inertia of the other side [kg m2]; None: it stands (the SAE No. 2 test).
    drive_torque : float
        Torque driving the first inertia [N m] (0: a coasting flywheel).
    """

    inertia: float
    speed: float
    inertia_2: float | None = None
    drive_torque: float = 0.0

    def __post_init__(self):
        if not self.inertia > 0:
            raise InputError(f"--inertia must be positive, found {self.inertia:g} kg m2")
        if not self.speed > 0:
            raise InputError(f"--speed must be positive, found {self.speed:g} rad/s")
        if self.inertia_2 is not None and not self.inertia_2 > 0:
            raise InputError(f"--inertia-2 must be positive, found {self.inertia_2:g} kg m2")
        if not math.isfinite(self.drive_torque) or not math.isfinite(self.speed):
            raise InputError("--drive-torque and --speed must be finite")


@dataclass
class _Frozen:
    """The temperatures over one thermal step, as friction temperature and viscosity: held at
    the predicted end values, or (``span``) linear in time from the step's start to them."""

    friction_temperature: np.ndarray
    eta: np.ndarray
    eta_mean: float
    step: core.Step | None = None
    # (t_a, t_b, friction temperature, viscosity and its mean at t_a, the same at t_b)
    span: tuple | None = None

    def at(self, t: float) -> None:
        """Set the values at time ``t`` [s] (nothing to do when they are held)."""
        if self.span is None:
            return
        t_a, t_b, start, end = self.span
        w = min(max((t - t_a) / (t_b - t_a), 0.0), 1.0)
        self.friction_temperature, self.eta, self.eta_mean = (
            a + w * (b - a) for a, b in zip(start, end, strict=True))


@dataclass
class _Samples:
    rows: list = field(default_factory=list)

    def add(self, t, s, w1, w2, eb, ev, force, p_c, tb, tv):
        self.rows.append((t, s, w1, w2, eb, ev, force, p_c, tb, tv))

    def array(self) -> np.ndarray:
        return np.array(self.rows)


class Engagement:
    """The mechanics of one engagement: film, contact, friction and drive line (module
    docstring). :func:`wetclutch.simulate.engagement.run` runs it; ``advance`` integrates it over an
    interval.

    Parameters
    ----------
    cfg : wetclutch.simulate.ClutchConfig
        The clutch (its geometry, rings, interfaces and fluid).
    friction : callable
        Boundary friction ``mu(v, T, p)`` [1] (a :class:`wetclutch.simulate.Friction`).
    lining : wetclutch.simulate.film.Lining
        The lining's film.
    contact : wetclutch.simulate.film.TableContact or
    wetclutch.simulate.film.GreenwoodWilliamson
        The asperity load.
    drive : DriveLine
        The inertias.
    apply : Apply
        The applied force.
    h0 : float
        Initial mean film thickness [m].
    pads : list of wetclutch.simulate.film._squeeze.Pad, optional
        The pads; default the configuration's groove pattern.
    static_friction : float, optional
        Static friction coefficient [1]; default the friction at zero speed.

    Raises
    ------
    InputError
        ``h0`` at or below the separation at which the contact alone carries the applied force.
    """

    def __init__(self, cfg: ClutchConfig, friction, lining: Lining, contact, drive: DriveLine,
                 apply: Apply, h0: float, *, pads: list[Pad] | None = None,
                 static_friction: float | None = None):
        if static_friction is not None and not 0 <= static_friction < 10:
            raise InputError(f"--static-friction must be between 0 and 10, found "
                             f"{static_friction:g}")
        self.cfg, self.mu, self.lining, self.contact = cfg, friction, lining, contact
        self.drive, self.apply, self.static_friction = drive, apply, static_friction
        self.pads = pads if pads is not None else pads_of(cfg.pattern)
        self.area = sum(p.area for p in self.pads)          # pads' nominal area [m2]
        self.film = SqueezeFilm(self.pads, lining)
        rings = AxisymModel(cfg)
        self.r = rings.radius
        self.a = rings.area * self.area / rings.area.sum()  # ring contact areas on the pads
        self.r_area, self.r2_area = self.r * self.a, self.r**2 * self.a
        self.n = cfg.interfaces
        self.s_contact = contact_separation(contact, apply.final / self.area)
        if not h0 > float(lining.mean_gap(self.s_contact)):
            raise InputError(f"--h0 {h0:g} m is not above the film thickness at the contact "
                             f"separation ({float(lining.mean_gap(self.s_contact)):.3g} m, "
                             f"where the contact alone carries the applied force)")
        self.h0 = h0
        s0 = brentq(lambda s: float(lining.mean_gap(s)) - h0, self.s_contact, 10 * h0 + 1e-3)
        # separation, speeds, heat (boundary, viscous), the flywheel's angle (the drive's work),
        # the distance slid at the mean radius
        self.y = np.array([s0, drive.speed, 0.0, 0.0, 0.0, 0.0, 0.0])
        self.r_mean = float(np.average(self.r, weights=self.a))
        self.slip0 = drive.speed
        self.sticking = False
        self.lockup: dict | None = None
        self.samples = _Samples()
        self.frozen: _Frozen | None = None
        self._now = (drive.speed, 0.0)     # slip [rad s-1] and distance slid [m] now
        # inside the integrator the friction's range is not checked; where samples are
        # recorded it is (the warnings cover every recorded state)
        self._evaluate = getattr(friction, "value", friction)
        self._inner = False
        self.eff = None
        self._first_step: float | None = None
        e0 = 0.5 * drive.inertia * drive.speed**2
        self._atol = np.array([1e-10, 1e-7 * self.slip0, 1e-7 * self.slip0,
                               1e-8 * e0, 1e-8 * e0, 1e-6, 1e-9])

    # -- friction and torque ------------------------------------------------------------------
    def freeze(self, eff, contact_temperature: np.ndarray, film_temperature: np.ndarray,
               step: core.Step | None = None, *,
               start: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        """Fix the temperatures [degC] of the rings for the next interval (the step's).

        Parameters
        ----------
        eff : wetclutch.simulate.thermal._core.ActiveEffects
            The effects (their friction temperature and friction hooks).
        contact_temperature, film_temperature : numpy.ndarray
            Temperatures of the rings [degC] (at the end of ``step``).
        step : wetclutch.simulate.thermal.Step, optional
            The core's step, for the friction hooks.
        start : tuple of numpy.ndarray, optional
            Contact and film temperatures at the start of ``step`` [degC]: the temperatures
            then vary linearly in time over the step (friction temperature and viscosity
            linear between their values at its ends); None: held.
        """
        self.eff = eff

        def values(contact, film):
            eta = self.cfg.fluid.viscosity(film)
            return eff.friction_temperature(contact), eta, float(np.average(eta, weights=self.a))

        end = values(contact_temperature, film_temperature)
        span = None
        if start is not None:
            span = (step.t - step.dt, step.t, values(*start), end)
        self.frozen = _Frozen(*end, step, span)

    def friction(self, v: np.ndarray, p_c: float) -> np.ndarray:
        """Friction coefficient of every ring at the frozen temperatures (through the effects'
        friction hooks).

        Parameters
        ----------
        v : numpy.ndarray
            Sliding speed of each ring [m s-1].
        p_c : float
            Nominal contact pressure [Pa].

        Returns
        -------
        numpy.ndarray
            mu [1] per ring.
        """
        fr = self.frozen
        evaluate = self._evaluate if self._inner else self.mu
        mu = np.asarray(evaluate(v, fr.friction_temperature, np.full(v.size, p_c)), float)
        if fr.step is not None and self.eff.has("friction"):
            fr.step.pressure = p_c
            fr.step.slip, fr.step.sliding_distance = self._now
            mu = self.eff.friction(fr.step, mu)
        return mu

    def torques(self, s: float, slip: float) -> tuple[float, float, float]:
        """Contact pressure and the boundary and viscous torque of one interface (signed like the
        slip).

        Parameters
        ----------
        s : float
            Separation of the separator above the lining's mean plane [m].
        slip : float
            Slip speed [rad s-1].

        Returns
        -------
        tuple of float
            p_c [Pa], boundary torque [N m], viscous torque [N m].
        """
        p_c = self.contact.pressure(s)
        tb = 0.0
        if slip != 0.0:
            mu = self.friction(self.r * abs(slip), p_c)
            tb = math.copysign(float(mu @ self.r_area) * p_c, slip)
        tv = slip * float(self.lining.shear(s)) * float(self.frozen.eta @ self.r2_area)
        return p_c, tb, tv

    def capacity(self, s: float) -> float:
        """Static torque capacity of the clutch at separation ``s``.

        Parameters
        ----------
        s : float
            Separation of the separator above the lining's mean plane [m].

        Returns
        -------
        float
            Capacity of all interfaces [N m].
        """
        p_c = self.contact.pressure(s)
        mu_s = self.static_friction
        if mu_s is None:
            mu_s = float(np.average(self.friction(np.zeros(self.r.size), p_c), weights=self.a))
        return self.n * mu_s * p_c * float(self.r_area.sum())

    # -- the ODE -------------------------------------------------------------------------------
    def _squeeze(self, t: float, s: float, p_c: float) -> float:
        return self.film.rate(s, self.apply(t) - p_c * self.area, self.frozen.eta_mean)

    def _slipping(self, t: float, y: np.ndarray) -> np.ndarray:
        self.frozen.at(t)
        s, w1, w2 = y[0], y[1], y[2]
        slip = w1 - w2
        self._now = (slip, y[6])
        p_c, tb, tv = self.torques(s, slip)
        total = self.n * (tb + tv)
        d = self.drive
        return np.array([self._squeeze(t, s, p_c), (d.drive_torque - total) / d.inertia,
                         total / d.inertia_2 if d.inertia_2 else 0.0,
                         self.n * tb * slip, self.n * tv * slip, w1, self.r_mean * abs(slip)])

    def _accel(self) -> float:
        d = self.drive
        return d.drive_torque / (d.inertia + d.inertia_2) if d.inertia_2 else 0.0

    def _held(self) -> float:
        """Torque the clutch carries while the discs stick [N m]."""
        d = self.drive
        return d.drive_torque - d.inertia * self._accel()

    def _sticking(self, t: float, y: np.ndarray) -> np.ndarray:
        self.frozen.at(t)
        s = y[0]
        a = self._accel()
        self._now = (0.0, y[6])
        return np.array([self._squeeze(t, s, self.contact.pressure(s)), a,
                         a if self.drive.inertia_2 else 0.0, 0.0, 0.0, y[1], 0.0])

    def _events(self):
        if self.sticking:
            def slips(t, y):
                return self.capacity(y[0]) - abs(self._held())
        else:
            def slips(t, y):
                return (y[1] - y[2]) - LOCKUP * self.slip0
        slips.terminal, slips.direction = True, -1
        return [slips]

    def _record(self, sol, t_a: float, t_b: float, sample: float) -> None:
        times = np.arange(math.floor(t_a / sample) + 1, math.ceil(t_b / sample)) * sample
        times = np.r_[times[(times > t_a + 1e-9) & (times < t_b - 1e-9)], t_b]
        # the dense output at every sample in one call (one call per sample costs more than
        # the samples' torques)
        states = sol(times).reshape(self.y.size, times.size)
        for t, y in zip(times, states.T, strict=True):
            self.frozen.at(t)
            slip = 0.0 if self.sticking else y[1] - y[2]
            self._now = (slip, y[6])
            p_c, tb, tv = self.torques(y[0], slip)
            if self.sticking:
                tb = self._held() / self.n
            self.samples.add(t, y[0], y[1], y[2], y[3], y[4], self.apply(t), p_c, self.n * tb,
                             self.n * tv)

    def _ring_energy(self, sol, t_a: float, t_b: float, y_a: np.ndarray, y_b: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
        x, w = GAUSS
        half = 0.5 * (t_b - t_a)
        eb, ev = np.zeros(self.r.size), np.zeros(self.r.size)
        if self.sticking or half <= 0:
            return eb, ev
        for xk, wk in zip(x, w, strict=True):
            t = t_a + half * (xk + 1)
            y = sol(t)
            self.frozen.at(t)
            slip = y[1] - y[2]
            self._now = (slip, y[6])
            p_c = self.contact.pressure(y[0])
            v = self.r * abs(slip)
            eb += wk * half * self.friction(v, p_c) * p_c * v * self.a
            ev += wk * half * self.frozen.eta * v**2 * float(self.lining.shear(y[0])) * self.a
        for ring, total in ((eb, (y_b[3] - y_a[3]) / self.n), (ev, (y_b[4] - y_a[4]) / self.n)):
            if ring.sum() > 0:
                ring *= total / ring.sum()
        return eb, ev

    def advance(self, t0: float, t1: float, sample: float = SAMPLE, *,
                until_lockup: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Integrate from ``t0`` to ``t1`` [s] at the frozen temperatures, switching between
        slipping and sticking at lock-up and where the static capacity is exceeded.

        Parameters
        ----------
        t0, t1 : float
            The interval [s].
        sample : float
            Spacing of the recorded samples [s].
        until_lockup : bool
            Stop at lock-up.

        Returns
        -------
        boundary, viscous : numpy.ndarray
            Heat [J] of the boundary friction and of the viscous shear generated in each ring of
            one interface over the interval.
        """
        eb, ev = np.zeros(self.r.size), np.zeros(self.r.size)
        if not self.samples.rows:
            self._record(lambda t: np.repeat(self.y, np.size(t)), t0, t0, sample)
        t = t0
        while t < t1 - 1e-12:
            rhs = self._sticking if self.sticking else self._slipping
            self._inner = True
            try:
                sol = solve_ivp(rhs, (t, t1), self.y, method="Radau", rtol=1e-7,
                                atol=self._atol, dense_output=True, events=self._events(),
                                first_step=self._first_step and min(self._first_step, t1 - t))
            finally:
                self._inner = False
            if sol.status < 0:
                raise RuntimeError(f"engagement integration failed at t = {t:.4g} s: "
                                   f"{sol.message}")
            t_end = float(sol.t[-1])
            y_end = sol.y[:, -1].copy()
            if len(sol.t) > 2:
                self._first_step = float(np.diff(sol.t)[-2])
            self._record(sol.sol, t, t_end, sample)
            b, v = self._ring_energy(sol.sol, t, t_end, self.y, y_end)
            eb, ev = eb + b, ev + v
            self.y = y_end
            if sol.status == 1:   # an event: lock-up, or the stick breaking away
                if self.sticking:
                    self.sticking = False
                    self.y[1] += LOCKUP * self.slip0 * math.copysign(2.0, self._held())
                else:
                    slip = y_end[1] - y_end[2]
                    _, tb, tv = self.torques(y_end[0], slip)
                    if self.lockup is None:
                        self.lockup = {"time": t_end, "torque": self.n * (tb + tv)}
                    self.sticking = True
                    if self.drive.inertia_2:
                        w = (self.drive.inertia * y_end[1] + self.drive.inertia_2 * y_end[2]) / (
                            self.drive.inertia + self.drive.inertia_2)
                        self.y[1] = self.y[2] = w
                    else:
                        self.y[1] = self.y[2] = 0.0
                    if self.capacity(self.y[0]) < abs(self._held()):   # cannot hold: slips on
                        self.sticking = False
                        self.y[1] += LOCKUP * self.slip0 * math.copysign(2.0, self._held())
                    if until_lockup:
                        break
            t = t_end
        return eb, ev

    @property
    def slip(self) -> float:
        """Slip speed now [rad s-1]."""
        return 0.0 if self.sticking else float(self.y[1] - self.y[2])

    def state(self) -> tuple:
        """What :meth:`advance` moves on, for :meth:`restore` (a rejected thermal step).

        Returns
        -------
        tuple
            The state, samples count and integrator hints now.
        """
        return (self.y.copy(), self.sticking, self.lockup, len(self.samples.rows),
                self._first_step, self._now)

    def restore(self, state: tuple) -> None:
        """Go back to a :meth:`state`, dropping the samples recorded since.

        Parameters
        ----------
        state : tuple
            What :meth:`state` returned.
        """
        y, self.sticking, self.lockup, n, self._first_step, self._now = state
        self.y = y.copy()
        del self.samples.rows[n:]


def _effects(cfg: ClutchConfig, friction, duty: DutyCycle, area: float):
    ctx = core.Context("axisym", cfg, duty, friction, None, area)
    return core.ActiveEffects(ctx, MODEL_HOOKS["axisym"])


def _without_film(cfg: ClutchConfig) -> tuple[ClutchConfig, list[str]]:
    """The configuration without effects the engagement model replaces (its own film)."""
    dropped = [name for name in cfg.effects if "film" in get(name).hooks
               or "torque" in get(name).hooks]
    if not dropped:
        return cfg, []
    kept = {k: v for k, v in cfg.effects.items() if k not in dropped}
    return cfg.with_effects(kept), [f"{name} is replaced by the engagement model's own film"
                                    for name in dropped]


def _placeholder_duty(apply: Apply, drive: DriveLine, end: float, T0: float) -> DutyCycle:
    times = np.unique(np.concatenate([[0.0, end], apply.time[apply.time < end]]))
    forces = np.array([apply(t) for t in times])
    return DutyCycle(times, np.full(times.size, drive.speed), forces, T0, "engagement")


def _check_steps(thermal: bool, thermal_step: float | None,
                 thermal_tolerance: float | None) -> None:
    """Refuse step settings :func:`run` would not use."""
    if thermal_step is not None and thermal_tolerance is not None:
        raise InputError("a fixed thermal step (thermal_step) and error-controlled steps "
                         "(thermal_tolerance) exclude each other: give one")
    if not thermal and (thermal_step is not None or thermal_tolerance is not None):
        raise InputError("thermal_step and thermal_tolerance set the thermal model's steps: "
                         "they need thermal=True")


def _isothermal(eng: Engagement, cfg: ClutchConfig, duty: DutyCycle, start_temperature: float,
                duration: float | None, sample: float, progress, dropped: list[str]) -> dict:
    """:func:`run` without the thermal model: the temperatures stay at the start."""
    eff = _effects(cfg, eng.mu, duty, eng.area)
    T0 = np.full(eng.r.size, start_temperature)
    eng.freeze(eff, T0, T0)
    if duration is None:
        eng.advance(0.0, duty.time[-1], sample, until_lockup=True)   # to the duty's 60 s
        if eng.lockup:
            eng.advance(eng.lockup["time"], _after(eng.lockup["time"]), sample)
    else:
        eng.advance(0.0, duration, sample)
    if progress:
        progress(1.0)
    return {"samples": eng.samples.array(), "lockup": eng.lockup, "result": None,
            "steps": None,
            "warnings": dropped + eff.warnings + list(getattr(eng.mu, "warnings", [])),
            "extrapolation": list(getattr(eng.mu, "extrapolation", []))}


def run(eng: Engagement, start_temperature: float, *, thermal: bool = True,
        thermal_step: float | None = None, thermal_tolerance: float | None = None,
        duration: float | None = None, sample: float = SAMPLE,
        progress: Callable[[float], None] | None = None) -> dict:
    """Run an engagement to lock-up and a little beyond.

    Parameters
    ----------
    eng : Engagement
        The engagement, at its initial state.
    start_temperature : float
        Temperature of discs and oil at the start [degC].
    thermal : bool
        Couple the axisymmetric thermal model (else the temperatures stay at the start).
    thermal_step : float, optional
        A fixed thermal step [s], the temperatures held at their extrapolated end values over
        each step; default: error-controlled steps (``thermal_tolerance``).
    thermal_tolerance : float, optional
        The local error allowed per thermal step [K]: the largest difference, over the rings,
        between the interface temperature the mechanics used at the step's end (predicted)
        and the one the step computed; a step above it is halved and taken again (default
        ``THERMAL_TOLERANCE``, 0.1 K). Refused with ``thermal_step``, and either without
        ``thermal``.
    duration : float, optional
        Time to simulate [s]; default: to lock-up plus a tenth of it, at least 50 ms; at
        most 60 s without lock-up.
    sample : float
        Spacing of the recorded samples [s].
    progress : callable, optional
        Called with the fraction done.

    Returns
    -------
    dict
        ``samples`` (rows of time, separation, speeds, energies, force, contact pressure,
        boundary and viscous torque), ``lockup`` (time and torque, or None), the thermal
        ``result`` (a ``wetclutch.simulate.thermal.Result`` or None), ``steps`` (of the
        thermal model: ``taken``, ``rejected``, ``smallest`` and ``largest`` [s] and
        ``tolerance`` [K], 0 with a fixed step; None without it), ``warnings`` and ``extrapolation``
        (:attr:`wetclutch.simulate.Friction.extrapolation`).
    """
    _check_steps(thermal, thermal_step, thermal_tolerance)
    cfg, dropped = _without_film(eng.cfg)
    eng.cfg = cfg
    t_max = duration or 60.0
    duty = _placeholder_duty(eng.apply, eng.drive, t_max, start_temperature)
    if not thermal:
        return _isothermal(eng, cfg, duty, start_temperature, duration, sample, progress,
                           dropped)
    ends = duration is None

    def load(eff, mu, model):
        def step_load(st: core.Step, start: tuple | None = None) -> core.StepLoad:
            eng.freeze(eff, st.interface_temperature, st.film_temperature, st, start=start)
            heat_b, heat_f = eng.advance(st.t - st.dt, st.t, sample)
            eng.frozen.at(st.t)
            s = float(eng.y[0])
            st.slip, st.sliding_distance = eng.slip, float(eng.y[6])
            st.pressure = eng.contact.pressure(s)
            eng._now = (eng.slip, float(eng.y[6]))
            _, tb, tv = eng.torques(s, eng.slip)
            v = eng.r * abs(eng.slip)
            mu_e = eng.friction(v, st.pressure)
            extra = eff.interface_heat(st)   # the effects' own interface heat, at the step's end
            if extra is not None:
                heat_b = heat_b + extra * st.dt
            last = ends and eng.lockup is not None and st.t >= _after(eng.lockup["time"])
            return core.StepLoad(heat_b / st.dt, heat_f / st.dt, tb, tv, None,
                                 float(np.average(mu_e, weights=eng.a)), last=last)
        return step_load

    if thermal_step is not None:
        model = AxisymModel(cfg, dt=thermal_step)
        result = core.simulate(model, cfg, duty, eng.mu, load=load, progress=progress)
        steps = {"taken": result.steps, "rejected": 0, "smallest": result.dt,
                 "largest": result.dt, "tolerance": 0.0}
        warned: list[str] = []
    else:
        tolerance = THERMAL_TOLERANCE if thermal_tolerance is None else thermal_tolerance
        result, steps, warned = _adaptive(eng, AxisymModel(cfg, dt=MAX_STEP), cfg, duty, load,
                                          tolerance, progress)
    return {"samples": eng.samples.array(), "lockup": eng.lockup, "result": result,
            "steps": steps, "warnings": dropped + result.warnings + warned,
            "extrapolation": result.extrapolation}


def _adaptive(eng: Engagement, model: AxisymModel, cfg: ClutchConfig, duty: DutyCycle, load,
              tolerance: float, progress: Callable[[float], None] | None
              ) -> tuple[core.Result, dict, list[str]]:
    """The thermal model over ``duty`` in error-controlled steps (``run``'s default).

    Each step predicts the interface (and film) temperatures at its end by extrapolating
    the last two steps (the first step: by a pass at the start temperatures), runs the
    mechanics with the temperatures linear in time from the step's start to the prediction,
    and takes the thermal step (the core's, variable-step BDF2). The difference between the
    predicted and the computed temperatures is the error of what the mechanics used: above
    ``tolerance`` [K] the step is undone (the mechanics too) and halved; below a quarter of
    it the next step doubles (the prediction's error goes with the step squared), up to
    ``MAX_STEP``.
    """
    ctx = core.Context(model.name, cfg, duty, eng.mu, None, model.contact_area)
    eff = core.ActiveEffects(ctx, model.hooks)
    model.prepare(eff)
    run = core._start(model, cfg, duty, eff, eng.mu, load, ())
    t_end = float(run.times[-1])
    times = [float(run.times[0])]
    h, h_prev, s, rejected, taken = FIRST_STEP, None, 0, 0, []
    floor: list[float] = []
    zero = np.zeros(model.radius.size)
    heat = ((zero, zero), (zero, zero))   # boundary and film heat generated per ring [J]
    while times[-1] < t_end - 1e-12:
        h = min(h, t_end - times[-1])
        st = _variable_step(run, eng, s + 1, times[-1] + h, h, h_prev)
        saved = eng.state()
        ctx.step = st
        if s == 0:   # no history to extrapolate: predict by a pass at the start temperatures
            trial = replace(run, dt=h)
            _take(trial, st, run.step_load(st), heat)
            eng.restore(saved)
            st.interface_temperature, st.film_temperature = trial.contact, trial.film_T
            start = (trial.contact, trial.film_T)
        else:
            start = (run.contact, run.film_T)
        trial = replace(run, dt=h)
        ld = run.step_load(st, start)
        adv, surface, node, moved = _take(trial, st, ld, heat)
        error = max(float(np.max(np.abs(trial.contact - st.interface_temperature))),
                    float(np.max(np.abs(trial.film_T - st.film_temperature))))
        if error > tolerance:
            if h > MIN_STEP:
                eng.restore(saved)
                h, rejected = 0.5 * h, rejected + 1
                continue
            floor.append(st.t)
        run, s, h_prev, heat = trial, s + 1, h, moved
        times.append(st.t)
        taken.append(h)
        if s >= run.out["torque"].size:   # more steps than the placeholder's grid holds
            run.out = {k: np.concatenate([v, np.full(v.size, np.nan)])
                       for k, v in run.out.items()}
        core._record(run, s, st, ld, adv, surface, node)
        if progress is not None:
            progress(st.t / t_end)
        if ld.last:
            break
        if error < 0.25 * tolerance:
            h = min(2 * h, MAX_STEP)
    run.times, run.nsteps, run.dt = np.array(times), s, max(taken)
    run.out = {k: v[:s + 1] for k, v in run.out.items()}
    run.slip_t = np.full(s + 1, eng.drive.speed)
    run.force_t = np.array([eng.apply(t) for t in times])
    steps = {"taken": s, "rejected": rejected, "smallest": min(taken), "largest": max(taken),
             "tolerance": tolerance}
    warned = [f"the thermal step reached its floor ({MIN_STEP:g} s) above the "
              f"{tolerance:g} K tolerance in {len(floor)} steps (first at t = {floor[0]:.4g} s)"
              ] if floor else []
    return core._finish(run, eng.mu), steps, warned


def _take(run, st: core.Step, ld: core.StepLoad, heat: tuple) -> tuple:
    """The core's step ``st`` under ``ld``, its heat put in as BDF2's derivative of the heat
    generated (``heat``: of the boundary and of the film, each per ring until the step
    before and until this one's start [J]).

    The core puts in each step's mean heat, which lags the end of the step, where BDF2 takes
    its sources, by half a step: first order, an error the predicted temperatures do not see.
    BDF2's derivative of the heat generated is second order at the step's end, and the discs
    still take up what was generated (without losses ``C dT`` is each step's heat). The
    ledger counts the heat generated. Returns the core's advance, surface and thermocouple
    temperatures, and ``heat`` moved on by the step.
    """
    generated = run.e_gen
    source, moved = [], []
    for mean, (before, now) in zip((ld.heat_b, ld.heat_f), heat, strict=True):
        after = now + mean * st.dt
        coef, hist = core.bdf2(1.0, now, before, st.dt, st.index == 1, st.ratio)
        source.append(coef * after / st.dt - hist)
        moved.append((now, after))
    adv, surface, node = core._advance(run, st, replace(ld, heat_b=source[0],
                                                        heat_f=source[1]))
    run.e_gen = generated + float((ld.heat_b.sum() + ld.heat_f.sum()) * st.dt)
    return adv, surface, node, tuple(moved)


def _variable_step(run, eng: Engagement, index: int, t: float, dt: float,
                   dt_prev: float | None) -> core.Step:
    """Step ``index`` ending at ``t``, of length ``dt`` after one of ``dt_prev`` (None: the
    first), its temperatures extrapolated linearly over the two."""
    model, contact, contact_prev = run.model, run.contact, run.contact_prev
    w = dt / dt_prev if dt_prev else 0.0
    contact_est = contact + w * (contact - contact_prev)
    film_est = run.film_T + w * (run.film_T - run.film_T_prev) \
        if run.film_T is not contact else contact_est
    rate = (contact - contact_prev) / dt_prev if dt_prev else np.zeros(contact.size)
    return core.Step(index, t, dt, eng.slip, eng.apply(t),
                     float(run.eff.ctx.duty.separator_at(t)), model.radius, model.area,
                     run.weights, contact_est, film_est, rim_temperature=run.T_sump,
                     sliding_distance=float(eng.y[6]), energy=run.e_gen * model.copies,
                     temperature_rate=float(run.weights @ rate), interface_rate=rate,
                     dt_prev=dt_prev)


def _after(t_lock: float) -> float:
    return t_lock + max(0.1 * t_lock, 0.05)
