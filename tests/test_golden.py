"""The model core against golden results (``tests/golden``): every result variable of every
case, both models, three presets, Case 1 and Case 2, every effect alone and all together, with
and without flow factors.

``golden_v1`` was recorded from the first round's models (before the model core): the core must
reproduce it with the first round's upwind advection of the interface oil flow. ``golden_v2``
was recorded once after the second-order (van Leer) advection became the default; it differs
from v1 only in the axisymmetric cases with ``interface_cooling_flow`` on (the ``rig`` and
``paper_a`` presets' own effects, that effect alone, and all effects), where every variable the
interface temperature reaches moves: temperatures, torques (through mu(T)), energies, the A.12
flow (through T_mean) and the mean friction. The sector model has no A.12 flow: its v2 equals
v1 (checked when v2 was recorded). ``golden_v3`` (all cases, both models) was recorded once the
sump's temperature was stepped by BDF2 with the solids, the rim at its extrapolated temperature
(second order in time; the first round stepped it by explicit Euler): it differs from v2 only in
the cases that warm the sump, so v1 is compared on the cases without one, v3 on every case (v2,
which v3 contains, is in the history). The first round's upwind scheme is run only where
advection acts (the axisymmetric model's interface flow); elsewhere the scheme is shown to have
no action and v1's record is compared with v3's.
"""

import json
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

GOLDEN = Path(__file__).resolve().parent / "golden"
sys.path.insert(0, str(GOLDEN))

import cases  # noqa: E402

RTOL = 1e-10          # smooth paths: the same arithmetic in another order
RTOL_FILM = 1e-6      # the flow-factor force balance converges to its own tolerance
# absolute floors: a variable near zero is compared to the scale of what it measures
FLOOR = {"torque": 1e-9, "energy": 1e-9, "temperature": 1e-9, "separation": 1e-15,
         "film": 1e-12, "cooling_flow": 1e-18, "friction": 1e-13}


def _floor(name: str, ref: np.ndarray, rtol: float) -> float:
    kind = next((k for k in FLOOR if k in name), None)
    scale = float(np.nanmax(np.abs(ref))) if np.isfinite(ref).any() else 0.0
    return max(FLOOR.get(kind, 1e-12), rtol * scale)


def _records(tag: str) -> tuple[dict[str, dict], dict]:
    golden = np.load(GOLDEN / f"golden_{tag}.npz")
    by_case: dict[str, dict] = {}
    for k in golden.files:
        case, var = k.split("|")
        by_case.setdefault(case, {})[var] = golden[k]
    return by_case, json.loads((GOLDEN / f"golden_{tag}.json").read_text())


def _differences(key: str, got: dict, ref: dict, rtol: float) -> list[str]:
    problems = []
    if set(got) != set(ref):
        problems.append(f"{key}: variables {sorted(set(got) ^ set(ref))} differ")
    for name in set(got) & set(ref):
        a, b = got[name], ref[name]
        if a.shape != b.shape or not np.array_equal(np.isnan(a), np.isnan(b)):
            problems.append(f"{key}: {name} shape or NaN pattern differs")
            continue
        err = float(np.nanmax(np.abs(a - b))) if a.size else 0.0
        tol = _floor(name, b, rtol)
        if err > tol:
            problems.append(f"{key}: {name} off by {err:.3g} (tolerance {tol:.3g})")
    return problems


def _selected(select) -> list:
    chosen = [(key, spec) for key, *spec in cases.cases() if select(key, spec)]
    assert chosen
    return chosen


def compare(tag: str, select=lambda key, spec: True, advection: str | None = None) -> list[str]:
    """Run the selected cases and compare every variable and the warnings with the record."""
    by_case, notes = _records(tag)
    problems = []
    for key, spec in _selected(select):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = cases.run_case(*spec, advection=advection)
        problems += _differences(key, cases.numeric(ds), by_case[key],
                                 RTOL_FILM if spec[-1] else RTOL)
        if json.loads(ds.attrs["warnings"]) != notes[key]:
            problems.append(f"{key}: warnings {ds.attrs['warnings']} != {notes[key]}")
    return problems


def _without_sump(key: str, spec: list) -> bool:
    return not cases.has_sump(spec[1], spec[3])


def _advected(spec: list) -> bool:
    return cases.advection_acts(spec[0], spec[1], spec[3])


def test_model_core_reproduces_the_first_round():
    """The cases the first round's upwind advection acts on, run with it."""
    problems = compare("v1", lambda key, spec: _without_sump(key, spec) and _advected(spec),
                       advection="upwind")
    assert not problems, "\n".join(problems[:40])


def test_the_first_rounds_record_is_the_third_where_the_scheme_has_no_action():
    """Where no advection acts and no sump warms, the first round's record equals the third's,
    so the run that reproduces v3 reproduces v1 (within twice the tolerance); that the scheme
    has no action there is the next test's, run and not assumed."""
    first, notes_first = _records("v1")
    third, notes_third = _records("v3")
    problems = []
    for key, spec in _selected(lambda key, spec: _without_sump(key, spec)
                               and not _advected(spec)):
        problems += _differences(key, first[key], third[key], RTOL_FILM if spec[-1] else RTOL)
        if notes_first[key] != notes_third[key]:
            problems.append(f"{key}: warnings {notes_first[key]} != {notes_third[key]}")
    assert not problems, "\n".join(problems[:40])


@pytest.mark.parametrize("key", ["sector3d/rig/case1/all", "axisym/paper_e/case2/preset"])
def test_the_advection_scheme_has_no_action_where_nothing_is_advected(key):
    spec = next(spec for k, *spec in cases.cases() if k == key)
    assert not _advected(spec)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        upwind, van_leer = (cases.numeric(cases.run_case(*spec, advection=scheme))
                            for scheme in ("upwind", "van_leer"))
    assert upwind.keys() == van_leer.keys()
    for name in upwind:
        assert np.array_equal(upwind[name], van_leer[name], equal_nan=True), name


@pytest.mark.parametrize("model", ["axisym", "sector3d"])
def test_model_core_reproduces_the_third_golden_results(model):
    problems = compare("v3", lambda key, spec: key.startswith(model))
    assert not problems, "\n".join(problems[:40])


def test_paths_beyond_the_matrix_match_the_first_round():
    """The explicit scheme, two interfaces, a given T_amb and the sector model without grooves,
    recorded from the first round's code (``extra.py``); the cases that warm the sump
    (``extra.SUMP``) with ``golden_v3_extra``, recorded once the sump was stepped by BDF2."""
    import extra

    first, third = (np.load(GOLDEN / f"golden_{tag}_extra.npz") for tag in ("v1", "v3"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        got = extra.run_extra()
    problems = []
    for k in first.files:
        case, name = k.split("|")
        a, b = got[case][name], (third if case in extra.SUMP else first)[k]
        if not np.array_equal(np.isnan(a), np.isnan(b)):
            problems.append(f"{case}: {name} NaN pattern differs")
            continue
        diff = np.abs(a - b)[~np.isnan(b)]
        err = float(diff.max()) if diff.size else 0.0
        if err > _floor(name, b, RTOL):
            problems.append(f"{case}: {name} off by {err:.3g}")
    assert not problems, "\n".join(problems)
