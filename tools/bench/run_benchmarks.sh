#!/usr/bin/env bash
# Runs the benchmarks of tools/bench the way BENCHMARKS.md reports them:
# every calibrate size and formulation in its own process (so that the peak
# RSS counter is that size's), the others once, with the load average
# before each, into OUT/*.json and OUT/log.txt.
#
#   cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DRADREG_BUILD_BENCHMARKS=ON
#   cmake --build build-bench -j2
#   bash tools/bench/run_benchmarks.sh build-bench bench-out [reference]
#
# With a third argument "reference" the calibrate benchmarks run the
# reference path (BatchOptions::reference_autodiff) instead of the fast one.
set -euo pipefail
build=${1:?build directory}
out=${2:?output directory}
path=${3:-fast}
ref=0
[ "$path" = reference ] && ref=1
reps=${REPS:-3}
mkdir -p "$out"
log="$out/log.txt"
run() {  # name, binary, args...
  local name=$1 bin=$2
  shift 2
  [ -x "$build/$bin" ] || { echo "skip $name: no $build/$bin" | tee -a "$log"; return; }
  echo "== $name  $(date -u +%FT%TZ)  load: $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$log"
  "$build/$bin" "$@" --benchmark_out="$out/$name.json" --benchmark_out_format=json 2>&1 | grep -E '^BM_|^-|^Bench' | tee -a "$log"
}
for plots in 1000 10000 100000 1000000; do
  for ml in 0 1; do
    for abcm in 0 1; do
      r=$reps
      [ "$plots" = 1000000 ] && [ "$ref" = 1 ] && r=1
      run "calibrate_${plots}_ml${ml}_abcm${abcm}_ref${ref}" calibrate_benchmark \
        --benchmark_filter="BM_Calibrate/plots:${plots}/ml:${ml}/abcm:${abcm}/reference:${ref}/" \
        --benchmark_repetitions="$r"
    done
  done
done
for abcm in 0 1; do
  r=$reps
  [ "$ref" = 1 ] && r=1
  run "calibrate_2000000_ml0_abcm${abcm}_ref${ref}" calibrate_benchmark \
    --benchmark_filter="BM_Calibrate/plots:2000000/ml:0/abcm:${abcm}/reference:${ref}/" --benchmark_repetitions="$r"
done
run "phases_1000000_ref${ref}" calibrate_benchmark --benchmark_filter="BM_Phases/plots:1000000/ml:./abcm:./reference:${ref}/"
run residual residual_benchmark --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true
run filter filter_benchmark --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true
run montecarlo montecarlo_benchmark --benchmark_filter='runs:100/' --benchmark_repetitions="$reps"
run trajectory trajectory_benchmark --benchmark_filter='BM_Trajectory/' --benchmark_repetitions="$reps"
run trajectory_montecarlo trajectory_benchmark --benchmark_filter='BM_TrajectoryMonteCarlo'
echo "done $(date -u +%FT%TZ)" | tee -a "$log"
