#!/usr/bin/env bash
# CI: the Debian package. Builds radreg_<version>_<arch>.deb from the build
# tree (cpack -G DEB), checks the dependencies it declares (dpkg-deb -I:
# Depends must name the shared libraries radreg links and python3, and apt
# must be able to resolve them), extracts it into a fresh temporary root
# (dpkg -x, no installation on this machine) and runs the extracted program
# from there: `radreg help`, then the reference calibration (simulate run 0
# of the INSTALLED problems/chen2012.json, calibrate with the HTML report), a
# two-run Monte Carlo with its figures, and `import radreg` from the
# extracted Python module. Nothing of the source or build tree is used by the
# extracted program (the scripts come from its share/radreg/), and no source
# path may be compiled into it.
#   bash tools/package_check.sh         (BUILD_DIR=build by default)
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd)
SECONDS=0
bash tools/install_deps.sh package
build=${BUILD_DIR:-build}
[ -f "$build/CMakeCache.txt" ] || cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release
targets=(radreg)
grep -q '^RADREG_BUILD_PYTHON:BOOL=ON' "$build/CMakeCache.txt" && targets+=(radreg_python)
cmake --build "$build" -j"$(nproc)" --target "${targets[@]}"

tmp=$(mktemp -d /tmp/radreg_package.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "package_check: $*" >&2; exit 1; }

(cd "$build" && cpack -G DEB -B "$tmp/pkg") >"$tmp/cpack.log" 2>&1 || { cat "$tmp/cpack.log" >&2; fail "cpack failed"; }
debs=("$tmp"/pkg/radreg_*.deb)
[ -f "${debs[0]}" ] || { cat "$tmp/cpack.log" >&2; fail "cpack made no radreg_*.deb"; }
deb=${debs[0]}
echo "package_check: built $(basename "$deb") ($(du -k "$deb" | cut -f1) kB)"

# The declared dependencies.
dpkg-deb -I "$deb"
depends=$(dpkg-deb -f "$deb" Depends)
[ -n "$depends" ] || fail "$(basename "$deb") declares no Depends"
has_dep() { grep -q "\(^\|, \|| \)$1\( \|,\|$\)" <<<"$depends"; }
# The libraries radreg is known to load (Ceres itself is linked statically:
# Debian 12's Ceres CMake package exports libceres.a, so libceres3 is not
# needed; its SuiteSparse and LAPACK are shared) and the scripts' python3.
for need in libcholmod3 libgoogle-glog0v6 libgflags2.2 libgeographiclib23 libssl3 libstdc++6 libc6 python3; do
  has_dep "$need" || fail "Depends lacks $need: $depends"
done
grep -q python3-matplotlib <<<"$(dpkg-deb -f "$deb" Recommends)" || fail "Recommends lacks python3-matplotlib"

# The package's contents, extracted into a fresh root.
root=$tmp/root
dpkg -x "$deb" "$root"
# Every shared library the extracted program and module link directly
# (their NEEDED entries) comes from a Debian package that Depends names.
for elf in "$root/usr/bin/radreg" $(find "$root" -name '_core*.so'); do
  resolved=$(ldd "$elf")
  for soname in $(readelf -d "$elf" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
    # "soname => /path (addr)", or "/path/soname (addr)" for the dynamic loader
    lib=$(grep -F "$soname" <<<"$resolved" | grep -o '/[^ ]*' | head -1 || true)
    [ -n "$lib" ] || fail "${elf#"$root"} needs $soname, which is not found on this machine"
    real=$(readlink -f "$lib")
    owner=$(dpkg -S "$real" 2>/dev/null || dpkg -S "${real#/usr}" 2>/dev/null || dpkg -S "/usr$real" 2>/dev/null) ||
      fail "no Debian package owns $lib (needed by ${elf#"$root"})"
    pkg=${owner%%:*}
    has_dep "$pkg" || fail "${elf#"$root"} needs $soname of $pkg, which Depends lacks: $depends"
  done
done
# What `apt install ./radreg_*.deb` would do here (simulated: nothing is installed).
apt-get install -s "$deb" >"$tmp/apt.log" 2>&1 || { cat "$tmp/apt.log" >&2; fail "apt cannot resolve the dependencies"; }
bin=$root/usr/bin/radreg
share=$root/usr/share/radreg
for f in "$bin" "$share/render_report.py" "$share/plot_montecarlo.py" "$share/problems/chen2012.json" \
         "$root/usr/share/doc/radreg/README.md" "$root/usr/share/doc/radreg/BENCHMARKS.md" \
         "$root/usr/share/doc/radreg/docs/SPEC.md"; do
  [ -f "$f" ] || fail "the package lacks ${f#"$root"}"
done
# No path into the source tree other than a source file's own name (__FILE__ of a log line).
leaks=$(grep -a -o "$src/[[:graph:]]*" "$bin" | grep -v '\.\(cc\|h\|hpp\)$' | sort -u || true)
[ -z "$leaks" ] || fail "source paths compiled into radreg: $leaks"

# Run it from there, in an empty working directory.
work=$tmp/work
mkdir -p "$work"
cd "$work"
export GLOG_minloglevel=1 MPLBACKEND=Agg
"$bin" help >help.txt || fail "the installed radreg help failed"
grep -q calibrate help.txt || fail "radreg help does not list calibrate"
"$bin" simulate --problem "$share/problems/chen2012.json" --run 0 --out run0 >simulate.txt
"$bin" calibrate --plots run0/plots.csv --sensors run0/sensors.json --truth run0/truth.json \
  --report report.json --rectified rectified.csv --html report.html >calibrate.txt
for f in run0/plots.csv report.json rectified.csv report.html; do [ -s "$f" ] || fail "the reference calibration wrote no $f"; done
grep -q '<section id="residuals"' report.html || fail "report.html has no residuals section"
echo "package_check: the reference calibration ran from the extracted package:"
sed -n '1,12p' calibrate.txt
"$bin" montecarlo --problem "$share/problems/chen2012.json" --runs 2 --estimators batch-ml-rotation \
  --threads "$(nproc)" --out mc >montecarlo.txt || { cat montecarlo.txt >&2; fail "the Monte Carlo (with figures) failed"; }
ls mc/fig7_*.png >/dev/null 2>&1 || fail "the Monte Carlo made no figures"

# The Python module, from the extracted tree.
core=$(find "$root" -name '_core*.so' | head -1)
if [ -n "$core" ]; then
  site=$(dirname "$(dirname "$core")")
  PYTHONPATH=$site /usr/bin/python3 -c "import radreg, sys; sys.exit(0 if radreg.__file__.startswith('$site') else 1)" \
    || fail "import radreg from $site failed"
fi
echo "package_check: $(basename "$deb") passed after ${SECONDS} s"
