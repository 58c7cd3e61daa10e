#!/usr/bin/env bash
# Builds radreg's libFuzzer targets (tools/fuzz/*_fuzzer.cc) with clang-14
# in build-fuzz/ and runs each for SECONDS (default 60) from its seed corpus
# tools/fuzz/corpus/<name>/ (never written to: new inputs go to a scratch
# corpus in build-fuzz/). Exits non-zero if any target crashes, leaks, hits
# undefined behaviour or lets an exception other than InputError out; the
# offending input is left in build-fuzz/findings/<name>/ and its stack in
# build-fuzz/findings/<name>.log.
#   bash tools/fuzz.sh [SECONDS] [NAME...]      e.g. bash tools/fuzz.sh 10 plot_log
# Reproduce a finding: build-fuzz/<name>_fuzzer build-fuzz/findings/<name>/crash-...
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
bash tools/install_deps.sh fuzz
build=${FUZZ_BUILD_DIR:-build-fuzz}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 \
  -DRADREG_BUILD_FUZZERS=ON -DRADREG_BUILD_TESTS=OFF -DRADREG_BUILD_PYTHON=OFF >/dev/null
names=("$@")
if [ ${#names[@]} -eq 0 ]; then
  for f in tools/fuzz/*_fuzzer.cc; do names+=("$(basename "$f" _fuzzer.cc)"); done
fi
targets=()
for n in "${names[@]}"; do targets+=("${n}_fuzzer"); done
cmake --build "$build" -j"$(nproc)" --target "${targets[@]}"

sanitizer_env=(ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:symbolize=1
               UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1)
failed=()
for n in "${names[@]}"; do
  fuzzer="$build/${n}_fuzzer"
  dict=tools/fuzz/json.dict
  # The CSV readers fuzz with heap poisoning off: when they read lines
  # through libfccp (a 48 MiB line buffer per file) ASan poisoned and
  # unpoisoned its shadow on every allocation, 30 runs/s instead of 2000.
  # Their own reader (io/csv_util) now allocates a buffer of the file's size
  # (at least 64 KiB); not re-measured, so the setting stays (stack, globals,
  # UBSan, leaks and the InputError contract still checked), then every
  # input of the resulting corpus is run again under the full ASan.
  fuzz_env=("${sanitizer_env[@]}")
  replay=0
  case "$n" in
    plot_log|truth_targets|reference)
      dict=tools/fuzz/csv.dict
      fuzz_env=(ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:symbolize=1:poison_heap=0 "${sanitizer_env[1]}")
      replay=1 ;;
  esac
  work="$build/corpus/$n"
  findings="$build/findings/$n"
  log="$build/findings/$n.log"
  mkdir -p "$work" "$findings"
  echo "fuzz: $n for ${seconds} s"
  # -max_len: files of a few KiB reach every branch.
  ok=1
  env "${fuzz_env[@]}" "$fuzzer" -max_total_time="$seconds" -max_len=8192 -timeout=10 -rss_limit_mb=4096 \
    -dict="$dict" -artifact_prefix="$findings/" -print_final_stats=1 \
    "$work" "tools/fuzz/corpus/$n" >"$log" 2>&1 || ok=0
  if [ $ok -eq 1 ] && [ $replay -eq 1 ]; then
    echo "fuzz: $n: replaying $(ls "$work" | wc -l) + $(ls "tools/fuzz/corpus/$n" | wc -l) inputs under the full ASan"
    env "${sanitizer_env[@]}" "$fuzzer" -runs=0 -timeout=30 -rss_limit_mb=4096 -artifact_prefix="$findings/" \
      "$work" "tools/fuzz/corpus/$n" >>"$log" 2>&1 || ok=0
  fi
  if [ $ok -eq 1 ]; then
    grep -E '^stat::(number_of_executed_units|new_units_added)' "$log" | sed "s/^/  /" || true
  else
    echo "fuzz: $n FAILED; the input is in $findings/, the log ($log):"
    grep -E 'ERROR|FINDING|SUMMARY|runtime error|#[0-9]+ 0x' "$log" | head -40 || tail -40 "$log"
    failed+=("$n")
  fi
done
if [ ${#failed[@]} -ne 0 ]; then
  echo "fuzz: findings in ${failed[*]}"
  exit 1
fi
echo "fuzz: ${#names[@]} targets, ${seconds} s each, no findings"
