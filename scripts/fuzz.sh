#!/usr/bin/env bash
# fuzz.sh - builds the libFuzzer targets of the loaders with clang-14 and runs
# each for a bounded time (docs/fuzzing.md). Never asks questions (CI has no
# stdin); installs clang-14 and the build dependencies when missing.
#
#   scripts/fuzz.sh            configure, build, fuzz every target
#
# Environment:
#   AEV_FUZZ_SECONDS    time per target, s (default 60; 0 runs the corpus once)
#   AEV_FUZZ_BUILD_DIR  build folder, relative to the repository unless
#                       absolute (default build-fuzz)
#   AEV_FUZZ_TARGETS    targets to run (default: vehicle_xml cycle_csv
#                       epa_csv table_csv)
#   AEV_FUZZ_JOBS       parallel compile jobs (default 2)
#
# Each target runs on a copy of its committed corpus (fuzz/corpus/TARGET and
# fuzz/regress/TARGET) in BUILD/fuzz-work/TARGET/corpus, which grows from run
# to run; the committed corpus is never modified. Exit status 0 when no target
# found anything, 1 when one crashed, leaked, hit a UB report, ran out of
# memory or timed out (each reproducer is printed), 2 for a setup error.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${AEV_FUZZ_BUILD_DIR:-build-fuzz}
case "$build" in /*) ;; *) build=$here/$build ;; esac
seconds=${AEV_FUZZ_SECONDS:-60}
jobs=${AEV_FUZZ_JOBS:-2}
read -r -a targets <<<"${AEV_FUZZ_TARGETS:-vehicle_xml cycle_csv epa_csv table_csv sumo_xml}"

case "$seconds" in
  '' | *[!0-9]*) echo "fuzz: AEV_FUZZ_SECONDS must be a whole number" >&2; exit 2 ;;
esac

# clang-14 with its libFuzzer runtime (libclang-rt-14-dev), llvm-symbolizer
# (llvm-14) for readable reports, and what the top-level CMakeLists.txt needs.
packages=(clang-14 libclang-rt-14-dev llvm-14 cmake pkg-config libxml2-dev
          libjansson-dev libplplot-dev)
. "$here/scripts/install-missing.sh"
install_missing fuzz "${packages[@]}"

echo "fuzz: building in $build" >&2
mkdir -p "$build"
CC=clang-14 CXX=clang++-14 cmake -S "$here" -B "$build" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAEV_FUZZ=ON -DAEV_BUILD_TESTS=OFF \
  >"$build/configure.log" 2>&1 || {
  cat "$build/configure.log" >&2
  exit 2
}
cmake --build "$build" -j"$jobs" --target aev_fuzz_all >/dev/null || {
  echo "fuzz: the build failed" >&2
  exit 2
}

symbolizer=$(command -v llvm-symbolizer-14 || command -v llvm-symbolizer || true)
[ -n "$symbolizer" ] && export ASAN_SYMBOLIZER_PATH="$symbolizer"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

# The longest input each format gets: vehicle files are a few kB, cycle and
# table files tens of kB.
max_len() {
  case "$1" in
    vehicle_xml) echo 16384 ;;
    *) echo 65536 ;;
  esac
}

failed=()
for t in "${targets[@]}"; do
  exe=$build/fuzz/fuzz_$t
  if [ ! -x "$exe" ] || [ ! -d "$here/fuzz/corpus/$t" ]; then
    echo "fuzz: unknown target '$t'" >&2
    exit 2
  fi
  work=$build/fuzz-work/$t
  rm -rf "$work/artifacts"
  mkdir -p "$work/corpus" "$work/artifacts"
  # The committed seeds and regressions join what earlier runs found.
  for f in "$here/fuzz/corpus/$t"/* "$here/fuzz/regress/$t"/*; do
    if [ -f "$f" ] && [ ! -e "$work/corpus/${f##*/}" ]; then
      cp "$f" "$work/corpus/"
    fi
  done
  if [ "$seconds" -eq 0 ]; then
    limit=(-runs=0)
  else
    limit=(-max_total_time="$seconds")
  fi
  echo "fuzz: $t for ${seconds} s ($(ls "$work/corpus" | wc -l) inputs)" >&2
  rc=0
  "$exe" "${limit[@]}" -timeout=10 -rss_limit_mb=2048 \
    -max_len="$(max_len "$t")" -dict="$here/fuzz/$t.dict" \
    -artifact_prefix="$work/artifacts/" -print_final_stats=1 \
    "$work/corpus" </dev/null >"$work/fuzz.log" 2>&1 || rc=$?
  found=("$work"/artifacts/*)
  [ -e "${found[0]}" ] || found=()
  if [ "$rc" -eq 0 ] && ((${#found[@]} == 0)); then
    grep -E '^(Done|stat::number_of_executed_units)' "$work/fuzz.log" |
      sed "s/^/fuzz: $t: /" >&2 || true
    continue
  fi
  failed+=("$t")
  echo "fuzz: $t FAILED (exit status $rc); the end of $work/fuzz.log:" >&2
  tail -n 60 "$work/fuzz.log" >&2
  for f in "${found[@]}"; do
    echo "fuzz: $t: reproducer $f" >&2
    echo "fuzz:   rerun:    $exe $f" >&2
    echo "fuzz:   minimize: $exe -minimize_crash=1 -runs=20000 $f" >&2
  done
done

if ((${#failed[@]})); then
  echo "fuzz: failures in ${failed[*]}: save each minimized reproducer as" \
    "fuzz/regress/TARGET/<what-it-triggers> and fix the loader" >&2
  exit 1
fi
echo "fuzz: no crash, leak or timeout in ${targets[*]}" >&2
