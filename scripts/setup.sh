#!/usr/bin/env bash
# setup.sh - the README's two quick-start commands, on a fresh Debian machine:
#   scripts/setup.sh run    install what is missing, build, run the paper's
#                           experiments, then compare UDDS and HWFET with the
#                           grid town in SUMO (report in out/compare/)
#   scripts/setup.sh test   install what is missing, build, run the tests
#   scripts/setup.sh sanitize  the same with AddressSanitizer and UBSan (own
#                           build folder): any report fails a test
#   scripts/setup.sh clang  every target built with clang-14 (own build
#                           folder; -Werror sees warnings gcc has not), then
#                           the unit tests (ctest label unit, about 2 s)
# .ci/run is `test`, then `clang`, then `sanitize`, then scripts/fuzz.sh
# (bounded).
# Works as root or through sudo; never asks questions (CI has no stdin).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
mode=${1:-run}
build=${AEV_BUILD_DIR:-$here/build}
packages=(build-essential cmake pkg-config libxml2-dev libjansson-dev
          libcmocka-dev libplplot-dev plplot-driver-cairo python3 sumo
          sumo-tools xvfb xauth valgrind clang-14 llvm-14)

case "$mode" in
  run | test | sanitize | clang) ;;
  *) echo "usage: scripts/setup.sh run|test|sanitize|clang" >&2; exit 2 ;;
esac

. "$here/scripts/install-missing.sh"
install_missing setup "${packages[@]}"

# SUMO started through TraCI validates its XML against SUMO_HOME.
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}

if [ "$mode" = sanitize ]; then
  # -fsanitize=address,undefined with -fno-sanitize-recover: the first
  # report ends the process, so a test that triggers one fails.
  build=${AEV_SANITIZE_BUILD_DIR:-$here/build-asan}
  cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Debug -DAEV_SANITIZE=ON >/dev/null
  cmake --build "$build" -j"$(nproc)"
  ctest --test-dir "$build" --output-on-failure
  exit
fi

if [ "$mode" = clang ]; then
  # clang-14 warns where gcc does not (-Wmissing-field-initializers on
  # positional initializers, -Wstring-concatenation), and CI builds with gcc
  # otherwise. The whole suite under clang would add minutes for little: its
  # unit tests check the code clang generated.
  build=${AEV_CLANG_BUILD_DIR:-$here/build-clang}
  cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 >/dev/null
  cmake --build "$build" -j"$(nproc)"
  ctest --test-dir "$build" -L unit --output-on-failure
  exit
fi

cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j"$(nproc)"

if [ "$mode" = test ]; then
  ctest --test-dir "$build" --output-on-failure
else
  mkdir -p "$here/out"
  "$build/aevsim" paper
  # The main job: the paper's car on UDDS and HWFET against the same car in
  # SUMO's grid town (libsumo, in this process), with the report.
  "$build/aevsim" compare --vehicle "$here/vehicles/paper-aev.xml" \
    --cycles udds,hwfet -c "$here/scenarios/grid/grid.sumocfg" \
    --outdir "$here/out/compare" --quiet
  echo "report: $here/out/compare/report.html (and report.md)"
fi
