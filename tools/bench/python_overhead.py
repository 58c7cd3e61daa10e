#!/usr/bin/python3
"""What calling radreg from Python costs over the C++ library call (README
"From Python"; BENCHMARKS.md): the 2·10^6-plot benchmark log (the 10^6-pair
sortie of tools/bench/bench_support.h, written by build/plot_log_benchmark
to /tmp/radreg_plot_log_benchmark/), already in memory in both cases:

  python  radreg.calibrate(df, sensors, formulation="pairwise") on a pandas
          DataFrame, timed around the call (the columns' conversion into the
          library's plots included);
  C++     cli/calibrate.h RunCalibration on the same plots already in the
          library's memory, timed inside C++ (radreg._core.time_library_call:
          nothing of Python in the timed region).

Alternating repetitions; wall and process CPU (user+sys) seconds, medians.
  PYTHONPATH=build/python /usr/bin/python3 tools/bench/python_overhead.py [--repeats 3] [--rows N]
"""
import argparse
import json
import os
import statistics
import sys
import time

import radreg
from radreg import _core

DIR = "/tmp/radreg_plot_log_benchmark"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--rows", type=int, default=0, help="only the first N rows (0: all)")
    ap.add_argument("--formulation", default="pairwise")
    a = ap.parse_args()
    plots_path, sensors_path = os.path.join(DIR, "plots.csv"), os.path.join(DIR, "sensors.json")
    if not os.path.exists(plots_path):
        sys.exit(f"{plots_path} missing: build and run build/plot_log_benchmark once (-DRADREG_BUILD_BENCHMARKS=ON)")
    t = time.perf_counter()
    df = radreg.read_plots(plots_path)
    if a.rows:
        df = df.iloc[:a.rows].copy()
    with open(sensors_path, encoding="utf-8") as f:
        sensors = json.load(f)
    print(f"{len(df)} plots read into a DataFrame in {time.perf_counter() - t:.1f} s", flush=True)
    settings = {"formulation": a.formulation, "plots_source": plots_path, "sensors_source": sensors_path}
    table = radreg._table(df, plots_path)  # for the C++ side only: its plots are built before its clock starts
    py_wall, py_cpu, cc_wall, cc_cpu = [], [], [], []
    for k in range(a.repeats):
        (w, c), = _core.time_library_call(table, json.dumps(sensors), True, settings, 1)
        cc_wall.append(w)
        cc_cpu.append(c)
        c0, w0 = time.process_time(), time.perf_counter()
        result = radreg.calibrate(df, sensors, formulation=a.formulation, plots_source=plots_path,
                                  sensors_source=sensors_path)
        py_wall.append(time.perf_counter() - w0)
        py_cpu.append(time.process_time() - c0)
        assert result.converged
        print(f"  repetition {k}: C++ {w:.3f} s wall {c:.3f} s CPU; Python {py_wall[-1]:.3f} s wall "
              f"{py_cpu[-1]:.3f} s CPU", flush=True)
    mw, mc = statistics.median(cc_wall), statistics.median(cc_cpu)
    pw, pc = statistics.median(py_wall), statistics.median(py_cpu)
    print(f"median: C++ library call {mw:.3f} s wall, {mc:.3f} s CPU; radreg.calibrate {pw:.3f} s wall, "
          f"{pc:.3f} s CPU; overhead {100 * (pw / mw - 1):+.1f} % wall, {100 * (pc / mc - 1):+.1f} % CPU")
    print(f"load: {os.getloadavg()}")


if __name__ == "__main__":
    main()
