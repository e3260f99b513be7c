"""The reduced model's discrete algorithm in C (``rom_c.c``): its parameters as one flat vector,
the compiled library, and a run through ctypes.

The C code is :mod:`wetclutch.simulate.rom`'s algorithm line by line, for a friction surface
(Marklund 2008, Eq. 7.1) only. The surface's coefficients a1..a9 are parameters like the
matrices (``mu_a1`` .. ``mu_a9``): a run takes them from the friction it is given, else from
the fit the reduced model carries, so one compiled model serves every material and fluid. The
library is compiled with the system's C compiler (``CC``, else ``cc``) on first use and kept in
the user's cache (``$XDG_CACHE_HOME/wetclutch``, else ``~/.cache/wetclutch``), named by the
source's hash. The FMU (:mod:`wetclutch.simulate.rom`) compiles the same file with its FMI
wrapper, and its parameters are :func:`parameters`' names and values.
"""

from __future__ import annotations

import ctypes
import hashlib
import json
import os
import shutil
import subprocess
from functools import lru_cache
from pathlib import Path

import numpy as np
import xarray as xr

from wetclutch.simulate._friction import Friction
from wetclutch.simulate.rom._reduction import carries_friction, envelope_of, friction_of
from wetclutch.simulate.rom._step import OUTPUTS
from wetclutch.wcdata import InputError, atomic_target

SOURCE = Path(__file__).with_name("rom_c.c")
A12 = ("a", "b", "c", "d", "e", "Q_tot")
GROOVE = ("depth", "r_mid", "rho_ref", "rho_40", "expansion", "eta_40", "viscosity_beta")
MU = tuple(f"a{i}" for i in range(1, 10))
# the scalars before the matrices, in the order of rom_c.c's enum
SCALARS = ("r", "nr", "k", "q_ref", "contact_area", "interfaces", "copies", "sensor_tau",
           "temperature_dependent_friction", "flow_law", *(f"a12_{n}" for n in A12),
           *(f"groove_{n}" for n in GROOVE), *(f"mu_{n}" for n in MU))
FLOW_LAWS = {"none": 0.0, "a12": 1.0, "groove": 2.0}
MU_SLICE = slice(SCALARS.index("mu_a1"), SCALARS.index("mu_a9") + 1)   # a1..a9 in the vector
MATRICES = ("A", "B", "N", "N_u", "C_y", "D_y", "D_oil", "input_projection", "radius", "area",
            "ring_weight", "C_groove")


class CompilerError(RuntimeError):
    """No C compiler could build the reduced model's library."""


def surface_coefficients(friction: Friction) -> np.ndarray:
    """The Eq. 7.1 coefficients a1..a9 of a friction surface, as the C model takes them.

    Parameters
    ----------
    friction : wetclutch.simulate.Friction
        A fitted ``friction_surface``.

    Returns
    -------
    numpy.ndarray
        a1..a9.

    Raises
    ------
    InputError
        A friction matrix (the C code has Eq. 7.1 only).
    """
    if friction.kind != "friction_surface":
        raise InputError(f"the friction is a {friction.kind}; the C model (and the FMU) "
                         "evaluate a friction_surface (Eq. 7.1) only")
    return np.array(friction._a, dtype=float)


def parameters(rom: xr.Dataset, friction: Friction | None = None
               ) -> tuple[list[str], np.ndarray]:
    """The reduced model as the flat parameter vector of ``rom_c.c``, with a name for each.

    Parameters
    ----------
    rom : xarray.Dataset
        A reduced model of :func:`wetclutch.simulate.rom.build`.
    friction : wetclutch.simulate.Friction, optional
        The friction surface whose coefficients fill ``mu_a1`` .. ``mu_a9`` (default: the fit
        the reduced model carries; NaN where it carries none, to be set before a run).

    Returns
    -------
    names : list of str
        ``SCALARS``, then every matrix entry as ``NAME[i,j]`` (row-major) or ``NAME[i]``.
    values : numpy.ndarray
        The values, float64.

    Raises
    ------
    InputError
        A friction matrix (the C code has Eq. 7.1 only).
    """
    if friction is None and carries_friction(rom):
        friction = friction_of(rom)
    coefficients = np.full(9, np.nan) if friction is None else surface_coefficients(friction)
    a = rom.attrs
    flow = json.loads(a["cooling_flow"]) or {}
    groove = json.loads(a.get("groove_flow", "null")) or {}
    law = "a12" if flow else "groove" if groove else "none"
    r, nr, k = rom.sizes["state"], rom.sizes["ring"], rom.sizes["mode"]
    scalars = [r, nr, k, a["q_ref"], a["contact_area"], a["interfaces"], a.get("copies", 1.0),
               a["sensor_tau"], a["temperature_dependent_friction"], FLOW_LAWS[law],
               *(flow.get(n, 0.0) for n in A12), *(groove.get(n, 0.0) for n in GROOVE),
               *coefficients]
    names, values = list(SCALARS), [float(x) for x in scalars]
    for name in MATRICES:   # an axisymmetric model's groove row is zeros (no grooves)
        x = np.atleast_1d(rom[name].values if name in rom else np.zeros(r))
        if x.ndim == 2:
            names += [f"{name}[{i},{j}]" for i in range(x.shape[0]) for j in range(x.shape[1])]
        else:
            names += [f"{name}[{i}]" for i in range(x.size)]
        values += x.ravel().tolist()
    return names, np.array(values)


def _cache() -> Path:
    root = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(root) / "wetclutch"


def compile_source(sources: list[Path], out: Path, include: list[Path] = ()) -> Path:
    """Compile C ``sources`` into the shared library ``out`` (written atomically).

    Parameters
    ----------
    sources : list of pathlib.Path
        The C files.
    out : pathlib.Path
        The library to write.
    include : list of pathlib.Path, optional
        Header folders.

    Returns
    -------
    pathlib.Path
        ``out``.

    Raises
    ------
    CompilerError
        No compiler, or the compilation failed (its message).
    """
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not cc:
        raise CompilerError("no C compiler (set CC, or install cc/gcc)")
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_target(out, ".so") as tmp:
        cmd = [cc, "-O2", "-shared", "-fPIC", *(f"-I{p}" for p in include),
               *map(str, sources), "-o", str(tmp), "-lm"]
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode:
            raise CompilerError(f"{' '.join(cmd)} failed: {done.stderr.strip()}")
    return out


@lru_cache(maxsize=1)
def library() -> ctypes.CDLL:
    """The compiled ``rom_c.c`` (compiled once per source version and kept in the cache).

    Returns
    -------
    ctypes.CDLL
        With ``rom_work_size``, ``rom_setup``, ``rom_step`` and ``rom_run``.

    Raises
    ------
    CompilerError
        No C compiler could build it.
    """
    digest = hashlib.sha256(SOURCE.read_bytes()).hexdigest()[:16]
    path = _cache() / f"rom_c-{digest}.so"
    if not path.is_file():
        compile_source([SOURCE], path)
    lib = ctypes.CDLL(str(path))
    dp = ctypes.POINTER(ctypes.c_double)
    lib.rom_work_size.argtypes = [dp]
    lib.rom_run.argtypes = [dp, dp, ctypes.c_int, ctypes.c_double, dp, dp, dp, dp]
    return lib


def _ptr(x: np.ndarray):
    return x.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


class CModel:
    """A reduced model ready to run in C: its parameters, friction and envelope read once.

    Parameters
    ----------
    rom : xarray.Dataset
        A reduced model (one built without a friction takes it at each run).
    friction : wetclutch.simulate.Friction, optional
        The friction surface to run on (default: the fit the reduced model carries).

    Raises
    ------
    CompilerError
        No C compiler.
    InputError
        A friction matrix.
    """

    def __init__(self, rom: xr.Dataset, friction: Friction | None = None):
        _, self.P = parameters(rom, friction)
        self.lib = library()
        self.work = np.zeros(self.lib.rom_work_size(_ptr(self.P)))
        self.mu = friction if friction is not None or not carries_friction(rom) \
            else friction_of(rom)
        self.envelope = envelope_of(rom)
        self.radius = rom["radius"].values
        self.contact_area = rom.attrs["contact_area"]

    def run(self, time: np.ndarray, force: np.ndarray, slip: np.ndarray,
            oil: np.ndarray, friction: Friction | None = None) -> dict:
        """:func:`wetclutch.simulate.rom.run` in C (the same algorithm, the same outputs).

        Parameters
        ----------
        time : numpy.ndarray
            Step times [s], equally spaced.
        force, slip, oil : numpy.ndarray
            Axial force [N], slip speed [rad s-1] and oil temperature [degC] at each time.
        friction : wetclutch.simulate.Friction, optional
            The friction surface of this run (its coefficients the parameters ``mu_a1`` ..
            ``mu_a9``; its range checked and warned in it); default the model's.

        Returns
        -------
        dict
            ``OUTPUTS`` on ``time`` and ``warnings`` (outside the envelope; outside the
            friction's fitted range, its temperatures taken as the interface's mean to
            hottest).

        Raises
        ------
        InputError
            No friction (a model built without one), a friction matrix, or a singular step
            matrix.
        """
        mu, P = self.mu, self.P
        if friction is not None:
            mu, P = friction, self.P.copy()
            P[MU_SLICE] = surface_coefficients(friction)
        if mu is None:
            raise InputError("the reduced model was built without a friction: give the "
                             "friction to run it on")
        out = np.zeros((time.size, len(OUTPUTS)))
        arrays = [np.ascontiguousarray(x, dtype=float) for x in (force, slip, oil)]
        if self.lib.rom_run(_ptr(P), _ptr(self.work), time.size - 1,
                            float(time[1] - time[0]), *map(_ptr, arrays), _ptr(out)):
            raise InputError("the reduced model's step matrix is singular at this time step")
        result = {name: out[:, i].copy() for i, name in enumerate(OUTPUTS)}
        mu._check_range(self.radius[None, :] * slip[:, None],
                        np.r_[result["interface_temperature_mean"],
                              result["interface_temperature_max"]],
                        force / self.contact_area)
        return {**result, "warnings": self.envelope.outside(force, slip, oil) + mu.warnings}
