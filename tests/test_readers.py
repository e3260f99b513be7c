import json

import numpy as np
import pytest
import xarray as xr

from wetclutch import wcdata
from wetclutch.wcdata import InputError
from wetclutch.wcdata.readers import formats, register
from wetclutch.wcdata.readers._delimited import detect_runs

EXAMPLES = [
    ("pin_on_disc", "pod_runs.csv"),
    ("pin_on_disc", "pod_te67_export.txt"),
    ("permeability", "permeability_log.tsv"),
    ("rig_trace", "rig_trace.csv"),
    ("compression", "compression.csv"),
    ("topography", "topography_matrix.asc"),
    ("topography", "topography.xyz"),
    ("topography", "topography.opd"),
    ("topography", "topography.x3p"),
]


@pytest.mark.parametrize("kind, name", EXAMPLES)
def test_every_example_validates_and_records_provenance(data, kind, name):
    ds = wcdata.read(kind, data / name)
    assert ds.attrs["kind"] == kind
    assert ds.attrs["Conventions"] == "CF-1.10"
    assert len(ds.attrs["source_sha256"]) == 64
    assert ds.attrs["source_file"].endswith(name)
    assert name in ds.attrs["history"]


@pytest.mark.parametrize("kind, name", EXAMPLES)
def test_netcdf_round_trip(tmp_path, data, kind, name):
    ds = wcdata.read(kind, data / name)
    ds.to_netcdf(tmp_path / "x.nc")
    back = wcdata.read(kind, tmp_path / "x.nc")
    xr.testing.assert_identical(back.drop_attrs(), ds.drop_attrs())
    assert ds.attrs["history"] in back.attrs["history"]


def test_rpm_converted_with_track_radius(data):
    ds = wcdata.read("pin_on_disc", data / "pod_runs.csv")
    # row 2 of run 1: 89.6 rpm at 15 mm
    assert ds["sliding_speed"].values[1] == pytest.approx(89.6 * 2 * np.pi / 60 * 0.015)
    assert ds.attrs["track_radius"] == pytest.approx(0.015)
    assert ds.attrs["pin_diameter"] == pytest.approx(0.003)
    area = np.pi * 0.003**2 / 4
    assert ds["nominal_pressure"].values[0] == pytest.approx(56.5 / area)
    assert ds["friction_coefficient"].values[1] == pytest.approx(
        ds["friction_force"].values[1] / 56.5)
    assert json.loads(ds.attrs["source_metadata"])["operator"] == "JM"


def test_decimal_comma_semicolon_units_row_and_run_detection(data):
    ds = wcdata.read("pin_on_disc", data / "pod_te67_export.txt")
    assert np.unique(ds["run"].values).tolist() == [1, 2, 3]
    assert ds["normal_load"].values[0] == pytest.approx(37.7)
    assert ds.attrs["pin_diameter"] == pytest.approx(3.0e-3)   # "Pin diameter [mm]: 3,0"
    assert ds.attrs["edge"] == "sealed"
    assert ds.attrs["material"] == "bronze_low"
    assert "Cycle counter" in ds  # an unknown column is kept, not dropped
    assert ds["Cycle counter"].attrs["units"] == "1"


def test_detect_runs_splits_in_the_standstill():
    t = np.arange(30.0)
    v = np.r_[0, 1, 2, 1, 0, 0, 0, 0, 1, 2, 1, 0, 0, np.zeros(17)]
    v[20:25] = [1, 2, 3, 2, 1]
    runs = detect_runs(t, v)
    assert runs[:4].tolist() == [1, 1, 1, 1]
    assert runs[8] == 2 and runs[20] == 3
    assert np.all(np.diff(runs) >= 0)


def test_detect_runs_on_time_reset():
    t = np.r_[np.arange(5.0), np.arange(5.0)]
    v = np.r_[0, 1, 2, 1, 0, 0, 1, 2, 1, 0.0]
    assert detect_runs(t, v).tolist() == [1] * 5 + [2] * 5


def test_permeability_units(data):
    ds = wcdata.read("permeability", data / "permeability_log.tsv")
    assert ds["inlet_pressure"].values[0] == pytest.approx(2.0e5)
    assert ds["mass_bulk"].values[-1] == pytest.approx(4.2e-3)
    assert ds.attrs["flow_length"] == pytest.approx(0.1)
    assert ds.attrs["grooved"] == 0 and ds.attrs["counter_surface"] == "sealed"
    assert ds.attrs["bulk_width_fraction"] == pytest.approx(0.6)


def test_rig_trace_units(data):
    ds = wcdata.read("rig_trace", data / "rig_trace.csv")
    assert ds["slip_speed"].values[-1] == pytest.approx(50 * 2 * np.pi / 60)
    assert ds["axial_force"].values[0] == pytest.approx(10300.0)
    assert ds.attrs["thermocouple_radius"] == pytest.approx(0.0478)
    assert ds["oil flow"].attrs["units"] == "ml/min"


def test_compression_shorter_empty_run(data):
    ds = wcdata.read("compression", data / "compression.csv")
    assert ds.sizes["sample"] == 21 and ds.sizes["sample_empty"] == 15
    assert ds["load"].values[-1] == pytest.approx(1000.0)
    assert ds.attrs["specimen_area"] == pytest.approx(176.7e-6)


def test_matrix_xyz_spacing_and_missing_points(data):
    m = wcdata.read("topography", data / "topography_matrix.asc")
    assert m["x"].values[1] == pytest.approx(2.5e-6)
    assert np.isnan(m["height"].values[3, 4])
    assert m["height"].values[0, 2] == pytest.approx(13.0e-6)  # 10 sin(pi/2) + 3
    xyz = wcdata.read("topography", data / "topography.xyz")
    assert xyz.sizes == {"y": 5, "x": 6}
    assert np.isnan(xyz["height"].values[2, 2])
    assert xyz["height"].values[0, 3] == pytest.approx(1.5e-6)


def test_instrument_formats_agree_with_the_surface_written(data):
    import sys

    sys.path.insert(0, str(data))
    from make_instrument_examples import surface_m

    truth = surface_m()
    for name in ("topography.opd", "topography.x3p"):
        ds = wcdata.read("topography", data / name)
        h = ds["height"].values
        assert np.array_equal(np.isnan(h), np.isnan(truth)), name
        np.testing.assert_allclose(h[~np.isnan(h)], truth[~np.isnan(truth)], rtol=1e-6,
                                   atol=1e-12)
        assert ds["x"].values[1] == pytest.approx(2.5e-6, rel=1e-6)
    assert "OPD" in wcdata.read("topography", data / "topography.opd").attrs["instrument"]


def test_map_and_attr_for_foreign_headers(tmp_path):
    f = tmp_path / "foreign.csv"
    f.write_text("zeit [s],drehzahl [rpm],FN [N],FR [N],temp [degC]\n0,0,50,4,30\n1,100,50,5,31\n")
    ds = wcdata.read("pin_on_disc", f, attrs={"pin_diameter": "3 mm", "track_radius": "0.015"},
                     mapping={"time": "zeit", "sliding_speed": "drehzahl",
                              "normal_load": "FN", "friction_force": "FR"})
    assert ds["sliding_speed"].values[1] == pytest.approx(100 * 2 * np.pi / 60 * 0.015)
    assert ds.attrs["track_radius"] == pytest.approx(0.015)


def test_registry_lists_formats_and_accepts_new_readers(tmp_path, data, monkeypatch):
    from wetclutch.wcdata.readers import _registry

    # the reader registered here is gone after the test (the help pages list the formats)
    monkeypatch.setattr(_registry, "_REGISTRY", dict(_registry._REGISTRY))
    assert {"netcdf", "matrix", "xyz", "instrument"} <= set(formats("topography"))

    @register("rig_trace", "shout")
    def shout(path, kind, attrs, mapping):
        return wcdata.read("rig_trace", data / "rig_trace.csv")

    (tmp_path / "a.shout").write_text("whatever")
    ds = wcdata.read("rig_trace", tmp_path / "a.shout", fmt="shout")
    assert ds.attrs["kind"] == "rig_trace"


def _distance_only(path, speeds=(0.1, 0.3), dt=0.1, samples=41, sigma=2e-5, seed=20261224):
    """Two runs logged as sliding distance, not speed: the distance at ``speeds`` [m/s] with
    Gaussian noise ``sigma`` [m] (seeded), restarting at each run."""
    rng = np.random.default_rng(seed)
    rows = ["run,time [s],sliding_distance [mm],normal_load [N],friction_force [N],"
            "temperature [degC]"]
    for run, v in enumerate(speeds, 1):
        for i in range(samples):
            d = (v * dt * i + rng.normal(0.0, sigma)) * 1e3
            rows.append(f"{run},{dt * i:.1f},{d:.6f},10.0,1.2,60.0")
    path.write_text("pin_diameter: 3 mm\ntrack_radius: 15 mm\n" + "\n".join(rows) + "\n")
    return path


def test_sliding_speed_from_distance_over_time_with_its_noise_stated(tmp_path):
    from wetclutch.wcdata.readers._derived import WINDOW

    sigma, dt = 2e-5, 0.1
    ds = wcdata.read("pin_on_disc", _distance_only(tmp_path / "dist.csv", sigma=sigma, dt=dt))
    speed = ds["sliding_speed"]
    assert "sliding_distance" in speed.attrs["derived_from"]
    assert "Savitzky-Golay" in speed.attrs["derivation"]
    # the slope of a straight line through w points dt apart, distance noise sigma:
    # sigma sqrt(12 / (w (w^2 - 1))) / dt
    expected = sigma * np.sqrt(12 / (WINDOW * (WINDOW**2 - 1))) / dt
    stated = float(speed.attrs["derivation_noise"].split()[0])
    assert 0.6 * expected < stated < 1.5 * expected
    for run, v in ((1, 0.1), (2, 0.3)):
        got = speed.values[ds["run"].values == run]
        assert np.all(np.abs(got - v) < 5 * expected)   # within five standard errors
    # the derivations the reader always makes are labelled too
    assert ds["friction_coefficient"].attrs["derivation"] == "friction force / normal load"


def test_a_distance_without_a_unit_is_refused_with_the_flag(tmp_path):
    path = _distance_only(tmp_path / "d.csv")
    path.write_text(path.read_text().replace("sliding_distance [mm]", "sliding_distance"))
    with pytest.raises(InputError, match=r"'sliding_distance'.*--unit sliding_distance=m"):
        wcdata.read("pin_on_disc", path)


def test_the_report_names_the_channels_a_reader_derived(tmp_path):
    from types import SimpleNamespace

    from wetclutch.wcdata import Store
    from wetclutch.workflows.report._sections import _derived

    store = Store(tmp_path / "store")
    rec = store.ingest("pin_on_disc", _distance_only(tmp_path / "dist.csv"), material="m",
                       fluid="f").record
    assert _derived(SimpleNamespace(db=store), rec) == \
        "sliding_speed from column 'sliding_distance' (sliding distance), time"


def _preamble_exports(folder):
    """Two layouts of the kind the first reading took line 1 of for the header: a tab table
    with decimal commas after a dozen free-text and key<TAB>value lines (cp1252, CRLF), and a
    semicolon table with a units row after a preamble whose lines hold commas, with a footer.
    Both at 0.25 m/s, 10 N, mu rising from 0.100 by 0.0001 a sample, 60 degC."""
    pre = ["Data file\tC:\\data\\run7.dat", "Calibration file\tC:\\cal\\fz.cal",
           "Operator\tJM", "Specimen\tbronze N1", "pin_diameter\t3 mm", "Comment\tflooded, LSC",
           "Test started at 10:00", "Sample rate\t10 Hz", "Lubricant\tLSC", "Set point\t60",
           "Remarks\tnone", ""]
    rows = ["time [s]\tsliding_speed [m/s]\tnormal_load [N]\tfriction_force [N]\t"
            "temperature [degC]"]
    rows += [f"{0.1 * i:.1f}\t0,25\t10,0\t{1.0 + 0.001 * i:.3f}\t60,0".replace(".", ",")
             for i in range(20)]
    tab = folder / "tab_preamble.txt"
    tab.write_bytes("\r\n".join(pre + rows).encode("cp1252") + b"\r\n")
    pre = ["Friction test, rig 3", "Sample N1, bronze", "Operator JM, lab 3, shift 2",
           "pin diameter: 3 mm"]
    rows = ["time;sliding_speed;normal_load;friction_force;temperature", "s;m/s;N;N;degC"]
    rows += [f"{0.1 * i:.1f};0.25;10;{1.0 + 0.001 * i:.3f};60" for i in range(20)]
    semi = folder / "semicolon_preamble.csv"
    semi.write_text("\n".join(pre + rows + ["END 2 s"]) + "\n")
    return tab, semi


def test_a_table_after_a_free_text_preamble_is_found(tmp_path):
    for path in _preamble_exports(tmp_path):
        ds = wcdata.read("pin_on_disc", path)
        assert ds.sizes["sample"] == 20, path.name
        np.testing.assert_allclose(ds["sliding_speed"].values, 0.25)
        np.testing.assert_allclose(ds["friction_coefficient"].values,
                                   0.1 + 1e-4 * np.arange(20), rtol=1e-12)
        assert float(ds.attrs["pin_diameter"]) == pytest.approx(3e-3)   # from the preamble


def test_a_second_table_is_refused_not_dropped(tmp_path):
    _, semi = _preamble_exports(tmp_path)
    text = semi.read_text().replace("END 2 s\n", "END 2 s\n" + "\n".join(
        f"{0.1 * i:.1f};0.5;10;2.0;60" for i in range(5)) + "\n")
    semi.write_text(text)
    with pytest.raises(InputError, match=r"a second table at lines 28-32 after the one at "
                                         r"lines 7-26"):
        wcdata.read("pin_on_disc", semi)


def test_a_footer_after_the_rows_is_left_out(tmp_path):
    path = tmp_path / "footer.csv"
    path.write_text("pin_diameter: 3 mm\ntime [s],sliding_speed [m/s],normal_load [N],"
                    "friction_force [N],temperature [degC]\n"
                    + "".join(f"{0.1 * i:.1f},0.25,10,1.0,60\n" for i in range(10))
                    + "Test finished\nTotal time: 00:00:01\n")
    ds = wcdata.read("pin_on_disc", path)
    assert ds.sizes["sample"] == 10


def test_a_bad_cell_late_in_a_plain_table_is_named_not_taken_for_a_second_table(tmp_path):
    path = tmp_path / "late.csv"
    rows = [f"{0.1 * i:.1f},0.25,10,1.0,60" for i in range(12)]
    rows[9] = "0.9,abc,10,1.0,60"
    path.write_text("pin_diameter: 3 mm\ntime [s],sliding_speed [m/s],normal_load [N],"
                    "friction_force [N],temperature [degC]\n" + "\n".join(rows) + "\n")
    with pytest.raises(InputError, match=r"line 12, column 'sliding_speed': 'abc' is not a "
                                         r"number"):
        wcdata.read("pin_on_disc", path)


def test_a_decimal_comma_radius_is_one_value_not_a_list(tmp_path):
    path = tmp_path / "radius.txt"
    path.write_text("pin_diameter: 3 mm\ntrack_radius: 7,5 mm\n"
                    "time [s];rotational_speed [rpm];normal_load [N];friction_force [N];"
                    "temperature [degC]\n"
                    + "".join(f"{i},0;100,0;10,0;1,0;60,0\n" for i in range(5)))
    ds = wcdata.read("pin_on_disc", path)
    np.testing.assert_allclose(ds["track_radius"].values, 7.5e-3)


def test_a_distance_run_of_one_sample_is_refused(tmp_path):
    path = _distance_only(tmp_path / "one.csv")
    text = path.read_text().splitlines()
    keep = [ln for ln in text if not ln.startswith("2,")] + ["2,0.0,0.000000,10.0,1.2,60.0"]
    path.write_text("\n".join(keep) + "\n")
    with pytest.raises(InputError, match="run 2: 1 sample"):
        wcdata.read("pin_on_disc", path)
