"""radreg.calibrate against `radreg calibrate`: the same report to the last
bit on the reference run when given the same numbers; DataFrame shapes."""
import json

import numpy as np
import pandas as pd
import pytest

import radreg


def without_timings(x):
    """The report without its wall-clock times ("seconds" keys)."""
    if isinstance(x, dict):
        return {k: without_timings(v) for k, v in x.items() if k != "seconds"}
    if isinstance(x, list):
        return [without_timings(v) for v in x]
    return x


def cli_report(run):
    with open(run["report"], encoding="utf-8") as f:
        return json.load(f)


def same_as_cli(result, run):
    # Python floats compare bit for bit (the reports hold no NaN: null).
    assert without_timings(json.loads(result.to_json())) == without_timings(cli_report(run))


def test_dataframe_equals_cli_report(reference_run):
    run = reference_run
    plots = radreg.read_plots(run["plots"])
    assert plots["range_m"].dtype == np.float64
    result = radreg.calibrate(plots, run["sensors"], plots_source=run["plots"], sensors_source=run["sensors_path"])
    assert result.converged
    same_as_cli(result, run)


def test_paths_equal_cli_report(reference_run):
    run = reference_run
    result = radreg.calibrate(run["plots"], run["sensors_path"])
    same_as_cli(result, run)
    # The whole text, as --report writes it, apart from the timing line.
    with open(run["report"], encoding="utf-8") as f:
        text = f.read()
    drop = lambda t: "\n".join(l for l in t.splitlines() if '"seconds":' not in l)
    assert drop(result.to_json()) == drop(text)


def test_dict_of_arrays_other_order_extra_columns(reference_run):
    run = reference_run
    plots = radreg.read_plots(run["plots"])
    columns = list(plots.columns)[::-1]
    shuffled = plots[columns].copy()
    shuffled["snr_db"] = 17.0  # an extra column, ignored as the CSV reader ignores it
    shuffled["comment"] = "x"
    as_dict = {c: shuffled[c].to_numpy() for c in shuffled.columns}
    for plots_arg in (shuffled, as_dict):
        result = radreg.calibrate(plots_arg, run["sensors"], plots_source=run["plots"],
                                  sensors_source=run["sensors_path"])
        same_as_cli(result, run)


def test_float32_columns_are_their_float64_values(reference_run):
    run = reference_run
    plots = radreg.read_plots(run["plots"])
    f32 = plots.copy()
    for c in ("range_m", "azimuth_deg", "elevation_deg"):
        f32[c] = f32[c].astype(np.float32)
    widened = f32.copy()
    for c in ("range_m", "azimuth_deg", "elevation_deg"):
        widened[c] = widened[c].astype(np.float64)
    a = radreg.calibrate(f32, run["sensors"])
    b = radreg.calibrate(widened, run["sensors"])
    assert a.converged
    assert without_timings(json.loads(a.to_json())) == without_timings(json.loads(b.to_json()))
    # float32 rounding of range (~5e-3 m at 80 km) and angles (~2e-6 deg) is
    # far below the noise (50 m, 0.5 deg): every estimate within 0.01 sigma.
    ref = radreg.calibrate(plots, run["sensors"]).estimates
    est = a.estimates
    free = ref["std"].notna()
    assert (np.abs(est["value"][free] - ref["value"][free]) < 0.01 * ref["std"][free]).all()


def test_result_accessors(reference_run):
    run = reference_run
    result = radreg.calibrate(run["plots"], run["sensors_path"])
    report = cli_report(run)
    est = result.estimates
    assert list(est.index) == list(report["estimates"].keys())
    assert set(est.columns) == {"value", "std", "determined_by"}
    for name, e in report["estimates"].items():
        assert est.loc[name, "value"] == e["value"]
        assert est.loc[name, "determined_by"] == e["determined_by"]
        if e["std"] is None:
            assert np.isnan(est.loc[name, "std"])
        else:
            assert est.loc[name, "std"] == e["std"]
    cov, names = result.covariance
    assert names == report["parameters"]
    assert cov.shape == (len(names), len(names))
    assert np.allclose(cov, cov.T, equal_nan=True)
    obs = result.observability
    assert obs["rank"] == report["observability"]["rank"]
    assert obs["rank"] < obs["parameters"]  # the paper's scenario: azimuth and yaw not separable
    assert all(d["explanation"] for d in obs["null_space"])
    assert "observability" in result.observability_summary()


def test_rectified_equals_cli_rectified(reference_run):
    run = reference_run
    plots = radreg.read_plots(run["plots"])
    result = radreg.calibrate(plots, run["sensors"])
    cli = pd.read_csv(run["rectified"], comment="#", float_precision="round_trip", dtype={"radar": str, "target": str})
    for rect in (result.rectified(), result.rectified(plots)):
        assert list(rect.columns) == list(cli.columns)
        pd.testing.assert_frame_equal(rect.reset_index(drop=True), cli, check_exact=True, check_dtype=False)


def test_observe_equals_cli(reference_run, tmp_path):
    from conftest import run_cli
    run = reference_run
    report = tmp_path / "observe.json"
    code, _, err = run_cli("observe", "--plots", run["plots"], "--sensors", run["sensors_path"], "--report",
                           str(report), "--at", run["truth"])
    assert code == 0, err
    result = radreg.observe(run["plots"], run["sensors_path"], at=run["truth"])
    with open(report, encoding="utf-8") as f:
        assert without_timings(json.loads(result.to_json())) == without_timings(json.load(f))
    assert result.estimates.empty
    with pytest.raises(radreg.UsageError, match="no estimates"):
        result.rectified()


def test_read_report(reference_run):
    assert radreg.read_report(reference_run["report"]) == cli_report(reference_run)
