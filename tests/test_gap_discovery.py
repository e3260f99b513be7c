"""The gap workflow on physics its library does not have, on null data, and its bands.

Traces come from the axisymmetric rig model with one of datasets/hidden.py's out-of-library
effects hidden (a consistency check on data of our own generator, not a validation): the
workflow is given the built-in library as candidates and must name the right *channel* (and
driver) with its generic discrepancy terms. The floor is the gap formula applied to the
generator's known noise.
"""

import json
import re
import tomllib

import hidden
import numpy as np
import pytest
from scipy.stats import binom

import generate
from wetclutch.simulate._clutch import preset
from wetclutch.simulate._duty import case1, case2, for_trace
from wetclutch.simulate.thermal._axisym import simulate_axisym as simulate
from wetclutch.simulate.thermal.effects import _registry as registry
from wetclutch.simulate.thermal.effects._registry import BUILTIN
from wetclutch.workflows.gap._close import close, prepare
from wetclutch.workflows.gap._emit import emit_all
from wetclutch.workflows.gap._model import _effective_n
from wetclutch.workflows.gap._predict import effects_of, predictive_band

from .conftest import install

# the scenarios' fixture alone takes about 4 minutes: CI runs these in its second pass (-m slow)
pytestmark = pytest.mark.slow

LIBRARY = [e.name for e in BUILTIN]
RIG = preset("rig").effects
BASELINE = {**RIG, "thermocouple_lag": {"tau": generate.RIG["thermocouple_lag"]}}
# sizes fixed before the run to put each at 5-10x the floor on the trace set (checked below);
# the thermocouple's depth is hidden at a quarter of the rig's noise: at the rig's own noise
# even the whole separator (1.4 of its 1.5 mm) is within 2x the floor
SIZES = {"friction_drift": (0.3, 1.0), "coning": (1.6, 1.0), "oil_cooling": (4000.0, 1.0),
         "windage": (5000.0, 1.0), "deep_thermocouple": (1.4e-3, 0.25)}
HELD_OUT = (case1(15000, 80), case2(10300, 80))


def mu(v, T, p):
    return generate.friction_truth(v, T, p, "lsc_fluid", "bronze_normal")


def generator_floor(traces, noise: float) -> float:
    """The gap formula applied to the generator's own noise (not the workflow's estimate)."""
    sT = np.hypot(generate.RIG["temperature_noise"],
                  generate.RIG["temperature_resolution"] / np.sqrt(12))
    g2 = [((noise * generate.RIG["torque_noise"] / tr.ptp_torque) ** 2
           + (noise * sT / tr.ptp_temperature) ** 2) / 2 for tr in prepare(traces)]
    return float(np.sqrt(np.mean(g2)))


def run(traces):
    return close(preset("rig"), traces, mu, baseline=BASELINE, candidates=LIBRARY,
                         progress=lambda _: None)


@pytest.fixture(scope="module")
def scenarios():
    out = {}
    for name, (size, noise) in SIZES.items():
        traces = hidden.traces(name, size, 0, RIG, noise=noise)
        out[name] = (run(traces), generator_floor(traces, noise), noise)
    return out


@pytest.fixture(scope="module")
def null_reports():
    return [(run(hidden.traces(None, 0.0, seed, RIG)), seed) for seed in range(3)]


def drivers_of(entry: dict) -> set[str]:
    return set(re.split(r"[|+]", entry["driver"]))


def test_out_of_library_effects_are_named_by_channel_and_closed(scenarios, ledger):
    """The first thing added is a term of the right channel with the right driver among its
    drivers, or a term that names the right channel as the one it cannot be told from (an
    honest ambiguity: ``ambiguous_channel``)."""
    right = honest = 0
    lines = []
    for name, (report, floor, _) in scenarios.items():
        size = np.sqrt(max(report["gap_initial"] ** 2 - floor**2, 0.0)) / floor
        assert size >= 5, f"{name}: hidden at {size:.1f}x the floor, not the 5x asked"
        first = report["discovered"][0] if report["discovered"] else None
        named = not report["added"] and first is not None \
            and hidden.DRIVER[name] in drivers_of(first)
        exact = named and first["channel"] == hidden.CHANNEL[name]
        ambiguous = named and first.get("ambiguous_channel") == hidden.CHANNEL[name]
        right += exact
        honest += exact or ambiguous
        assert report["gap_final"] <= 1.5 * floor, (name, report["gap_final"] / floor)
        lines.append(f"{name} {size:.1f}x: " + (f"added {', '.join(report['added'])}, "
                                                if report["added"] else "")
                     + f"{first['channel'] if first else 'nothing'} ~ "
                     f"{first['driver'] if first else '-'}"
                     + (f" (or {first['ambiguous_channel']})"
                        if first and first.get("ambiguous_channel") else "")
                     + f", gap {report['gap_final'] / floor:.2f}x"
                     + ("" if exact or ambiguous else " (wrong)"))
    ledger("gap_discovery", f"right channel and driver first in {right} of {len(scenarios)}, "
           f"{honest} with the honest ambiguities: " + "; ".join(lines), right=right,
           honest=honest)
    assert honest >= 4, "\n".join(lines)


def test_a_discovered_term_is_described_in_words_and_numbers(scenarios):
    from wetclutch.simulate.thermal.effects._discrepancy import term

    entry = scenarios["friction_drift"][0]["discovered"][0]
    assert entry["description"].startswith("a friction term")
    assert "sliding distance" in entry["description"] and "gap " in entry["description"]
    assert entry["gap_after"] < entry["gap_before"]
    # the term has the drift's shape: over the traces' sliding distances it follows the hidden
    # multiplier to within a third of the drop the drift makes
    values = entry["parameters"]
    s = np.linspace(0, values["sliding_distance_scale"], 50)
    found = 1 + term(s / values["sliding_distance_scale"], values.get("sliding_distance_1", 0.0),
                     values.get("sliding_distance_2", 0.0))
    truth = 1 - SIZES["friction_drift"][0] * (1 - np.exp(-s / hidden.S_DRIFT))
    assert np.sqrt(np.mean((found - truth) ** 2)) < (1 - truth[-1]) / 3


def test_null_data_nothing_added_or_discovered(null_reports):
    for report, seed in null_reports:
        assert report["added"] == [] and report["discovered"] == [], seed
        assert not report["unexplained"], seed


def _coverage(report, traces) -> tuple[int, int, list]:
    """Samples inside the bands, samples, and each trace's inside (1) or outside (0) series
    of its torque and thermocouple (as ``_effective_n`` takes a trace's residuals)."""
    inside, total, parts = 0, 0, []
    for ds in traces:
        tr = prepare([ds])[0]
        cfg = for_trace(preset("rig"), ds).with_effects(effects_of(report))
        edges = predictive_band(cfg, tr.duty, mu, report, samples=8)
        t = simulate(cfg, tr.duty, mu).time
        held = []
        for q, measured in (("torque", tr.torque), ("temperature", tr.temperature)):
            lo = np.interp(tr.time, t, edges[f"{q}_band_low"])
            hi = np.interp(tr.time, t, edges[f"{q}_band_high"])
            hit = (measured >= lo) & (measured <= hi)
            inside += int(np.sum(hit))
            total += measured.size
            held.append(hit.astype(float))
        parts.append((*held, None))
    return inside, total, parts


def test_bands_cover_held_out_traces(scenarios, null_reports, ledger):
    """Nominal 95 % bands, on traces of other duties and seeds than the fit's."""
    counts, parts = np.zeros(2, int), []
    for name, (report, _, noise) in scenarios.items():
        size = SIZES[name][0]
        *count, held = _coverage(report, hidden.traces(name, size, 100, RIG,
                                                       duty_set=HELD_OUT, noise=noise))
        counts, parts = counts + count, parts + held
    for report, seed in null_reports:
        *count, held = _coverage(report, hidden.traces(None, 0.0, 100 + seed, RIG,
                                                       duty_set=HELD_OUT))
        counts, parts = counts + count, parts + held
    coverage = counts[0] / counts[1]
    # Below: what bands of a true 95 % may hold by chance, the binomial's 1 % quantile. The
    # samples are not independent (a trace leaves its band for stretches): the count is the
    # effective one, by the workflow's own rule (n (1 - rho) / (1 + rho), rho the lag-1
    # autocorrelation, here of the inside/outside series). Above: 98 %, a band not much wider
    # than nominal; no interval bounds it, as the split-conformal k promises at least the
    # nominal coverage on traces like the fit's, none on other duties.
    n_eff, rho = _effective_n(parts)
    n = max(int(n_eff), 1)
    low = float(binom.ppf(0.01, n, 0.95)) / n
    ledger("gap_band", f"nominal 95 % bands hold {100 * coverage:.1f} % of {counts[1]} "
           f"held-out samples (5 hidden effects and 3 null seeds, 2 duties each; limits "
           f"{100 * low:.1f} %, the binomial's 1 % quantile at 95 % on {n} effective samples "
           f"(lag-1 autocorrelation {rho:.2f}), and 98 %)", coverage=coverage)
    assert low <= coverage <= 0.98


def test_emitted_package_reproduces_the_term(scenarios, site, tmp_path):
    report = scenarios["friction_drift"][0]
    where, rescan = site
    package = tmp_path / "pkg"
    emit_all(report["discovered"], package, {k: report.get(k) for k in
                                              ("model", "preset", "friction_sha256", "traces")})
    project = tomllib.loads((package / "pyproject.toml").read_text())["project"]
    module = next(package.glob("wetclutch_discovered_*.py"))
    (where / module.name).write_text(module.read_text())
    install(where, project["name"], project["entry-points"]["wetclutch.effects"], {})
    rescan()
    assert "discovered_friction" in registry.EFFECTS
    duty = case2(20000, 80)
    fitted = effects_of(report)
    plugin = {k: v for k, v in fitted.items() if not k.startswith("discrepancy_")}
    plugin["discovered_friction"] = {}   # its defaults are the fitted values
    a = simulate(preset("rig").with_effects(fitted), duty, mu)
    b = simulate(preset("rig").with_effects(plugin), duty, mu)
    for q in ("torque", "temperature", "friction_mean"):
        assert np.max(np.abs(a.series[q] - b.series[q])) <= 1e-9 * np.max(np.abs(a.series[q]))
    # and the term is really in it: without it the torque differs by the drift
    c = simulate(preset("rig").with_effects(BASELINE), duty, mu)
    assert np.max(np.abs(a.series["torque"] - c.series["torque"])) > 0.01 * np.ptp(
        c.series["torque"])


def test_report_json_carries_what_a_later_step_needs(scenarios):
    report = scenarios["coning"][0]
    for key in ("model", "preset", "friction_sha256", "parameters", "covariance", "discovered",
                "band_coverage", "effects", "band"):
        assert key in report
    names = report["covariance"]["names"]
    matrix = np.array(report["covariance"]["matrix"])
    # a covariance: positive semi-definite, the nuisances of every trace in it with the physics
    assert np.linalg.eigvalsh(matrix).min() >= -1e-12 * np.abs(matrix).max()
    assert {n.split(".")[1] for n in names if n.startswith("nuisance.")} == set(
        report["traces"])
    physical = [i for i, n in enumerate(names) if not n.startswith("nuisance.")]
    assert physical and set(report["parameters"]) == {names[i] for i in physical}
    json.dumps({k: v for k, v in report.items() if not k.startswith("_")})


def test_only_the_identified_combinations_of_a12_are_fitted():
    """A.12's five coefficients on four traces: the SVD of the sensitivity keeps the
    combinations the traces pin to a quarter of their bound range and reports the others;
    the fit over the kept ones still closes the gap to the noise."""
    from wetclutch.workflows.gap._close import Model, fit_effects, gap_of

    base = {k: v for k, v in BASELINE.items() if k != "interface_cooling_flow"}
    truth = {**RIG, "interface_cooling_flow": {**RIG["interface_cooling_flow"], "e": 0.5}}
    traces = prepare(hidden.traces(None, 0.0, 0, truth,
                                   duty_set=hidden.duties()[:4]))
    floor = generator_floor([t.dataset for t in traces], 1.0)
    model = Model(preset("rig"), base, mu)
    fitted, fit = fit_effects(model, ["interface_cooling_flow"], traces, fitted={
        "interface_cooling_flow": ("a", "b", "c", "d", "e")})
    # some combinations are kept and some reported, each as a unit direction of all five
    assert 1 <= len(fit.not_identifiable) <= 4
    for lost in fit.not_identifiable:
        assert np.linalg.norm(list(lost["combination"].values())) == pytest.approx(1.0)
    assert gap_of(fitted, traces)[0] <= 2 * floor


# h_c of the contact hidden by the generator's own two-temperature model (datasets/hidden.py,
# not the library effect's code), and the effect's upper bound, where the surfaces are one
# temperature to the noise. At the rig's noise even the effect's lower bound (1 kW/m2K) is
# under 5x the floor on this duty set (3.4x at 1.2 kW/m2K), so the contact is hidden at half
# the rig's noise, as the deep thermocouple is at a quarter of it
CONTACT = (1.2e3, 0.5)
UPPER = next(p.upper for p in registry.get("interface_contact_conductance").params
             if p.name == "h_c")


@pytest.fixture(scope="module")
def contact_reports():
    out = {}
    for name, (h_c, noise) in (("hidden", CONTACT), ("upper", (UPPER, 1.0))):
        traces = hidden.traces("contact_conductance", h_c, 0, RIG, noise=noise)
        out[name] = (run(traces), generator_floor(traces, noise))
    return out


def test_a_contact_conductance_the_generator_hides_is_named_first_and_closed(contact_reports):
    report, floor = contact_reports["hidden"]
    size = np.sqrt(max(report["gap_initial"] ** 2 - floor**2, 0.0)) / floor
    assert size >= 5, f"hidden at {size:.1f}x the floor, not the 5x asked"
    first_term = report["discovered"][0]["channel"] if report["discovered"] else None
    # the library's effect, or the channel that carries its physics when nothing is added
    assert report["added"][:1] == ["interface_contact_conductance"] or (
        not report["added"] and first_term == "heat_split"), (report["added"], first_term)
    assert report["gap_final"] <= 2 * floor, report["gap_final"] / floor


def test_a_contact_at_the_upper_bound_adds_nothing(contact_reports):
    report, _ = contact_reports["upper"]
    assert report["added"] == [] and report["discovered"] == []
    assert not report["unexplained"]
