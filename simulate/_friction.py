"""The one boundary-friction interface ``mu(v, T, p)`` over either fitted friction kind.

``friction_surface`` is thesis Eq. 7.1 (paper B, Eq. B.1); ``friction_matrix`` is Eq. A.13 with
paper A's interpolation and extrapolation rules. ``Friction`` wraps a fitted dataset of either
kind and warns, and records, when it is evaluated outside the range it was fitted on.

Equation, table, figure and paper (A-E) numbers are those of Marklund (2008).
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from wetclutch.wcdata import InputError, open_dataset

SURFACE_PARAMS = tuple(f"a{k}" for k in range(1, 10))
MATRIX_PARAMS = ("C1", "C2", "C3", "C4")
KINDS = ("friction_surface", "friction_matrix")   # the fitted friction datasets
# A surface's mu does not depend on the pressure: its runs were pooled as one pressure within
# 10 % (the calibration's tolerance, ``flooded_samples``), so a pressure within 10 % of the
# measured ones is not beyond the fit (the rig's 10.3 kN is 3.90 MPa; a 4 MPa run measured
# 3.98..4.1 MPa)
SURFACE_PRESSURE_TOLERANCE = 0.1


class FrictionRangeWarning(UserWarning):
    """Friction evaluated outside the speeds, temperatures or pressures it was fitted on."""


def friction_surface(v, T, a: Sequence[float]) -> np.ndarray:
    r"""Boundary friction coefficient of thesis Eq. 7.1 (paper B, Eq. B.1).

    Parameters
    ----------
    v : array_like
        Sliding speed [m/s].
    T : array_like
        Interface temperature [degC].
    a : sequence of 9 floats
        Coefficients a1..a9 of Eq. 7.1 (a3 in s/m; the others make mu dimensionless).

    Returns
    -------
    numpy.ndarray
        Friction coefficient [-].

    Notes
    -----
    .. math:: \mu = a_1 + a_2 \tanh(a_3 v) + a_4 T + a_5 T^2 + a_6 T^3 + a_7 v + a_8 vT
              + a_9 (vT)^2

    Examples
    --------
    >>> a = [0.09216, 0.010, 12.0, -2.8e-4, 1e-7, -1e-9, -4.32e-3, 5.6e-4, -2e-7]
    >>> round(float(friction_surface(0.25, 70.0, a)), 4)
    0.0913
    """
    a1, a2, a3, a4, a5, a6, a7, a8, a9 = a
    v = np.asarray(v, dtype=float)
    T = np.asarray(T, dtype=float)
    vt = v * T
    return (a1 + a2 * np.tanh(a3 * v) + a4 * T + a5 * T**2 + a6 * T**3 + a7 * v + a8 * vt
            + a9 * vt**2)


def friction_curve_a13(v, C: Sequence[float]) -> np.ndarray:
    r"""Friction-velocity curve of thesis Eq. A.13 for one (pressure, temperature) cell.

    Parameters
    ----------
    v : array_like
        Sliding speed [m/s] (Table A.2 of the thesis takes rpm; here it is m/s).
    C : sequence of 4 floats
        C1 [-], C2 [s/m], C3 [(s/m)^0.1], C4 [-].

    Notes
    -----
    .. math:: \mu = C_1 \tanh(C_2 v) + C_3 v^{0.1} + C_4
    """
    C1, C2, C3, C4 = C
    v = np.asarray(v, dtype=float)
    return C1 * np.tanh(C2 * v) + C3 * np.abs(v) ** 0.1 + C4


def _bracket(grid: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Indices below/above and the linear weight of ``x`` in the sorted ``grid`` (clamped)."""
    if grid.size == 1:
        zero = np.zeros(x.shape, dtype=int)
        return zero, zero, np.zeros(x.shape)
    xc = np.clip(x, grid[0], grid[-1])
    hi = np.clip(np.searchsorted(grid, xc, side="right"), 1, grid.size - 1)
    lo = hi - 1
    w = (xc - grid[lo]) / (grid[hi] - grid[lo])
    return lo, hi, w


def friction_matrix(v, T, p, ds: xr.Dataset) -> np.ndarray:
    """Friction from a fitted Eq. A.13 matrix with paper A's rules (section A.2.2).

    Speeds are clamped to ``[v_clamp_min, v_clamp_max]`` (0.006..0.59 m/s), pressures to the
    measured range; the friction is interpolated linearly between the surrounding (pressure,
    temperature) cells. Outside the measured temperatures the curve keeps the shape of the edge
    cell and C4 moves with the slope ``C4_slope_high`` / ``C4_slope_low`` [1/degC]; beyond
    ``T_outer_min`` / ``T_outer_max`` the friction is constant. Cells that could not be fitted
    (NaN) are filled from the nearest fitted temperature of the same pressure.

    Parameters
    ----------
    v : array_like
        Sliding speed [m/s].
    T : array_like
        Temperature [degC].
    p : array_like
        Nominal pressure [Pa].
    ds : xarray.Dataset
        A ``friction_matrix`` fitted dataset.
    """
    v, T, p = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (v, T, p)))
    vc = np.clip(v, ds.attrs["v_clamp_min"], ds.attrs["v_clamp_max"])
    temps = ds["temperature"].values
    pressures = ds["pressure"].values
    C = ds["value"].transpose("pressure", "temperature", "param").values
    Tc = np.clip(T, ds.attrs["T_outer_min"], ds.attrs["T_outer_max"])
    Tin = np.clip(Tc, temps[0], temps[-1])
    shift = np.where(Tc > temps[-1], (Tc - temps[-1]) * ds.attrs["C4_slope_high"],
                     np.where(Tc < temps[0], (Tc - temps[0]) * ds.attrs["C4_slope_low"], 0.0))
    ip0, ip1, wp = _bracket(pressures, p)
    it0, it1, wt = _bracket(temps, Tin)
    out = np.zeros(v.shape)
    for ip, fp in ((ip0, 1 - wp), (ip1, wp)):
        for it, ft in ((it0, 1 - wt), (it1, wt)):
            cell = C[ip, it]
            mu = friction_curve_a13(vc, cell.T)
            out += fp * ft * mu
    return out + shift


def reference_pressure(ds: xr.Dataset) -> float:
    """The pressure [Pa] a fitted friction dataset describes: a single-pressure surface's
    pressure, else the middle of the fitted pressure range (``load_dependent_friction``'s
    default p_ref).

    Parameters
    ----------
    ds : xarray.Dataset
        A fitted ``friction_surface`` or ``friction_matrix`` dataset (its ``pressure``, or
        ``p_min`` and ``p_max`` attributes, in Pa).

    Returns
    -------
    float
        The reference pressure [Pa].
    """
    pressure = ds.attrs.get("pressure")
    if isinstance(pressure, (int, float, np.floating)):
        return float(pressure)
    return 0.5 * (ds.attrs["p_min"] + ds.attrs["p_max"])


class Friction:
    """``mu(v, T, p)`` of a fitted ``friction_surface`` or ``friction_matrix`` dataset.

    Evaluation outside the fitted range issues a ``FrictionRangeWarning`` once per kind of
    excursion and appends it to ``warnings`` (simulations copy that list into their attrs).

    Parameters
    ----------
    ds : xarray.Dataset
        A fitted ``friction_surface`` (Eq. 7.1) or ``friction_matrix`` (Eq. A.13) dataset.
    hold_edges : bool
        Hold a surface's friction at the edge of its fitted range above the fastest fitted
        speed and outside the fitted temperatures (paper A's rule for the matrix, which
        ``friction_matrix`` applies anyway); the excursion is still warned and recorded.
        Default False: Eq. 7.1 is evaluated where it is asked.

    Raises
    ------
    ValueError
        A dataset of another kind.

    Examples
    --------
    >>> mu = Friction(xr.open_dataset("surface.nc"))                       # doctest: +SKIP
    >>> mu(0.25, 85.0, 3.9e6)                                              # doctest: +SKIP
    """

    def __init__(self, ds: xr.Dataset, hold_edges: bool = False):
        kind = ds.attrs.get("kind")
        if kind not in KINDS:
            raise ValueError(f"not a fitted friction dataset (kind {kind!r})")
        self.ds = ds
        self.kind = kind
        self.hold_edges = hold_edges
        self._excursions: dict[str, list] = {}
        self._checks = 0                      # range checks made, one per recorded evaluation
        self._outside: dict[str, int] = {}    # of which outside, by quantity
        self._bounds: tuple | None = None
        if kind == "friction_surface":
            # by position rather than .sel per coefficient: a screen makes one per run
            names, values = [str(k) for k in ds["param"].values], ds["value"].values
            self._a = [float(values[names.index(k)]) for k in SURFACE_PARAMS]

    @property
    def reference_pressure(self) -> float:
        """The pressure [Pa] the fit describes (``reference_pressure``)."""
        return reference_pressure(self.ds)

    @property
    def warnings(self) -> list[str]:
        """One sentence per quantity evaluated outside its fitted range, with the whole range
        it was evaluated over."""
        return [f"friction evaluated at {name} {lo:.4g}..{hi:.4g} {unit}, outside the fitted "
                f"{flo:.4g}..{fhi:.4g} {unit}"
                for name, (lo, hi, flo, fhi, unit) in self._excursions.items()]

    @property
    def extrapolation(self) -> list[dict]:
        """How far the evaluations left the fitted ranges: one record per quantity outside,
        with ``variable``, ``unit``, the ``fitted`` range, the range ``reached``, the
        ``extreme`` (the value furthest beyond the fitted range) and ``fraction`` (the share
        of the range checks, one per recorded step, that were outside). Results carry it in
        their ``extrapolation`` attribute, and reports and rankings mark their values by it.
        """
        out = []
        for name, (lo, hi, flo, fhi, unit) in self._excursions.items():
            extreme = hi if hi - fhi >= flo - lo else lo
            out.append({"variable": name, "unit": unit, "fitted": [flo, fhi],
                        "reached": [lo, hi], "extreme": extreme,
                        "fraction": self._outside.get(name, 0) / max(self._checks, 1)})
        return out

    def _limits(self) -> tuple:
        """Per quantity: its name, the fitted range, unit and relative slack (read once: an
        integrator checks the range at every recorded step)."""
        if self._bounds is None:
            a = self.ds.attrs
            slack = SURFACE_PRESSURE_TOLERANCE if self.kind == "friction_surface" else 0.0
            self._bounds = tuple(
                (name, float(a[f"{q}_min"]), float(a[f"{q}_max"]), unit, tol)
                for name, q, unit, tol in (("speed", "v", "m/s", 1e-9),
                                           ("temperature", "T", "degC", 1e-9),
                                           ("pressure", "p", "Pa", max(slack, 1e-9))))
        return self._bounds

    def _check_range(self, v, T, p) -> None:
        self._checks += 1
        for (name, lo, hi, unit, tol), x in zip(self._limits(), (v, T, p), strict=True):
            x = np.asarray(x, dtype=float).ravel()
            if not x.size:
                continue
            # fmin/fmax skip NaN as nanmin/nanmax do, at a fraction of their cost on the few
            # elements of a step
            x_lo, x_hi = float(np.fmin.reduce(x)), float(np.fmax.reduce(x))
            if x_lo >= lo - tol * abs(lo) and x_hi <= hi + tol * abs(hi):
                continue
            self._outside[name] = self._outside.get(name, 0) + 1
            seen = self._excursions.get(name)
            if seen is None:
                self._excursions[name] = [x_lo, x_hi, lo, hi, unit]
                warnings.warn(self.warnings[-1], FrictionRangeWarning, stacklevel=3)
            else:
                seen[0], seen[1] = min(seen[0], x_lo), max(seen[1], x_hi)

    def __call__(self, v, T, p) -> np.ndarray:
        """Friction coefficient [-] at speed v [m/s], temperature T [degC], pressure p [Pa]."""
        self._check_range(v, T, p)
        return self.value(v, T, p)

    def value(self, v, T, p) -> np.ndarray:
        """The friction coefficient without the range check (an integrator's inner loop, which
        checks the range where it records).

        Parameters
        ----------
        v : array_like
            Sliding speed [m s-1].
        T : array_like
            Temperature [degC].
        p : array_like
            Contact pressure [Pa].

        Returns
        -------
        numpy.ndarray
            Friction coefficient [1].
        """
        if self.kind == "friction_surface":
            if self.hold_edges:
                a = self.ds.attrs
                v = np.minimum(v, a["v_max"])
                T = np.clip(T, a["T_min"], a["T_max"])
            return friction_surface(v, T, self._a) * np.ones_like(np.asarray(p, dtype=float))
        return friction_matrix(v, T, p, self.ds)


def describe_extrapolation(records: list[dict] | str) -> str:
    """One line on how far a result left its friction's fitted ranges; ``""`` within them.

    Parameters
    ----------
    records : list of dict or str
        :attr:`Friction.extrapolation`, or its JSON (a result's ``extrapolation`` attribute).

    Returns
    -------
    str
        E.g. ``"temperature to 194 degC (fitted 30..104 degC, 41 % of the run beyond)"``,
        one clause per quantity joined by ``"; "``.

    Examples
    --------
    >>> describe_extrapolation([{"variable": "temperature", "unit": "degC",
    ...     "fitted": [30.0, 104.0], "reached": [80.0, 194.0], "extreme": 194.0,
    ...     "fraction": 0.41}])
    'temperature to 194 degC (fitted 30..104 degC, 41 % of the run beyond)'
    """
    if isinstance(records, str):
        records = json.loads(records or "[]")
    return "; ".join(f"{r['variable']} to {r['extreme']:.4g} {r['unit']} (fitted "
                     f"{r['fitted'][0]:.4g}..{r['fitted'][1]:.4g} {r['unit']}, "
                     f"{100 * r['fraction']:.0f} % of the run beyond)" for r in records)


def as_friction(friction: Friction | xr.Dataset | str | Path, *,
                fitted: bool = False) -> Friction:
    """The one friction type of the toolkit, from whatever a user holds.

    Every function that takes a friction converts it here; the fitted dataset stays reachable
    as ``Friction.ds`` (its provenance, covariance and valid range).

    Parameters
    ----------
    friction : Friction, xarray.Dataset, str or pathlib.Path
        An evaluated :class:`Friction` (a new one of its dataset, so that each use keeps its own
        record of range excursions), a fitted ``friction_surface`` (Eq. 7.1) or
        ``friction_matrix`` (Eq. A.13) dataset, or the path of one. Where the fitted dataset is
        not needed (the thermal models, the gap workflow) any callable ``mu(v, T, p)`` is taken
        as it is, for analytic checks.
    fitted : bool
        The caller needs the fitted dataset (its covariance or provenance): a bare callable is
        refused.

    Returns
    -------
    Friction
        ``mu(v, T, p)`` of the fit.

    Raises
    ------
    InputError
        A dataset or file of another kind, a file that cannot be read, or a bare callable where
        ``fitted``.
    """
    if isinstance(friction, Friction):
        return Friction(friction.ds, hold_edges=friction.hold_edges)
    if callable(friction):
        if fitted:
            raise InputError("this needs the fitted friction (its dataset's provenance and "
                             "covariance): give the friction_surface or friction_matrix "
                             "dataset, its file or its Friction, not a bare mu(v, T, p)")
        return friction
    if isinstance(friction, xr.Dataset):
        if friction.attrs.get("kind") not in KINDS:
            raise InputError(f"expected a fitted friction dataset ({' or '.join(KINDS)}), got "
                             f"kind {friction.attrs.get('kind')!r}")
        return Friction(friction)
    return Friction(open_dataset(friction, KINDS, option="friction"))
