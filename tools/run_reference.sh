#!/usr/bin/env bash
# The README's main job: the paper's reference problem, end to end.
# Builds radreg, simulates run 0 of problems/chen2012.json, calibrates it
# with the batch calibrator (ML formulation, rotation model, the problem's
# prior) and prints the estimates against the truth and the observability
# summary, and writes the HTML report (figures). Everything it writes goes to
# out/chen2012/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install_deps.sh >/dev/null
build=${BUILD_DIR:-build}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j"$(nproc)" --target radreg >/dev/null
out=out/chen2012
mkdir -p "$out"
export GLOG_minloglevel=1
"$build/radreg" simulate --problem problems/chen2012.json --run 0 --out "$out/run0"
echo
"$build/radreg" calibrate --plots "$out/run0/plots.csv" --sensors "$out/run0/sensors.json" \
  --truth "$out/run0/truth.json" --report "$out/report.json" --rectified "$out/rectified.csv" \
  --html "$out/report.html"
