"""Eq. A.12 calibration on traces made by the same model with a known cooling flow."""

import numpy as np
import pytest

import generate
from calibration.cooling_flow import fit_cooling_flow
from simulate.config import preset
from simulate.duty import case1, case2


def truth_mu(v, T, p):
    return generate.friction_truth(v, T, p, "lsc_fluid", "bronze_normal")


def trace(rng, duty, e_true):
    effects = {**preset("rig").effects,
               "interface_cooling_flow": {"e": e_true}}
    return generate.rig_dataset(generate.rig_readings(rng, duty, "bronze_normal", "lsc_fluid",
                                               effects=effects))


def test_cooling_flow_constant_recovered_and_judged_identifiable():
    rng = np.random.default_rng(3)
    e_true = 0.4  # Q_oil / Q_tot raised by 40 %: a strongly cooled interface
    traces = [trace(rng, case1(25300, 77), e_true), trace(rng, case2(15000, 80), e_true)]
    fit = fit_cooling_flow(preset("rig"), traces, truth_mu, params=("e",), max_nfev=40)
    assert fit["value"]["e"] == pytest.approx(e_true, abs=0.05)
    assert fit["tau"] == pytest.approx(generate.RIG["thermocouple_lag"], abs=0.15)
    assert fit["rmse_after"] < fit["rmse_before"]
    assert fit["rmse_after"] == pytest.approx(generate.RIG["temperature_noise"], rel=0.5)
    assert fit["identifiable"] == ["e"]


def test_constants_the_traces_cannot_see_are_reported():
    rng = np.random.default_rng(4)
    traces = [trace(rng, case1(10300, 77), 0.0)]
    # d only acts through c T^d with c small: the traces cannot fix it
    fit = fit_cooling_flow(preset("rig"), traces, truth_mu, params=("a", "d"), max_nfev=30)
    names = dict(fit["not_identifiable"])
    assert "d" in names and "below 3x the scatter" in names["d"]
