#!/usr/bin/env bash
# Builds everything with AddressSanitizer and UndefinedBehaviorSanitizer
# (gcc, -O1 -g1: quicker to build than -O2, and what the sanitizers'
# documentation recommends for usable reports) in build-asan/ and runs the whole ctest suite
# under them; exits non-zero on any memory error, leak or undefined
# behaviour (each is fatal), as on any failing test.
#   bash tools/sanitize.sh          (SANITIZE_BUILD_DIR=build-asan by default)
# Ceres, glog and GeographicLib come from Debian uninstrumented: ASan and
# UBSan check radreg's own code and what it hands them, which is what
# they can (MSan, which needs everything instrumented, is not used).
# EIGEN_MALLOC_ALREADY_ALIGNED=1: Eigen turns its "glibc malloc is aligned"
# shortcut off under __SANITIZE_ADDRESS__ and then frees dynamic matrices
# with its own offset scheme; Debian's libceres (built without ASan) uses
# plain malloc, so a matrix it allocates and radreg frees (e.g. in
# ceres::GradientChecker::ProbeResults) looks like a heap-buffer-overflow.
# The define keeps both sides on plain malloc, as in the normal build.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install_deps.sh
build=${SANITIZE_BUILD_DIR:-build-asan}
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
# Not the Python module: an instrumented extension needs the sanitizer
# runtime preloaded into the interpreter (its C++ is the library's, run here).
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=None -DRADREG_BUILD_PYTHON=OFF \
  -DCMAKE_CXX_FLAGS="-O1 -g1 $flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
cmake --build "$build" -j"$(nproc)"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
# Every test but: the Monte Carlo criterion (100 runs x 2 problems of the
# trajectory solve, whose code the faster tests cover under the sanitizers
# too: 8 s in Release, 125 s here, the suite's critical path); the two
# tests that open the HTML page in chromium (a browser's time, not radreg's
# code: the page's C++ side runs in the other HtmlCli tests); and the
# README's commands (a documentation test; their code runs in the others).
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" \
  -E 'MonteCarloSection6[.]RmseWithinTwentyPercentOfTheBound|HtmlCli[.](ReferenceRunPageRendersInChromium|ChromiumCheckCatches)|^readme_'
