"""Fixtures of the radreg Python tests: the reference run (problems/chen2012.json,
run 0) simulated and calibrated by the radreg command, once per session."""
import json
import os
import subprocess

import pytest

SOURCE_DIR = os.environ.get("RADREG_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("RADREG_BINARY", os.path.join(SOURCE_DIR, "build", "radreg"))


def run_cli(*args):
    """Runs the radreg command; (exit code, stdout, stderr)."""
    env = dict(os.environ, GLOG_minloglevel="0", GLOG_logtostderr="1")
    p = subprocess.run([BINARY, *args], capture_output=True, text=True, env=env)
    return p.returncode, p.stdout, p.stderr


def cli_error(stderr):
    """The message of the command's error line (glog's 'E... file:line] ' prefix removed)."""
    lines = [l for l in stderr.splitlines() if l.startswith("E")]
    assert lines, stderr
    return lines[-1].split("] ", 1)[1]


@pytest.fixture(scope="session")
def reference_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("chen2012")
    run = d / "run0"
    code, _, err = run_cli("simulate", "--problem", os.path.join(SOURCE_DIR, "problems", "chen2012.json"),
                           "--run", "0", "--out", str(run))
    assert code == 0, err
    report = d / "report.json"
    rectified = d / "rectified.csv"
    code, _, err = run_cli("calibrate", "--plots", str(run / "plots.csv"), "--sensors", str(run / "sensors.json"),
                           "--report", str(report), "--rectified", str(rectified))
    assert code == 0, err
    with open(run / "sensors.json", encoding="utf-8") as f:
        sensors = json.load(f)
    return {"dir": d, "plots": str(run / "plots.csv"), "sensors_path": str(run / "sensors.json"),
            "sensors": sensors, "report": str(report), "rectified": str(rectified),
            "truth": str(run / "truth.json")}
