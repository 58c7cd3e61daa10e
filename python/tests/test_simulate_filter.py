"""radreg.simulate gives the run folder `radreg simulate` writes;
radreg.filter the history `radreg filter` writes."""
import json
import os

import pandas as pd
import pytest

import radreg
from conftest import SOURCE_DIR, cli_error, run_cli

PROBLEM = os.path.join(SOURCE_DIR, "problems", "chen2012.json")


def test_simulate_equals_run_folder(reference_run):
    folder = radreg.simulate(PROBLEM, 0)
    cli = radreg.read_plots(reference_run["plots"])
    pd.testing.assert_frame_equal(folder["plots"], cli, check_exact=True)
    with open(reference_run["sensors_path"], encoding="utf-8") as f:
        assert folder["sensors"] == json.load(f)
    with open(reference_run["truth"], encoding="utf-8") as f:
        assert folder["truth"] == json.load(f)
    assert len(folder["truth_targets"]) > 0
    # A problem given as a dict is the same problem.
    with open(PROBLEM, encoding="utf-8") as f:
        as_dict = radreg.simulate(json.load(f), 0)
    pd.testing.assert_frame_equal(as_dict["plots"], cli, check_exact=True)


def test_simulate_errors(tmp_path):
    with open(PROBLEM, encoding="utf-8") as f:
        problem = json.load(f)
    problem["scan_interval_s"] = -5
    bad = tmp_path / "p.json"
    bad.write_text(json.dumps(problem), encoding="utf-8")
    code, _, err = run_cli("simulate", "--problem", str(bad), "--run", "0", "--out", str(tmp_path / "run"))
    assert code == 1
    with pytest.raises(radreg.InputError) as e:
        radreg.simulate(str(bad), 0)
    assert str(e.value) == cli_error(err)


def test_filter_equals_cli_history(reference_run, tmp_path):
    run = reference_run
    history = tmp_path / "history.csv"
    code, _, err = run_cli("filter", "--method", "abcm-srukf", "--plots", run["plots"], "--sensors",
                           run["sensors_path"], "--history", str(history))
    assert code == 0, err
    cli = pd.read_csv(history, float_precision="round_trip")
    for plots in (run["plots"], radreg.read_plots(run["plots"])):
        h = radreg.filter("abcm-srukf", plots, run["sensors"])
        pd.testing.assert_frame_equal(h, cli, check_exact=True)
    with pytest.raises(radreg.UsageError, match="--method must be one of"):
        radreg.filter("kalman", run["plots"], run["sensors"])
