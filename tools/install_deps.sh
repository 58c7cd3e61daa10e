#!/usr/bin/env bash
# Installs what radreg needs beyond a Debian 12 base image with g++, cmake,
# GoogleTest and Google Benchmark. Idempotent: does nothing when all is there.
# Must run as root (or via sudo) when something is missing. tshark (the
# Wireshark ASTERIX dissector) is the reference decoder of the recording tests;
# chromium (headless) opens the HTML report in its test.
#   bash tools/install_deps.sh          what building and testing needs
#   bash tools/install_deps.sh fuzz     also clang-14 and its libFuzzer and
#                                       sanitizer runtimes (tools/fuzz.sh)
#   bash tools/install_deps.sh package  also dpkg-dev (dpkg-shlibdeps) and file,
#                                       which cpack -G DEB needs (tools/package_check.sh)
set -euo pipefail
packages=(libceres-dev libeigen3-dev libgeographiclib-dev libgflags-dev
          libgoogle-glog-dev nlohmann-json3-dev libfccp-dev
          libgtest-dev libbenchmark-dev libssl-dev cmake g++ python3-matplotlib tshark
          chromium pybind11-dev python3-pybind11 python3-dev python3-numpy python3-pandas python3-pytest)
for extra in "$@"; do
  case "$extra" in
    fuzz) packages+=(clang-14 libclang-rt-14-dev) ;;
    package) packages+=(dpkg-dev file) ;;
    *) echo "install_deps: unknown argument '$extra' (known: fuzz, package)" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install_deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
$SUDO apt-get update
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y "${missing[@]}"
