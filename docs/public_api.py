"""The project's public names: what the API reference must list and the docstring test checks.

Public are the names a *face* declares: every package and room of the import root has an
``__init__`` whose ``__all__`` is its public API (``wetclutch.simulate``,
``wetclutch.simulate.thermal``, ...); every other module is internal (an underscore name) and
its names are public only where a face lists them. The faces are the packages that
``pyproject.toml`` lists under ``[tool.setuptools] packages`` (``pkgutil.walk_packages`` does
not find the mapped folders of an editable install), but the root ``wetclutch`` itself, which
declares no names (the command line is ``wetclutch.cli``).
"""

from __future__ import annotations

import importlib
import inspect
import tomllib
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parent.parent
CLI = "wetclutch"


def face_names() -> list[str]:
    """The faces' dotted names, in ``pyproject.toml``'s order.

    Returns
    -------
    list of str
    """
    packages = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"][
        "packages"]
    return [p for p in packages if p != CLI]


def faces() -> Iterator[ModuleType]:
    """Every face (importing it).

    Yields
    ------
    module
        A package or room ``__init__`` with an ``__all__``.

    Raises
    ------
    AttributeError
        For a listed package without an ``__all__``: it would have no public names.
    """
    for name in face_names():
        module = importlib.import_module(name)
        if not isinstance(getattr(module, "__all__", None), list | tuple):
            raise AttributeError(f"{name} declares no __all__")
        yield module


def face_of(module_name: str) -> str:
    """The face of a module: its dotted name cut before the first underscore component.

    Parameters
    ----------
    module_name : str
        ``wetclutch.simulate.thermal``, say.

    Returns
    -------
    str
        ``wetclutch.simulate.thermal``.
    """
    parts = module_name.split(".")
    cut = next((i for i, p in enumerate(parts) if p.startswith("_")), len(parts))
    return ".".join(parts[:cut])


def exported(face: ModuleType) -> Iterator[tuple[str, object]]:
    """``(name, object)`` for every name of a face's ``__all__`` (rooms included).

    Parameters
    ----------
    face : module

    Yields
    ------
    tuple of (str, object)
    """
    for name in face.__all__:
        yield name, getattr(face, name)


def _callable(obj) -> bool:
    """A function or class, also behind ``functools`` wrappers (``lru_cache``)."""
    return inspect.isclass(obj) or inspect.isfunction(inspect.unwrap(obj)) and callable(obj)


def public_objects() -> Iterator[tuple[str, object]]:
    """``(dotted name, object)`` for every public function, class and method.

    The dotted name is the face's (``wetclutch.simulate.run``), not the internal module's
    where the object is defined. A class's public methods are the functions its body defines
    whose names do not start with ``_``.

    Yields
    ------
    tuple of (str, object)
    """
    for face in faces():
        for name, obj in exported(face):
            if name.startswith("_") or inspect.ismodule(obj) or not _callable(obj):
                continue
            qual = f"{face.__name__}.{name}"
            yield qual, obj
            if inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    if not attr.startswith("_") and inspect.isfunction(member):
                        yield f"{qual}.{attr}", member


def public_constants() -> Iterator[tuple[str, object]]:
    """``(dotted name, value)`` for every name of a face that is neither a function, a class
    nor a room: the face's constants and tables.

    Yields
    ------
    tuple of (str, object)
    """
    for face in faces():
        for name, obj in exported(face):
            if not (inspect.ismodule(obj) or _callable(obj)):
                yield f"{face.__name__}.{name}", obj


# What each public constant is: a constant has no docstring of its own (autodoc would show its
# type's, ``float``'s or ``dict``'s), so the API reference takes these (``docs/conf.py``), and a
# test checks that every constant of a face has one.
CONSTANTS = {
    "wetclutch.calibration.FIT_INPUTS": "The lab kinds each fit reads, by the fit's name "
    "(``wetclutch calibrate WHAT``): what makes ``wetclutch update`` redo it.",
    "wetclutch.wcdata.CONVENTIONS": "The CF conventions every canonical dataset follows "
    "(its ``Conventions`` attribute).",
    "wetclutch.wcdata.KINDS": "The canonical kinds of lab and fitted datasets by name: each "
    "kind's variables, units, dimensions, attributes and checks (the "
    ":doc:`/generated/schemas` page).",
    "wetclutch.wcdata.SCHEMA_VERSION": "The version of the dataset schemas written into every "
    "stored dataset (2: per-run track radius and load set point as coordinates on ``sample``; "
    "files of version 1 are read).",
    "wetclutch.wcdata.__version__": "The toolkit's version, written into the provenance of "
    "every dataset.",
    "wetclutch.wcdata.readers.ReaderFunc": "The signature of a reader: "
    "``(path, kind, attrs, mapping) -> (dataset, source_metadata)`` (:func:`register`).",
    "wetclutch.simulate.CASES": "The thesis' duty cycles by name: ``case1`` and ``case2`` "
    "(paper A, Fig. A.7), each a function of the force [N] and start temperature [degC].",
    "wetclutch.simulate.KINDS": "The kinds of fitted friction datasets: ``friction_surface`` "
    "(Eq. 7.1) and ``friction_matrix`` (Eq. A.13).",
    "wetclutch.simulate.MATRIX_PARAMS": "The coefficient names of Eq. A.13 "
    "(``C1`` .. ``C4``), as a ``friction_matrix`` dataset stores them.",
    "wetclutch.simulate.MODELS": "The thermal models by the names of "
    "``wetclutch simulate --model``: ``axisym`` (paper A) and ``sector3d`` (paper E), one "
    "signature.",
    "wetclutch.simulate.PRESETS": "The clutch presets by name (``rig``, ``paper_a``, "
    "``paper_e``): nested dicts of the keys a clutch TOML takes (:func:`load_clutch`).",
    "wetclutch.simulate.FLUIDS": "The fluid presets by name (``lsc_fluid``, the thesis' "
    "limited-slip fluid, and ``atf``): a clutch TOML's ``fluid = \"atf\"`` takes one.",
    "wetclutch.simulate.RPM": "Radians per second in one rpm (2 pi / 60).",
    "wetclutch.simulate.SURFACE_PARAMS": "The coefficient names of Eq. 7.1 (``a1`` .. "
    "``a9``), as a ``friction_surface`` dataset stores them.",
    "wetclutch.simulate.thermal.effects.A12_DEFAULTS": "The default constants a..e of the "
    "interface cooling flow, Eq. A.12 (the ``interface_cooling_flow`` effect).",
    "wetclutch.simulate.thermal.effects.BROKEN": "The installed plugins that failed to load, by "
    "name: their source, entry-point target and the reason (read-only).",
    "wetclutch.simulate.thermal.effects.BUILTIN": "The effects that ship with the toolkit.",
    "wetclutch.simulate.thermal.effects.CHANNELS": "The physical channels a discrepancy term "
    "acts in: friction, interface heat, boundary heat, the pressure's radial distribution and "
    "the sensor.",
    "wetclutch.simulate.thermal.effects.DRIVERS": "The drivers of a discrepancy term: name -> "
    "(units, words, its value at a step).",
    "wetclutch.simulate.thermal.effects.EFFECTS": "Every registered effect by name, built-in "
    "and plugin (read-only; plugins load on first use).",
    "wetclutch.simulate.thermal.effects.HOOKS": "The hooks an effect can act through, in the "
    "order a step calls them (:class:`Effect`).",
    "wetclutch.simulate.thermal.effects.SOURCES": "Where each registered effect comes from: "
    "``builtin``, ``in-process`` or the distribution of its plugin (read-only).",
    "wetclutch.simulate.thermal.effects.SPEC": "Each channel's discrepancy term: channel -> "
    "(units of the term, the bounds of its two coefficients, the drivers it takes).",
    "wetclutch.simulate.film.PAPER_E_CONTACT_MODULUS": "Paper E's constant lining modulus "
    "(section 6.1: 5.0 GPa for 3.9-9.7 MPa) against a rigid flat, E / (1 - nu^2) [Pa], with a "
    "Poisson ratio of 0.3 that is an assumption (the thesis gives none).",
    "wetclutch.simulate.drag.ML_MIN": "Cubic metres per second in one mL/min.",
    "wetclutch.simulate.drag.SURFACE_TENSION": "The oil's surface tension [N/m] by default: "
    "mineral-oil ATFs at 40-100 degC (an assumption of this toolkit).",
    "wetclutch.wcdata.readers.TARGET_COLUMNS": "The columns of the target torque file of "
    "``wetclutch rom invert`` (:func:`read_target_table`), with their units.",
    "wetclutch.cli.EXIT_BAD_INPUT": "The exit code of bad input (2): one line per problem on "
    "stderr, naming the file.",
    "wetclutch.cli.EXIT_BUG": "The exit code of an internal error (1): a bug, with its "
    "traceback.",
    "wetclutch.workflows.DATASETS": "The shipped datasets' folder, ``datasets/`` of the "
    "repository (its ``manifest.json`` lists the files).",
}
