#!/usr/bin/env bash
# test_valgrind.sh - aevsim under valgrind memcheck: no invalid read or write, no use
# of uninitialised values, no invalid free, and no definite or indirect leak, in
#   - aevsim cycle (UDDS, the paper vehicle), with a --trace file
#   - aevsim validate on the EPA training fixture, with its figure (PLplot/cairo)
#   - aevsim sumo on scenarios/grid to t = 600 s (157 vehicles departed, 108
#     arrived), backend traci: SUMO runs in its own process, not under valgrind, so
#     aevsim, the shim and the libtraci client are checked
#   - the same with backend libsumo: SUMO in this process, our code sharing the heap
#     with SUMO's, the run where a bug of ours could corrupt SUMO's memory; the two
#     runs must also write identical soc-trace.csv and vehicles.csv
#   - libsumo on scenarios/hilly to t = 300 s with the tiny-battery fixture and
#     --on-empty limp, --trace-period 10, --export-cycles: the slope subscription,
#     positions read only for samples, the limp / stranded / teleport events and the
#     per-vehicle speed histories
#   - libsumo and traci on scenarios/grid interrupted by SIGINT once soc-trace.csv
#     has 200 rows: the interrupted exit (status 130) must leak nothing of ours
#     either; the sanitized build cannot check it (LeakSanitizer's tracer crashes
#     at the exit of an interrupted run of either backend, tests/test_faults.sh),
#     so this is its leak check
#   - aevsim compare, small: UDDS only, scenarios/grid to t = 240 s (libsumo), trips
#     of 0.5 km and more counted (~20 vehicles), 100 bootstrap resamples, its report
#     and figures
# Every run must exit 0: valgrind's --error-exitcode=99 turns any reported error
# (including the leaks of --errors-for-leak-kinds=definite,indirect) into status 99.
# tests/valgrind.supp holds the suppressions, leaks only: fontconfig's caches and
# SUMO's own xerces/ICU transcoder leak, each pinned to the foreign library's frames,
# none to a frame of src/. "possibly lost" and "still reachable" are listed but are
# not errors (libsumo, glib and fontconfig keep process-long state).
#
# Usage: AEVSIM=/path/to/aevsim bash tests/test_valgrind.sh SOURCE_DIR SCRATCH_DIR
# Exits 77 (ctest: SKIP_RETURN_CODE 77) when valgrind is not installed or aevsim is an
# AddressSanitizer build. Skips the SUMO runs, with a note, when the build has no
# SUMO shim or sumo is missing. Each valgrind log is kept in SCRATCH_DIR/run/NAME.vg.
# VALGRIND_RUNS=LIST (comma-separated names: cycle, validate, sumo-traci,
# sumo-libsumo, sumo-events, sumo-sigint, sumo-sigint-traci, compare) runs only
# those. Takes ~1.7 min on
# the 2-core machine (cycle 2 s, validate 13 s, sumo-traci 13 s, sumo-libsumo 19 s,
# sumo-events 6 s, sumo-sigint 12 s, compare 26 s).
set -u

SRC=${1:?usage: test_valgrind.sh SOURCE_DIR SCRATCH_DIR}
TMP=${2:?usage: test_valgrind.sh SOURCE_DIR SCRATCH_DIR}
AEVSIM=${AEVSIM:?set AEVSIM to the aevsim binary}
. "$SRC/tests/lib.sh"

if ! command -v valgrind >/dev/null 2>&1; then
  echo "SKIP: valgrind is not installed (apt-get install valgrind)"
  exit 77
fi
# An AddressSanitizer build (AEV_SANITIZE) cannot run under valgrind.
if ldd "$AEVSIM" 2>/dev/null | grep -q 'libasan'; then
  echo "SKIP: $AEVSIM is built with AddressSanitizer (AEV_SANITIZE): valgrind cannot run it"
  exit 77
fi
prepare_sumo_run

SUPP=$SRC/tests/valgrind.supp
VEH=$SRC/vehicles/paper-aev.xml
GRID=$SRC/scenarios/grid/grid.sumocfg
HILLY=$SRC/scenarios/hilly/hilly.sumocfg
TINY=$SRC/tests/fixtures/tiny-battery-aev.xml
EPA=$SRC/tests/fixtures/epa-2022-bev-train.csv
OUT=$TMP/out
ERR=$TMP/err
# shellcheck disable=SC2054  # the commas are valgrind's own list syntax
VG_OPTS=(--tool=memcheck --error-exitcode=99 --leak-check=full
  --errors-for-leak-kinds=definite,indirect --suppressions="$SUPP" --track-fds=no
  --num-callers=40 --show-leak-kinds=definite,indirect)
# A valgrind run that hangs must not hang the suite (SUMO under memcheck is ~30x
# slower than natively).
if command -v timeout >/dev/null 2>&1; then
  TIMEOUT=("$(command -v timeout)" -k 10 600)
else
  TIMEOUT=()
fi

have_sumo=1
why_no_sumo=
SHIM=${AEVSIM_SUMO_SHIM:-$(dirname "$AEVSIM")/libaev_sumo.so}
if ! command -v sumo >/dev/null 2>&1; then
  have_sumo=0 why_no_sumo="sumo is not on PATH"
elif [ ! -e "$SHIM" ]; then
  have_sumo=0 why_no_sumo="no $SHIM (aevsim built without SUMO)"
fi

# libhwy (Highway 1.0.3; Debian's SUMO pulls it in through libjxl) runs RDTSCP in a
# static initializer when the shim is loaded. Valgrind decodes RDTSCP only when the
# CPU advertises it (cpuid), and some virtual machines, the project's 2-core one
# among them, hide the flag although the instruction works: memcheck then stops the
# run with SIGILL in hwy::platform::TimerResolution(). On such a CPU the SUMO runs
# preload a stub of that one function (returns 1; its only caller in a SUMO run is
# that initializer: nothing in SUMO or aevsim uses Highway's timers). This hides no
# error: it only lets valgrind run past an instruction it refuses to decode.
PRELOAD=()
if [ "$have_sumo" -eq 1 ] && ! grep -qw rdtscp /proc/cpuinfo &&
  ldd "$SHIM" 2>/dev/null | grep -q 'libhwy\.so'; then
  cat >"$TMP/hwy_stub.c" <<'CEOF'
#include <stdint.h>
/* hwy::platform::TimerResolution() */
uint64_t _ZN3hwy8platform15TimerResolutionEv(void) { return 1; }
CEOF
  if "${CC:-cc}" -shared -fPIC -o "$TMP/libhwy_stub.so" "$TMP/hwy_stub.c" 2>"$TMP/hwy_stub.err"; then
    PRELOAD=(env "LD_PRELOAD=$TMP/libhwy_stub.so")
    echo "# this CPU does not advertise RDTSCP: SUMO runs preload $TMP/libhwy_stub.so (see the script)"
  else
    fail "hwy stub" "this CPU hides RDTSCP and the stub of hwy::platform::TimerResolution() did not build with ${CC:-cc}: $(excerpt "$TMP/hwy_stub.err")"
    have_sumo=0 why_no_sumo="valgrind cannot run libhwy's initializer on this CPU without the stub"
  fi
fi

wanted() { [ -z "${VALGRIND_RUNS:-}" ] || case ",$VALGRIND_RUNS," in *",$1,"*) return 0 ;; *) return 1 ;; esac; }

# vg NAME ARGS...: aevsim ARGS under memcheck; the log in $TMP/NAME.vg. Passes when
# aevsim exits 0 (not 99: no error) and the log says "ERROR SUMMARY: 0 errors".
vg() {
  local name=$1 t0 t1 st summary pre=()
  shift
  wanted "$name" || return 0
  case $1 in sumo | compare) pre=(${PRELOAD[@]+"${PRELOAD[@]}"}) ;; esac
  t0=$(date +%s)
  ${TIMEOUT[@]+"${TIMEOUT[@]}"} ${pre[@]+"${pre[@]}"} valgrind "${VG_OPTS[@]}" --log-file="$TMP/$name.vg" \
    "$AEVSIM" "$@" >"$OUT" 2>"$ERR"
  st=$?
  t1=$(date +%s)
  cp "$OUT" "$TMP/$name.out"
  cp "$ERR" "$TMP/$name.err"
  summary=$(grep -h 'ERROR SUMMARY' "$TMP/$name.vg" | tail -n 1 | sed 's/^==[0-9]*== //')
  echo "# $name: $((t1 - t0)) s, exit $st; ${summary:-no summary}"
  grep -hE '== +((definitely|indirectly|possibly) lost|still reachable|suppressed): ' \
    "$TMP/$name.vg" | sed 's/^==[0-9]*== */#   /'
  if [ "$st" -eq 0 ] && printf '%s' "$summary" | grep -q 'ERROR SUMMARY: 0 errors'; then
    ok "$name: no memcheck error, no definite/indirect leak"
  elif [ "$st" -eq 99 ]; then
    fail "$name" "memcheck reported errors ($summary); the first ones from $TMP/$name.vg:"
    # the first three error records, whole (valgrind separates them by blank lines)
    awk '/^==[0-9]+== $/ {blank = 1; next}
         /^==[0-9]+== (Invalid|Conditional|Use of|Syscall|Mismatched|Source and|Argument|[0-9,]+ (\(|bytes))/ {n++; if (n > 3) exit}
         n >= 1 && n <= 3 {print}' "$TMP/$name.vg" | head -n 150
  elif grep -q 'Unrecognised instruction' "$TMP/$name.vg"; then
    fail "$name" "valgrind stopped at an instruction it cannot decode (exit $st):"
    grep -A4 'Unrecognised instruction' "$TMP/$name.vg" | head -n 5
  else
    fail "$name" "aevsim exited $st under valgrind ($summary); stderr: $(excerpt "$ERR")"
  fi
}

# vg_sigint NAME ROWS ARGS...: aevsim ARGS (a sumo run with --outdir NAME's dir)
# under memcheck, sent SIGINT once its soc-trace.csv has ROWS lines. Passes when it
# exits 130 (interrupted, and no memcheck error: an error would make it 99) and the
# log says "ERROR SUMMARY: 0 errors".
vg_sigint() {
  local name=$1 rows=$2 pid st summary i
  shift 2
  wanted "$name" || return 0
  ${PRELOAD[@]+"${PRELOAD[@]}"} valgrind "${VG_OPTS[@]}" --log-file="$TMP/$name.vg" \
    "$AEVSIM" "$@" --outdir "$TMP/$name" >"$OUT" 2>"$ERR" &
  pid=$!
  for ((i = 0; i < 3000; i++)); do
    kill -0 "$pid" 2>/dev/null || break
    [ -f "$TMP/$name/soc-trace.csv" ] && [ "$(wc -l <"$TMP/$name/soc-trace.csv")" -ge "$rows" ] && break
    sleep 0.1
  done
  kill -INT "$pid" 2>/dev/null
  wait "$pid"
  st=$?
  cp "$OUT" "$TMP/$name.out"
  cp "$ERR" "$TMP/$name.err"
  summary=$(grep -h 'ERROR SUMMARY' "$TMP/$name.vg" | tail -n 1 | sed 's/^==[0-9]*== //')
  echo "# $name: exit $st; ${summary:-no summary}"
  grep -hE '== +((definitely|indirectly|possibly) lost|still reachable|suppressed): ' \
    "$TMP/$name.vg" | sed 's/^==[0-9]*== */#   /'
  if [ "$st" -eq 130 ] && printf '%s' "$summary" | grep -q 'ERROR SUMMARY: 0 errors' &&
    grep -q 'interrupted at t =' "$ERR"; then
    ok "$name: interrupted (130), no memcheck error, no definite/indirect leak"
  elif [ "$st" -eq 99 ]; then
    fail "$name" "memcheck reported errors ($summary); see $TMP/$name.vg"
    awk '/^==[0-9]+== (Invalid|Conditional|Use of|Syscall|Mismatched|Source and|Argument|[0-9,]+ (\(|bytes))/ {n++; if (n > 3) exit}
         n >= 1 && n <= 3 {print}' "$TMP/$name.vg" | head -n 150
  else
    fail "$name" "aevsim exited $st under valgrind, not 130 ($summary); stderr: $(excerpt "$ERR")"
  fi
}

echo "# $(valgrind --version), suppressions $SUPP"

vg cycle cycle --vehicle "$VEH" --cycle udds --trace "$TMP/cycle-trace.csv"
vg validate validate --epa "$EPA" --outdir "$TMP/validate"
if [ "$have_sumo" -eq 1 ]; then
  vg sumo-traci sumo -c "$GRID" --vehicle "$VEH" --end 600 --backend traci \
    --outdir "$TMP/sumo-traci" --quiet --json
  vg sumo-libsumo sumo -c "$GRID" --vehicle "$VEH" --end 600 \
    --outdir "$TMP/sumo-libsumo" --quiet --json
  vg sumo-events sumo -c "$HILLY" --vehicle "$TINY" --on-empty limp --end 300 \
    --trace-period 10 --export-cycles "$TMP/sumo-events-cycles" \
    --outdir "$TMP/sumo-events" --quiet --json
  vg_sigint sumo-sigint 200 sumo -c "$GRID" --vehicle "$VEH" --end 600 --quiet
  vg_sigint sumo-sigint-traci 200 sumo -c "$GRID" --vehicle "$VEH" --end 600 \
    --backend traci --quiet
  vg compare compare --vehicle "$VEH" -c "$GRID" --cycles udds --end 240 \
    --min-trip-km 0.5 --bootstrap 100 --outdir "$TMP/compare" --quiet
  # the two backends under valgrind must still write the same rows
  if wanted sumo-traci && wanted sumo-libsumo && [ -f "$TMP/sumo-traci/vehicles.csv" ]; then
    if cmp -s "$TMP/sumo-traci/soc-trace.csv" "$TMP/sumo-libsumo/soc-trace.csv" &&
      cmp -s "$TMP/sumo-traci/vehicles.csv" "$TMP/sumo-libsumo/vehicles.csv"; then
      ok "sumo under valgrind: traci and libsumo write identical soc-trace.csv and vehicles.csv"
    else
      fail "sumo under valgrind" "traci and libsumo outputs differ"
    fi
  fi
else
  echo "# SUMO runs skipped: $why_no_sumo"
fi

finish
