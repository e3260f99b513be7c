"""The validation ledger: every quantitative claim, its evidence, the figure measured, the test.

The figures are not typed: the tests that check a claim record what they measured (the
``ledger`` fixture of ``tests/conftest.py``) and ``pytest --ledger docs/ledger_figures.json``
writes them. Run from the repository root::

    python docs/ledger.py --run     # run the ledger's tests, then write the ledger's page
    python docs/ledger.py           # write the page's table from docs/ledger_figures.json
    python docs/ledger.py --check   # after the default and the slow pass: every claim measured

Each whole test run (the default pass, ``pytest -m slow``) leaves the figures it measured in
``.pytest_cache/wetclutch-ledger/``; ``--check`` (CI runs it after both passes) fails, naming
the claim, when a claim was measured by neither: its test was skipped, failed (a failing
test's figure is never recorded), or did not record.

The table lives in the documentation's evidence page (``docs/evidence.md``, between the
``ledger`` markers); a test checks that it is this script's rendering of the committed figures,
and a whole test run checks that the figures it re-measures are the committed ones.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
FIGURES = HERE / "ledger_figures.json"
PAGE = HERE / "evidence.md"
START, END = "<!-- ledger:start -->", "<!-- ledger:end -->"

# What a claim rests on, strongest first. "own generator" data are consistency checks: the
# model under test, or a richer model of ours, made them.
EVIDENCE = {
    "analytic": "an analytic solution, a limit or a discrete conservation law",
    "peer": "a peer library computing the same thing",
    "thesis": "a number of Marklund (2008) our choices had no hand in",
    "thesis, not independent": "a number of Marklund (2008) a preset was chosen to reproduce",
    "thesis, friction ours": "a number of Marklund (2008), simulated with our generator's "
                             "friction truth",
    "richer world": "data of our generator made by a richer model than the one under test "
                    "(the sector model with rig features; consistency, not validation)",
    "own generator": "data of our generator made by the model under test (consistency)",
    "prediction": "what the model predicts where no measurement exists, checked only against "
                  "what must hold (symmetry, monotonicity)",
    "full model": "the full model a reduced model stands for (the reduction's error, not a "
                  "validation of either)",
    "same algorithm": "the same algorithm run another way (the FMU's C code in FMPy against the "
                      "Python package)",
    "same computation": "the same computation with its inputs moved by round-off and another "
                        "BLAS thread count (reproducibility, not validation)",
}

# (claim id, the claim as the docs make it, evidence)
CLAIMS = [
    ("thesis_a_case1_torque_10kN_rig", "Case 1, 10.3 kN, Table A.2 friction, `rig`: mean "
     "torque 'about 45 Nm' (paper A)", "thesis"),
    ("thesis_a_case1_torque_25kN_rig", "Case 1, 25.3 kN, Table A.2 friction, `rig`: torque "
     "'over 110 Nm'", "thesis"),
    ("thesis_a_case1_torque_10kN_paper_a", "the same at 10.3 kN with `paper_a`", "thesis"),
    ("thesis_a_case1_torque_25kN_paper_a", "the same at 25.3 kN with `paper_a`", "thesis"),
    ("thesis_a_case1_tmax_10kN_rig", "Case 1, 10.3 kN, `rig`: 'about 90 degC in the warmest "
     "parts' (the interface, not the thermocouple)", "thesis, not independent"),
    ("thesis_a_case1_temperature_25kN_rig", "Case 1, 25.3 kN, `rig`: the thermocouple "
     "'almost 110 degC'", "thesis, not independent"),
    ("thesis_a_case1_tmax_10kN_paper_a", "Case 1, 10.3 kN, `paper_a`: warmest parts about "
     "90 degC", "thesis"),
    ("thesis_a_case1_temperature_25kN_paper_a", "Case 1, 25.3 kN, `paper_a`: almost 110 degC",
     "thesis"),
    ("paper_a_uncooled_160", "`paper_a`, Case 2, 5.7 MPa, no cooling flow: 'over 160 degC'",
     "thesis"),
    ("paper_a_uncooled_torque", "same: torque 'about 10 % lower' than the measured", "thesis"),
    ("paper_e_hydrodynamic_share", "paper E: hydrodynamic torque 'less than 3 %' of the total, "
     "less at the higher load (an upper bound: its 'at most 1.5 Nm' is not a value to meet)",
     "thesis, friction ours"),
    ("paper_e_core_35", "paper E, 20 kN, 4 s: core 'around 35 degC' while the contact is "
     "'above 41 degC' (no start stated: the core at the start from which ours passes 41)",
     "thesis, friction ours"),
    ("paper_e_contact_41", "paper E, 20 kN, 4 s: contact 'above 41 degC' (unsupported as a "
     "check: paper E states no start temperature)", "thesis, friction ours"),
    ("rig_lsc_temperature_25kN", "`rig` with the `lsc_fluid` truth, Case 1, 25.3 kN: "
     "'almost 110 degC'", "thesis, not independent"),
    ("rt_fig_6_4", "the generated bronze_normal topography: Rt as Fig. 6.4's 308 um",
     "own generator"),
    ("energy_bdf2", "energy: generated = stored + oil + boundary, BDF2's discrete balance",
     "analytic"),
    ("energy_raw", "energy: the raw balance's residual at the default step (Case 1)",
     "analytic"),
    ("time_order", "BDF2 converges at second order in the time step (Case 2)", "analytic"),
    ("slab_fourier", "conduction in a slab under a constant flux = the Fourier series",
     "analytic"),
    ("radial_conduction", "steady radial conduction = the logarithmic profile", "analytic"),
    ("sector_is_axisym", "the sector model without grooves = the axisymmetric model",
     "analytic"),
    ("contact_hertz", "contact: Hertz radius by DC-FFT", "analytic"),
    ("contact_westergaard", "contact: Westergaard's wavy surface, partial contact", "analytic"),
    ("contact_kappa", "contact area at small loads: kappa between Persson's 1.60 and "
     "Bush-Gibson-Thomas' 2.51", "analytic"),
    ("contact_peer", "contact area = ContactMechanics'", "peer"),
    ("roughness_peer", "areal roughness parameters = surfalize's", "peer"),
    ("flow_factors_smooth", "flow factors of a smooth gap = h^3 I", "analytic"),
    ("wedge_slider", "Reynolds: a wide wedge converges to the slider solution", "analytic"),
    ("friction_rmse", "Eq. 7.1 fit: rmse = the generator's noise within 3 %", "own generator"),
    ("friction_recovery", "Eq. 7.1 fit: every coefficient within 3 standard errors",
     "own generator"),
    ("permeability_recovery", "Darcy K recovered from the balance logs", "own generator"),
    ("cooling_flow_e", "A.12 fit: the cooling-flow constant e recovered", "own generator"),
    ("cooling_flow_tau", "A.12 fit: the thermocouple lag recovered", "own generator"),
    ("cooling_flow_rmse", "A.12 fit: the residual is the sensor's noise", "own generator"),
    ("report_gap", "report: `rig` (axisymmetric) against a pair's six shipped traces",
     "richer world"),
    ("gap_hidden", "gap workflow: a hidden library effect is named and closed to the noise",
     "own generator"),
    ("gap_discovery", "gap workflow: physics outside the library is named by channel and "
     "driver, and closed to the noise", "own generator"),
    ("gap_band", "gap workflow: nominal 95 % predictive bands on held-out traces",
     "own generator"),
    ("engagement_squeeze", "engagement: a rigid smooth annulus squeezes as the closed form "
     "1/h^2 = 1/h0^2 + 4 F t / (3 pi eta K_g)", "analytic"),
    ("engagement_darcy", "engagement: a permeable lining squeezes as the quadrature of "
     "F = 3 pi eta (-dh/dt) K_g / (2 (h^3 + 12 K d))", "analytic"),
    ("engagement_energy", "engagement: kinetic energy lost = friction + viscous heat",
     "analytic"),
    ("engagement_steady", "engagement at constant slip and force = the axisymmetric model with "
     "hydrodynamic_torque on the same flow factors", "analytic"),
    ("drag_full_film", "drag: a smooth full gap drags T = pi eta omega (r_o^4 - r_i^4) / (2 h), "
     "linear in speed", "analytic"),
    ("drag_demand", "drag: the film's flow demand solves the radial momentum balance "
     "(flux coefficient 0.3 rho omega^2 r) and returns the film's edge to its pressure",
     "analytic"),
    ("drag_recovery", "drag: calibrate drag recovers the factors of the model-form drag curves "
     "(c_q = 1.6, f_a = 0.12)", "own generator"),
    ("drag_smooth_residual", "drag: calibrate drag on curves with a smoother breakup than the "
     "model's leaves a residual well above the noise (the figure stated above)", "own generator"),
    ("pack_symmetric", "pack: N interfaces between half-thickness end members with the single "
     "model's outer faces (`paper_a`: insulated) are N copies of the single-interface model",
     "analytic"),
    ("pack_spline", "pack: spline friction lowers the torque as the plate-by-plate force "
     "recursion predicts (constant friction)", "analytic"),
    ("pack_energy", "pack: the energy account of a 6-interface pack closes (BDF2's discrete "
     "account to 1e-9; the raw balance below)", "analytic"),
    ("pack_middle", "pack: the middle interfaces of the rig's discs as a 6-interface pack run "
     "hottest", "prediction"),
    ("rom_rig", "reduced model of `rig`: held-out Cases 1 and 2 against the full model",
     "full model"),
    ("rom_paper_a", "reduced model of `paper_a`: held-out Cases 1 and 2 against the full model",
     "full model"),
    ("rom_sector_paper_e", "reduced model of the grooved sector (`paper_e`, default grid): "
     "held-out Cases 1 and 2 against the full sector model", "full model"),
    ("rom_sector_rig", "reduced model of the grooved sector (`rig`: the sump, the grooves' "
     "oil; default grid): held-out Cases 1 and 2 against the full sector model", "full model"),
    ("rom_sector_groove_flow", "reduced sector model: the grooves' flow (Eq. E.12) as a "
     "bilinear term, up to 300 rpm, against the flow frozen at its reference", "full model"),
    ("rom_film_dropped", "reduced model of `rig` against the full model with the film it "
     "drops (`--flow-factors`, Case 2 held out)", "full model"),
    ("rom_inverse", "the full model driven by the reduced model's inverted force follows the "
     "target torque", "full model"),
    ("rom_fmu", "the FMU in FMPy equals the reduced model", "same algorithm"),
    ("demo_validation", "`rig` (axisymmetric) against the shipped Case 1, 10.3 kN trace",
     "richer world"),
    ("demo_sector", "the sector model against the shipped paper E 20 kN trace (the model that "
     "made it, with the rig's sensors)", "own generator"),
    ("demo_gap", "gap workflow (`paper_a`) on the six shipped bronze_normal/lsc_fluid traces",
     "richer world"),
    ("demo_gap_round_off", "gap workflow: the demo's conclusions do not rest on round-off "
     "(its traces moved by 1e-12, the BLAS on one thread instead of two)", "same computation"),
]

# The constants that were chosen, and what for (the ledger says so beside the claims).
CHOSEN = [
    ("`rig` preset", "Table A.1 materials at full disc thickness, paper E's alpha_z = 2500 and "
     "alpha_r = 2000 W/m2K, the sump, the A.12 flow at its defaults", "so that one pair of "
     "discs reproduces paper A's Case 1 temperatures: the `rig` temperatures are not "
     "independent of Case 1"),
    ("A.12 defaults", "a = 0.05, b = 0.3, c = 5e-4, d = 1, e = 0 (7-28 % of Q_tot)",
     "an interface share of the pumped oil the rig can have; not fitted to a trace"),
    ("`lsc_fluid` truth (generator)", "Eq. 7.1 coefficients in datasets/README.md",
     "mu = 0.091 at 0.25 m/s and 70 degC (Table A.2) and 45 N m at 10.3 kN: a torque with "
     "this friction is not a check of paper A; the Table A.2 rows above are"),
    ("rig-world sensors (generator)", "junction {junction_diameter:.1e} x {junction_depth:.1e} m, "
     "contact tau {contact_tau:.2f} s, {ripple:.1%} ripple, drift {torque_drift_rate} N m/s, "
     "16-bit ADCs, {dropouts} dropouts a trace", "stated rig hardware, none fitted to a result "
     "(datasets/README.md)"),
    ("start temperatures", "Case 1 at 10.3 kN from 77 degC (paper A); the others 75-85 degC",
     "paper A gives 77 degC and '75 to 110 degC' for the rest"),
    ("the thesis' words as limits", "'about X': 10 % (torque), 5 K (temperature); 'almost X': at "
     "most that below X; 'over X': above X", "one convention for every quoted number, fixed "
     "before the comparison (workflows/_thesis.py)"),
    ("the statistic of each quoted torque", "'about 45 Nm': the run's mean; 'over 110 Nm': its "
     "maximum", "the words: a level during the run, and a value the torque exceeds"),
    ("paper E's start", "30 degC (Table E.1's test, 10 and 20 kN)", "paper E states no start "
     "(its oil properties are given at 40 degC, a reference); chosen below Fig. E.6's core of "
     "'around 35 degC': the 35 and 41 degC are compared at the start from which ours passes 41"),
    ("section A.4's start", "the lowest start in 75-110 degC at which `paper_a` passes 160 "
     "degC; 'over 160' checked from 110 degC", "the thesis states no start temperature"),
]


def _rig_world() -> dict:
    """The generator's rig-world constants (``datasets/generate.py`` ``RIG_WORLD``; loaded by
    its path: ``docs/generate.py`` takes the name ``generate`` here)."""
    spec = importlib.util.spec_from_file_location("datasets_generate",
                                                  ROOT / "datasets" / "generate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.RIG_WORLD


def _cell(text: str) -> str:
    """A table cell: a ``|`` in a figure (``|z|``) escaped, so it does not split the cell."""
    return text.replace("|", "\\|")


def _row(claim: str, text: str, evidence: str, figure: dict | None) -> str:
    if figure is None:
        return f"| {text} | {evidence} | (not measured: run `python docs/ledger.py --run`) | |"
    test = figure["test"].replace("::", " :: ")
    return f"| {_cell(text)} | {evidence} | {_cell(figure['text'])} | `{test}` |"


def render(figures: dict) -> str:
    """The ledger as Markdown: the claims table, the evidence classes, the chosen constants.

    Parameters
    ----------
    figures : dict
        Claim id -> ``{"text", "test", "numbers"}``, as the tests recorded them.

    Returns
    -------
    str
    """
    lines = ["| claim | evidence | measured | test |", "|---|---|---|---|"]
    lines += [_row(c, text, ev, figures.get(c)) for c, text, ev in CLAIMS]
    lines += ["", "Evidence: " + "; ".join(f"*{k}*: {v}" for k, v in EVIDENCE.items()) + ".",
              "", "Constants that were chosen:", "", "| what | value | chosen for |",
              "|---|---|---|"]
    world = _rig_world()
    lines += [f"| {a} | {b.format(**world)} | {c} |" for a, b, c in CHOSEN]
    return "\n".join(lines) + "\n"


def page_section(page: str) -> str:
    """The page's ledger section, between its markers.

    Parameters
    ----------
    page : str
        The text of the evidence page.

    Returns
    -------
    str
    """
    return page.split(START, 1)[1].split(END, 1)[0].strip("\n") + "\n"


def tests_of_claims() -> list[str]:
    """The test files that record the ledger's figures (``ledger(...)`` calls).

    Returns
    -------
    list of str
    """
    return sorted(str(p.relative_to(ROOT)) for p in (ROOT / "tests").glob("test_*.py")
                  if "ledger(" in p.read_text() and p.name != "test_ledger.py")


MEASURED = ROOT / ".pytest_cache" / "wetclutch-ledger"


def check(measured: list[Path], claims: list[str] | None = None) -> list[str]:
    """The claims no run measured, one line each, naming the test that should have.

    Parameters
    ----------
    measured : list of pathlib.Path
        The figure files of the runs (``.pytest_cache/wetclutch-ledger/*.json``, or a
        ``pytest --ledger`` file).
    claims : list of str, optional
        The claims to find (default: every claim of the ledger).

    Returns
    -------
    list of str
        Empty when every claim was measured.
    """
    seen: dict = {}
    for path in measured:
        seen.update(json.loads(path.read_text()))
    committed = json.loads(FIGURES.read_text()) if FIGURES.is_file() else {}
    return [f"{c}: not measured (its test {committed.get(c, {}).get('test', '?')} was skipped, "
            f"failed or did not record)"
            for c in (claims if claims is not None else [c for c, _, _ in CLAIMS])
            if c not in seen]


def main(argv: list[str] | None = None) -> int:
    """Run the ledger's tests (``--run``) and write the evidence page's table, or check that
    the test runs measured every claim (``--check``).

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments.

    Returns
    -------
    int
        0; pytest's exit code when the tests fail (the page is then not written); 1 when
        ``--check`` finds a claim no run measured.
    """
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", action="store_true", help="run the ledger's tests first")
    parser.add_argument("--check", nargs="*", type=Path, metavar="FIGURES.json",
                        help="fail naming each claim no run measured (default: the runs' "
                             "files in .pytest_cache/wetclutch-ledger)")
    args = parser.parse_args(argv)
    if args.check is not None:
        files = args.check or sorted(MEASURED.glob("*.json"))
        problems = check(files) if files else ["no test run left its figures in "
                                               f"{MEASURED.relative_to(ROOT)}"]
        for line in problems:
            print(f"ledger: {line}", file=sys.stderr)
        if not problems:
            print(f"ledger: all {len(CLAIMS)} claims measured by "
                  f"{', '.join(f.stem for f in files)}")
        return 1 if problems else 0
    if args.run:
        # the slow cases too (the default run leaves them out): a row the run did not
        # re-measure would be rendered from an old figure
        code = subprocess.call([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                                "-m", "slow or not slow", "--ledger", str(FIGURES),
                                *tests_of_claims()], cwd=ROOT)
        if code != 0:   # a failing run writes no figure and no page
            return code
    figures = json.loads(FIGURES.read_text())
    missing = [c for c, _, _ in CLAIMS if c not in figures]
    head, rest = PAGE.read_text().split(START, 1)
    new = head + START + "\n" + render(figures) + END + rest.split(END, 1)[1]
    tmp = PAGE.with_suffix(".tmp")
    tmp.write_text(new)
    tmp.replace(PAGE)
    print(f"ledger: {len(CLAIMS) - len(missing)} of {len(CLAIMS)} claims measured"
          + (f"; missing {', '.join(missing)}" if missing else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
