"""Rough-surface contact: Westergaard, Hertz, linearity, the plastic cap, a peer solver, CLI."""

import json

import numpy as np
import pytest

from wetclutch.simulate.film._contact import PAPER_E_CONTACT_MODULUS as E_STAR
from wetclutch.simulate.film._contact import solve


def wavy(n=256, length=1e-4, amplitude=1e-6, rows=8):
    dx = length / n
    x = (np.arange(n) + 0.5) * dx
    return np.tile(amplitude * np.cos(2 * np.pi * x / length), (rows, 1)), dx


def self_affine(n=128, size=1e-3, rms=5e-6, hurst=0.8, seed=1):
    rng = np.random.default_rng(seed)
    k = np.fft.fftfreq(n, size / n)
    q = np.hypot(*np.meshgrid(k, k))
    q[0, 0] = 1.0
    amp = q ** -(1 + hurst)
    amp[0, 0] = 0.0
    amp[q > n / (4 * size)] = 0.0
    z = np.real(np.fft.ifft2(np.fft.fft2(rng.normal(size=(n, n))) * amp))
    return z * rms / z.std(), size / n


WESTERGAARD: dict[float, float] = {}


@pytest.mark.parametrize("fraction", [
    pytest.param(0.05, marks=pytest.mark.xfail(
        strict=True, reason="docs: the contact width within a grid cell; ours at 5 % of the "
        "full-contact pressure: 1.25 cells wider than Westergaard's")),
    0.3, 0.7])
def test_wavy_surface_partial_contact_as_westergaard(fraction, ledger):
    """Westergaard's contact width, to a grid cell (docs/physics.md): each of the two edges
    falls somewhere in a cell, so a solution exact at the cell centres has a width within half
    a cell at each edge, one cell in all."""
    z, dx = wavy()
    p_star = np.pi * E_STAR * 1e-6 / 1e-4        # full-contact pressure of the wave
    r = solve(z, dx, dx, fraction * p_star, E_STAR)
    exact = 2 / np.pi * np.arcsin(np.sqrt(fraction))  # 2a/lambda with sin^2(pi a/lambda)
    WESTERGAARD[fraction] = (r.contact_area_fraction - exact) * 256
    ledger("contact_westergaard", "width error " + ", ".join(
        f"{v:+.2f} cells at {100 * k:.0f} %" for k, v in sorted(WESTERGAARD.items()))
        + " of the full-contact pressure (limit 1 cell; 5 %: strict xfail)")
    assert r.contact_area_fraction == pytest.approx(exact, abs=1 / 256)
    assert r.pressure.mean() == pytest.approx(fraction * p_star, rel=1e-9)


def test_wavy_surface_full_contact_pressure_is_exact():
    z, dx = wavy()
    p_star = np.pi * E_STAR * 1e-6 / 1e-4
    r = solve(z, dx, dx, 1.5 * p_star, E_STAR)
    x = (np.arange(256) + 0.5) * dx
    exact = 1.5 * p_star + p_star * np.cos(2 * np.pi * x / 1e-4)
    assert r.contact_area_fraction == 1.0
    np.testing.assert_allclose(r.pressure[0], exact, rtol=1e-6)


def test_hertz_sphere_with_dc_fft(ledger):
    """A non-periodic patch (zero padding): a sphere on a flat, a = (3 W R / 4 E*)^(1/3)."""
    n, size, R = 128, 2e-3, 0.05
    dx = size / n
    x = (np.arange(n) - n / 2 + 0.5) * dx
    X, Y = np.meshgrid(x, x)
    z = -(X**2 + Y**2) / (2 * R)
    W = 10.0
    r = solve(z, dx, dx, W / size**2, E_STAR, periodic=False)
    a = (3 * W * R / (4 * E_STAR)) ** (1 / 3)
    area = r.contact_area_fraction * size**2
    ledger("contact_hertz", f"radius {100 * (np.sqrt(area / np.pi) / a - 1):+.2f} %, peak "
           f"pressure {100 * (r.max_pressure / (3 * W / (2 * np.pi * a**2)) - 1):+.2f} % "
           "(limits 3 %, 5 %)")
    assert np.sqrt(area / np.pi) == pytest.approx(a, rel=0.03)
    assert r.max_pressure == pytest.approx(3 * W / (2 * np.pi * a**2), rel=0.05)


KAPPA_PERSSON = np.sqrt(8 / np.pi)   # 1.60, Persson (2001)
KAPPA_BGT = np.sqrt(2 * np.pi)       # 2.51, Bush, Gibson and Thomas (1975), the small-load limit


def kappa_at_small_loads():
    """Below a few per cent of contact the area grows in proportion to the load, A / A0 =
    kappa p / (E* h'_rms) (Persson; Hyun et al.): kappa at three loads, 0.7 to 2.9 % of the
    area, with h'_rms the rms slope of the band-limited surface (from its spectrum)."""
    z, dx = self_affine(n=256)
    k = 2 * np.pi * np.fft.fftfreq(z.shape[0], dx)
    spectrum = np.fft.fft2(z)
    slope = np.sqrt(sum(np.mean(np.real(np.fft.ifft2(1j * kk * spectrum)) ** 2)
                        for kk in np.meshgrid(k, k)))
    loads = np.array([2e6, 4e6, 8e6])
    areas = np.array([solve(z, dx, dx, p, E_STAR).contact_area_fraction for p in loads])
    return areas * E_STAR * slope / loads


def test_contact_area_proportional_to_load_at_small_loads():
    """kappa above Persson's sqrt(8 / pi), the lower of the two theories' constants."""
    assert np.all(kappa_at_small_loads() > KAPPA_PERSSON)


@pytest.mark.xfail(strict=True, reason="theory: kappa between sqrt(8/pi) = 1.60 (Persson) and "
                   "sqrt(2 pi) = 2.51 (BGT); ours 2.60, 2.52, 2.49 at 0.76, 1.5, 2.9 % contact "
                   "(2.45, 2.37, 2.35 with a central-difference slope)")
def test_contact_area_constant_within_the_theories_bounds(ledger):
    """kappa below BGT's sqrt(2 pi) as well (numerical studies find about 2 at fine
    resolution; counting the cells in contact likely over-estimates the area of spots near
    the cell size, and this patch's shortest wavelength is four cells)."""
    kappa = kappa_at_small_loads()
    ledger("contact_kappa", "kappa " + ", ".join(f"{k:.2f}" for k in kappa) + " (limits 1.60 "
           "to 2.51: **misses** above, strict xfail)")
    assert np.all(kappa < KAPPA_BGT)


def test_plastic_cap_and_load_balance():
    z, dx = self_affine()
    r = solve(z, dx, dx, 4e6, E_STAR, hardness=2e8)
    assert r.max_pressure <= 2e8 * (1 + 1e-12)
    assert r.plastic_area_fraction > 0
    assert r.pressure.mean() == pytest.approx(4e6, rel=1e-9)
    elastic = solve(z, dx, dx, 4e6, E_STAR)
    assert r.contact_area_fraction > elastic.contact_area_fraction  # flattened peaks spread


PEER: dict[str, float] = {}


@pytest.mark.parametrize("hardness", [None, 2e8])
def test_agrees_with_contactmechanics(hardness, ledger):
    cm = pytest.importorskip("ContactMechanics", reason="peer solver: pip install "
                             "ContactMechanics")
    from ContactMechanics.Optimization import constrained_conjugate_gradients
    from SurfaceTopography import Topography

    z, dx = self_affine(n=256)
    size = dx * 256
    ours = solve(z, dx, dx, 4e6, E_STAR, hardness=hardness, tol=1e-10)
    substrate = cm.PeriodicFFTElasticHalfSpace((256, 256), E_STAR, physical_sizes=(size, size))
    res = constrained_conjugate_gradients(
        substrate, Topography(z.T.copy(), (size, size)), external_force=4e6 * size**2,
        hardness=None if hardness is None else hardness * dx**2, pentol=5e-18)
    theirs = float((res.jac > 0).mean())
    assert ours.contact_area_fraction == pytest.approx(theirs, rel=0.01)
    PEER["elastic" if hardness is None else "plastic"] = ours.contact_area_fraction / theirs - 1
    if len(PEER) == 2:   # the row once both cases have passed
        ledger("contact_peer", "area " + ", ".join(f"{k} {100 * v:+.3f} %" for k, v in
                                                   sorted(PEER.items())) + " (limit 1 %)")


def test_contact_cli_on_a_stored_topography(tmp_path, cli, data):
    store = tmp_path / "s"
    code, out, err = cli("ingest", "topography", data / "topography.opd", "--store", store,
                         "--material", "m", "--fluid", "none")
    assert code == 0, err
    code, out, _ = cli("catalog", "--store", store, "--json")
    path = json.loads(out)[0]["path"]
    code, out, err = cli("contact", path, "--pressure", "4MPa,8e6", "--modulus", "5GPa",
                         "--poisson", "0.3", "--hardness", "300MPa", "--json",
                         tmp_path / "c.json", "--out", tmp_path / "c.nc")
    assert code == 0, err
    result = json.loads((tmp_path / "c.json").read_text())
    for key in ("contact_area_fraction", "mean_separation", "max_pressure", "iterations"):
        assert key in result
    assert 0 < result["contact_area_fraction"] <= 1
    assert result["by_pressure"][1]["contact_area_fraction"] >= result["contact_area_fraction"]
    code, _, err = cli("contact", path, "--pressure", "4e8", "--modulus", "5e9", "--hardness",
                       "3e8", "--json", tmp_path / "x.json")
    assert code == 2 and "--pressure 4e+08 is above the plausible 10000..1e+08 Pa" in err
    code, _, err = cli("contact", path, "--pressure", "4e8", "--modulus", "5e9", "--hardness",
                       "3e8", "--json", tmp_path / "x.json", "--no-range-check")
    assert code == 2 and "below the hardness (--pressure, --hardness)" in err
    assert not (tmp_path / "x.json").exists()
