"""The reduced model as an FMI 2.0 co-simulation FMU that needs no Python on its target.

The FMU's model is C: ``rom_c.c`` (the reduced model's discrete algorithm, the same code the
Python package runs through ctypes) inside ``fmu_wrapper.c`` (the FMI functions), with the
reduced model's matrices as one generated header of default parameter values. FMI 2.0 has no
arrays, so every matrix entry is a scalar parameter (``A[i,j]``, row-major; variability
``fixed``). The friction surface's Eq. 7.1 coefficients are the parameters ``mu_a1`` ..
``mu_a9``: set them before initialisation to run the FMU on another material and fluid; their
start values are those of the friction the export is given, else of the fit the reduced model
carries. The sources go into the FMU (``sources/``) and the system's C compiler builds its
binary for this platform (``binaries/linux64``); FMPy's copies of the FMI 2.0 headers are used to
compile it (``fmpy`` is needed to export, not to run the FMU).

Inputs: ``axial_force`` [N], ``slip_speed`` [rad/s], ``oil_temperature`` [degC], held over each
communication step. Outputs: ``torque`` [N m], ``thermocouple_temperature``,
``interface_temperature_max`` and ``interface_temperature_mean`` [degC], and
``envelope_exceeded``: 1 from the first step whose inputs leave the envelope (that step returns
``fmi2Warning`` and logs which input, when and the envelope), else 0. One ``fmi2DoStep`` of size
h is one step of the reduced model (BDF2, the inputs those of the step's end); every step has
the first one's size.
"""

from __future__ import annotations

import hashlib
import os
import platform
import shutil
import tempfile
import uuid
import zipfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
import xarray as xr

from wetclutch.simulate._friction import Friction
from wetclutch.simulate.rom._compiled import (
    MU_SLICE,
    SOURCE,
    CompilerError,
    compile_source,
    parameters,
)
from wetclutch.simulate.rom._reduction import envelope_of
from wetclutch.wcdata import InputError, atomic_target

WRAPPER = Path(__file__).with_name("fmu_wrapper.c")
IDENTIFIER = "wetclutch_rom"
INPUTS = (("axial_force", "N", "axial force on the pack"),
          ("slip_speed", "rad/s", "slip speed"),
          ("oil_temperature", "degC", "oil temperature: the supply's, the axial faces' and the "
           "inner rim's reference (the sump's start)"))
SIZES = 3   # r, nr, k: constants (they size the FMU's memory)
OUTPUTS = (("torque", "N.m", "torque of the clutch"),
           ("thermocouple_temperature", "degC", "thermocouple reading"),
           ("interface_temperature_max", "degC", "hottest interface temperature"),
           ("interface_temperature_mean", "degC", "area-mean interface temperature"),
           ("envelope_exceeded", "1", "1 once an input has left the reduced model's envelope "
            "(logged as a warning), else 0"))
VR_PARAM = 100


def _headers() -> Path:
    try:
        import fmpy  # start-up time and an optional dependency: only for an export
    except ImportError:
        raise InputError("rom export needs FMPy for the FMI 2.0 headers: pip install fmpy") \
            from None
    return Path(fmpy.__file__).parent / "c-code"


def _platform() -> str:
    if platform.system() != "Linux":
        raise InputError(f"rom export builds the FMU's binary for Linux; on {platform.system()} "
                         "compile its sources/ with that platform's compiler")
    return "linux64" if platform.architecture()[0] == "64bit" else "linux32"


def model_description(names: list[str], values, guid: str, description: str,
                      oil: float) -> str:
    """The FMU's ``modelDescription.xml``.

    Parameters
    ----------
    names : list of str
        The parameters' names (:func:`wetclutch.simulate.rom._compiled.parameters`).
    values : sequence of float
        Their start values.
    guid : str
        The FMU's GUID.
    description : str
        What the reduced model is of.
    oil : float
        The oil temperature input's start value [degC].

    Returns
    -------
    str
        The XML text.
    """
    rows = []
    for vr, (name, unit, text) in enumerate(INPUTS):
        start = oil if name == "oil_temperature" else 0.0
        rows.append(f'  <ScalarVariable name="{name}" valueReference="{vr}" causality="input" '
                    f'variability="continuous" description={quoteattr(text)}>'
                    f'<Real unit="{unit}" start="{start!r}"/></ScalarVariable>')
    for k, (name, unit, text) in enumerate(OUTPUTS):
        rows.append(f'  <ScalarVariable name="{name}" valueReference="{len(INPUTS) + k}" '
                    f'causality="output" variability="continuous" initial="calculated" '
                    f'description={quoteattr(text)}><Real unit="{unit}"/></ScalarVariable>')
    friction = range(len(names))[MU_SLICE]
    for k, (name, value) in enumerate(zip(names, values, strict=True)):
        kind = ('causality="local" variability="constant"' if k < SIZES
                else 'causality="parameter" variability="fixed"')
        text = (f' description="Eq. 7.1 friction coefficient {name[3:]} (Marklund 2008): set '
                'it to run another material and fluid"' if k in friction else "")
        rows.append(f'  <ScalarVariable name={quoteattr(name)} valueReference="{VR_PARAM + k}" '
                    f'{kind} initial="exact"{text}><Real start="{float(value)!r}"/>'
                    '</ScalarVariable>')
    first = len(INPUTS) + 1
    outputs = "".join(f'<Unknown index="{first + k}"/>' for k in range(len(OUTPUTS)))
    units = "".join(f'<Unit name="{u}"/>' for u in sorted({u for _, u, _ in INPUTS + OUTPUTS}))
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<fmiModelDescription fmiVersion="2.0" modelName="{IDENTIFIER}" guid="{guid}" '
        f'description={quoteattr(description)} generationTool="wetclutch" '
        'variableNamingConvention="structured" numberOfEventIndicators="0">\n'
        f'<CoSimulation modelIdentifier="{IDENTIFIER}" '
        'canHandleVariableCommunicationStepSize="false" '
        'canNotUseMemoryManagementFunctions="true"'
        '>\n<SourceFiles><File name="fmu_wrapper.c"/></SourceFiles></CoSimulation>\n'
        f"<UnitDefinitions>{units}</UnitDefinitions>\n"
        "<ModelVariables>\n" + "\n".join(rows) + "\n</ModelVariables>\n"
        f"<ModelStructure><Outputs>{outputs}</Outputs>"
        f"<InitialUnknowns>{outputs}</InitialUnknowns></ModelStructure>\n"
        "</fmiModelDescription>\n")


def export(rom: xr.Dataset, out: str | Path, friction: Friction | None = None) -> Path:
    """Write ``rom`` as an FMI 2.0 co-simulation FMU (atomically).

    Parameters
    ----------
    rom : xarray.Dataset
        A reduced model of :func:`wetclutch.simulate.rom.build`.
    out : str or pathlib.Path
        The ``.fmu`` to write.
    friction : wetclutch.simulate.Friction, optional
        The friction surface whose coefficients are the start values of the parameters
        ``mu_a1`` .. ``mu_a9`` (default: the fit the reduced model carries; needed for a
        model built without one).

    Returns
    -------
    pathlib.Path
        ``out``.

    Raises
    ------
    InputError
        A friction matrix, no friction for a model built without one, no FMPy (its headers),
        or no C compiler.
    """
    out = Path(out)
    names, values = parameters(rom, friction)
    if np.isnan(values[MU_SLICE]).any():
        raise InputError("rom export: the reduced model was built without a friction; give "
                         "the friction whose coefficients start the FMU's mu_a1..mu_a9 "
                         "parameters (--friction FIT.nc)")
    digest = hashlib.sha256(values.tobytes() + SOURCE.read_bytes() + WRAPPER.read_bytes())
    guid = "{" + str(uuid.UUID(digest.hexdigest()[:32])) + "}"
    headers = _headers()
    a = rom.attrs
    of = ("grooved sector model, Marklund 2008, paper E" if a.get("model") == "sector3d"
          else "axisymmetric model, Marklund 2008, paper A")
    description = (f"wetclutch reduced model of the {a['preset']} clutch's {of}: "
                   f"{a['states']} states")
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        sources = root / "sources"
        sources.mkdir()
        shutil.copy(SOURCE, sources / SOURCE.name)
        shutil.copy(WRAPPER, sources / WRAPPER.name)
        body = ",\n".join(f"  {float(v)!r}" for v in values)
        env = envelope_of(rom)
        oil = float(np.mean(env.start_temperature))
        bounds = [*env.force, *env.slip, *env.start_temperature]
        (sources / "rom_params.h").write_text(
            f"#define NP {values.size}\n#define ROM_GUID \"{guid}\"\n"
            f"#define OIL_START {oil!r}\n"
            f"#define ENVELOPE {{{', '.join(repr(float(x)) for x in bounds)}}}\n"
            f"static const double P_DEFAULT[NP] = {{\n{body}\n}};\n")
        binary = root / "binaries" / _platform() / f"{IDENTIFIER}.so"
        try:
            compile_source([sources / WRAPPER.name], binary, include=[headers, sources])
        except CompilerError as err:
            raise InputError(f"rom export: {err}") from None
        (root / "modelDescription.xml").write_text(model_description(names, values, guid,
                                                                     description, oil))
        out.parent.mkdir(parents=True, exist_ok=True)
        with atomic_target(out, ".fmu") as partial:
            with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as z:
                for f in sorted(root.rglob("*")):
                    if f.is_file():
                        z.write(f, f.relative_to(root).as_posix())
            os.chmod(partial, 0o644)
    return out
