"""Every input error of `radreg calibrate` is a radreg.InputError with the
command's message; a DataFrame's errors name the row and column."""
import json
import os

import numpy as np
import pandas as pd
import pytest

import radreg
from conftest import cli_error, run_cli

# (name, line to change (1-based, the header is line 1), column, new text); None: see the case.
ROW_CASES = [
    ("negative_range", 5, "range_m", "-3"),
    ("range_below_minimum", 7, "range_m", "0.5"),
    ("elevation_outside", 4, "elevation_deg", "95"),
    ("latitude_outside", 9, "lat_deg", "-90.5"),
    ("not_a_number", 6, "azimuth_deg", "abc"),
    ("not_finite", 3, "height_m", "inf"),
    ("bad_radar_id", 8, "radar", "R 1"),
    ("bad_target_id", 10, "target", "T/1"),
    ("empty_field", 5, "lon_deg", ""),
]


def write_changed(src, dst, line, column, text):
    with open(src, encoding="utf-8") as f:
        lines = f.read().splitlines()
    header = lines[0].split(",")
    fields = lines[line - 1].split(",")
    fields[header.index(column)] = text
    lines[line - 1] = ",".join(fields)
    with open(dst, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")


def cli_calibrate_error(plots, sensors, *extra):
    code, _, err = run_cli("calibrate", "--plots", plots, "--sensors", sensors, *extra)
    assert code != 0
    return cli_error(err)


@pytest.mark.parametrize("name,line,column,text", ROW_CASES, ids=[c[0] for c in ROW_CASES])
def test_row_error_same_as_cli(reference_run, tmp_path, name, line, column, text):
    run = reference_run
    bad = str(tmp_path / "plots.csv")
    write_changed(run["plots"], bad, line, column, text)
    message = cli_calibrate_error(bad, run["sensors_path"])
    assert message.startswith(f"{bad}:{line}: {column}: "), message
    with pytest.raises(radreg.InputError) as e:
        radreg.calibrate(bad, run["sensors_path"])
    assert str(e.value) == message
    # The same row as a DataFrame (where it can hold the value): row line-2, same words.
    what = message[len(f"{bad}:{line}: {column}: "):]
    plots = radreg.read_plots(run["plots"])
    row = line - 2
    if column in ("radar", "target"):
        plots.loc[row, column] = text
    elif text in ("abc",):
        return  # a float column cannot hold text: the dtype test covers it
    else:
        plots[column] = plots[column].astype(np.float64)
        plots.loc[row, column] = float(text) if text else np.nan
        if not text:
            what = "empty (NaN): not a number"
    with pytest.raises(radreg.InputError) as e:
        radreg.calibrate(plots, run["sensors"])
    assert str(e.value) == f"plots: row {row}: {column}: {what}"


def test_radar_not_in_sensors(reference_run, tmp_path):
    run = reference_run
    bad = str(tmp_path / "plots.csv")
    write_changed(run["plots"], bad, 6, "radar", "R3")
    message = cli_calibrate_error(bad, run["sensors_path"])
    assert "is not in the sensors file" in message
    with pytest.raises(radreg.InputError) as e:
        radreg.calibrate(bad, run["sensors_path"])
    assert str(e.value) == message
    plots = radreg.read_plots(run["plots"])
    plots.loc[4, "radar"] = "R3"
    with pytest.raises(radreg.InputError) as e:
        radreg.calibrate(plots, run["sensors"], sensors_source=run["sensors_path"])
    assert str(e.value) == message.replace(f"{bad}:6:", "plots: row 4:")


def test_duplicate_plot(reference_run, tmp_path):
    run = reference_run
    with open(run["plots"], encoding="utf-8") as f:
        lines = f.read().splitlines()
    lines.insert(5, lines[4])  # line 5 again as line 6
    bad = tmp_path / "plots.csv"
    bad.write_text("\n".join(lines) + "\n", encoding="utf-8")
    message = cli_calibrate_error(str(bad), run["sensors_path"])
    assert "two plots of target" in message
    with pytest.raises(radreg.InputError) as e:
        radreg.calibrate(str(bad), run["sensors_path"])
    assert str(e.value) == message
    plots = radreg.read_plots(str(bad))
    with pytest.raises(radreg.InputError) as e:
        radreg.calibrate(plots, run["sensors"])
    assert str(e.value) == (message.replace(f"{bad}:6:", "plots: row 4:").replace("lines 5 and 6", "rows 3 and 4"))


def test_only_header(reference_run, tmp_path):
    run = reference_run
    bad = tmp_path / "plots.csv"
    with open(run["plots"], encoding="utf-8") as f:
        bad.write_text(f.readline(), encoding="utf-8")
    message = cli_calibrate_error(str(bad), run["sensors_path"])
    with pytest.raises(radreg.InputError) as e:
        radreg.calibrate(str(bad), run["sensors_path"])
    assert str(e.value) == message
    empty = radreg.read_plots(run["plots"]).iloc[:0]
    with pytest.raises(radreg.InputError, match="^plots: no plots"):
        radreg.calibrate(empty, run["sensors"])


@pytest.mark.parametrize("path,value", [(("radars", 0, "noise", "range_m"), -3.0),
                                        (("radars", 1, "prior", "std", "pitch_deg"), "x")])
def test_sensors_error_same_as_cli(reference_run, tmp_path, path, value):
    run = reference_run
    sensors = json.loads(json.dumps(run["sensors"]))
    node = sensors
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    bad = tmp_path / "sensors.json"
    bad.write_text(json.dumps(sensors), encoding="utf-8")
    message = cli_calibrate_error(run["plots"], str(bad))
    assert message.startswith(str(bad) + ": radars["), message
    with pytest.raises(radreg.InputError) as e:
        radreg.calibrate(run["plots"], str(bad))
    assert str(e.value) == message
    with pytest.raises(radreg.InputError) as e:
        radreg.calibrate(run["plots"], sensors, sensors_source=str(bad))
    assert str(e.value) == message


@pytest.mark.parametrize("kwargs,flags", [({"model": "affine"}, ["--model", "affine"]),
                                          ({"formulation": "kalman"}, ["--formulation", "kalman"]),
                                          ({"loss": "tukey"}, ["--loss", "tukey"]),
                                          ({"max_iterations": -1}, ["--max_iterations=-1"]),
                                          ({"formulation": "trajectory", "loss": "huber"},
                                           ["--formulation", "trajectory", "--loss", "huber"])])
def test_usage_error_same_as_cli(reference_run, kwargs, flags):
    run = reference_run
    message = cli_calibrate_error(run["plots"], run["sensors_path"], *flags)
    prefix, suffix = "radreg calibrate: ", " (see radreg calibrate --help)"
    assert message.startswith(prefix) and message.endswith(suffix), message
    with pytest.raises(radreg.UsageError) as e:
        radreg.calibrate(run["plots"], run["sensors_path"], **kwargs)
    assert str(e.value) == message[len(prefix):-len(suffix)]


def test_missing_column(reference_run):
    plots = radreg.read_plots(reference_run["plots"]).drop(columns=["lat_deg"])
    with pytest.raises(radreg.InputError, match="^plots: lat_deg: missing required column$"):
        radreg.calibrate(plots, reference_run["sensors"])
    as_dict = {c: plots[c].to_numpy() for c in plots.columns if c != "radar"}
    with pytest.raises(radreg.InputError, match="^plots: radar: missing required column$"):
        radreg.calibrate(as_dict, reference_run["sensors"])


def test_wrong_dtype(reference_run):
    plots = radreg.read_plots(reference_run["plots"])
    text = plots.copy()
    text["range_m"] = text["range_m"].astype(str)
    with pytest.raises(radreg.InputError, match="^plots: range_m: must hold numbers .*got dtype object"):
        radreg.calibrate(text, reference_run["sensors"])
    floats = plots.copy()
    floats["radar"] = 1.5
    with pytest.raises(radreg.InputError, match="^plots: radar: must hold identifiers"):
        radreg.calibrate(floats, reference_run["sensors"])
    with pytest.raises(radreg.UsageError, match="plots must be a pandas DataFrame"):
        radreg.calibrate([1, 2, 3], reference_run["sensors"])
    with pytest.raises(radreg.UsageError, match="unknown argument 'iterations'"):
        radreg.calibrate(plots, reference_run["sensors"], iterations=3)
