#!/usr/bin/env bash
# test_cli.sh - the aevsim command line end to end: help texts, exit codes,
# error messages, JSON output and traces.
#
# Usage: AEVSIM=/path/to/aevsim bash tests/test_cli.sh SOURCE_DIR SCRATCH_DIR
# Prints "ok - NAME" or "FAIL - NAME: WHY" per check, then "N passed, M failed";
# exits 1 if any check failed.
set -u

SRC=${1:?usage: test_cli.sh SOURCE_DIR SCRATCH_DIR}
TMP=${2:?usage: test_cli.sh SOURCE_DIR SCRATCH_DIR}
AEVSIM=${AEVSIM:?set AEVSIM to the aevsim binary}
VEH=$SRC/vehicles/paper-aev.xml
OUT=$TMP/out
ERR=$TMP/err
mkdir -p "$TMP" || exit 1
. "$SRC/tests/lib.sh"

# has NAME FILE TEXT...: FILE holds every TEXT.
has() {
  local name=$1 file=$2 text
  shift 2
  for text in "$@"; do
    if ! grep -qF -- "$text" "$file"; then
      fail "$name" "output lacks '$text': $(excerpt "$file")"
      return 1
    fi
  done
  ok "$name"
}

# json_ok FILE: FILE is one valid JSON document.
json_ok() { python3 -m json.tool "$1" >/dev/null 2>&1; }

# json_get FILE EXPR: prints EXPR evaluated with d = the parsed FILE.
json_get() {
  python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); print(eval(sys.argv[2]))' "$1" "$2"
}

# num_check EXPR: awk condition on numbers, e.g. "11.9 > 11 && 11.9 < 12".
num_check() { awk "BEGIN { exit !($1) }" </dev/null; }

# ---- help and version ----

run --version
if [ "$rc" -eq 0 ] && grep -qx "aevsim 0.1.0" "$OUT"; then
  ok "--version"
else
  fail "--version" "exit $rc, output: $(excerpt "$OUT")"
fi

run --help
if [ "$rc" -eq 0 ]; then
  has "top-level --help lists the commands" "$OUT" cycle range accel topspeed paper
else
  fail "top-level --help" "exit $rc"
fi

help_check() {
  local cmd=$1
  shift
  run "$cmd" --help
  if [ "$rc" -ne 0 ]; then
    fail "$cmd --help" "exit $rc; stderr: $(excerpt "$ERR")"
    return
  fi
  has "$cmd --help names its options" "$OUT" "Usage: aevsim $cmd" "$@" \
    --help default Example
}
help_check cycle --vehicle --cycle --driver --repeat --no-regen --dt --unit \
  --soc-start --trace --json udds
help_check range --vehicle --cycle --soc-start --soc-end --no-regen --driver \
  --dt --unit --trace --json
help_check accel --vehicle --to-kmh --dt --max-time --trace --json
help_check topspeed --vehicle --target-kmh --dt --time --trace --json
help_check paper --vehicle --dt --json

# Every option's help ends with its default or "(required)": a help text
# longer than the formatter's buffer once lost its end (the --bootstrap
# default of validate).
help_ok=1
for c in $(awk '/^Commands:/{on=1; next} /^$/{on=0} on{print $1}' <<<"$("$AEVSIM" --help 2>&1)"); do
  "$AEVSIM" "$c" --help >"$TMP/help.txt" 2>&1 || true
  n_opt=$(grep -cE '^  -' "$TMP/help.txt")
  n_def=$(tr '\n' ' ' <"$TMP/help.txt" | grep -oE '\(default: [^)]*\)|\(required\)' | wc -l)
  if [ "$n_opt" -lt 2 ] || [ "$n_def" -ne $((n_opt - 1)) ]; then
    help_ok=0
    echo "# $c --help: $n_opt options (with -h), $n_def defaults"
  fi
done
if [ "$help_ok" -eq 1 ]; then
  ok "every subcommand's --help gives each option's default (or required)"
else
  fail "--help defaults" "see above"
fi

run cycle -h
if [ "$rc" -eq 0 ] && grep -qF -- "--vehicle" "$OUT"; then
  ok "cycle -h"
else
  fail "cycle -h" "exit $rc"
fi

# ---- cycle ----

run cycle --vehicle "$VEH" --cycle udds
if [ "$rc" -eq 0 ]; then
  has "cycle udds text summary" "$OUT" distance "battery energy out" \
    "net consumption" "speed error" "EPA trace violations" "time limited"
else
  fail "cycle udds text summary" "exit $rc; stderr: $(excerpt "$ERR")"
fi

run cycle --vehicle "$VEH" --cycle udds --json
cp "$OUT" "$TMP/pi.json"
if [ "$rc" -ne 0 ]; then
  fail "cycle --json" "exit $rc; stderr: $(excerpt "$ERR")"
elif ! json_ok "$TMP/pi.json"; then
  fail "cycle --json" "not valid JSON: $(excerpt "$TMP/pi.json")"
else
  ok "cycle --json is valid JSON"
  km=$(json_get "$TMP/pi.json" 'd["distance_km"]')
  if num_check "$km > 11.99 * 0.99 && $km < 11.99 * 1.01"; then
    ok "cycle --json distance_km $km within 1 % of 11.99"
  else
    fail "cycle --json distance_km" "got '$km', want 11.99 +- 1 %"
  fi
  keys=$(json_get "$TMP/pi.json" 'all(k in d for k in ["vehicle", "cycle", "driver", "regen", "repeat", "dt_s", "cycle_distance_km", "duration_s", "cycles", "energy_out_kwh", "regen_in_kwh", "wh_per_km", "soc_start", "soc_end", "soc_min", "max_error_kmh", "max_error_pct", "rms_error_kmh", "rms_error_pct", "max_speed_kmh", "epa_violations", "epa_time_outside_s", "limited_share", "limit_time_s", "energy_j", "completed", "stopped_by_soc"])')
  if [ "$keys" = "True" ]; then
    ok "cycle --json has every summary field"
  else
    fail "cycle --json fields" "some are missing: $(excerpt "$TMP/pi.json")"
  fi
fi

run cycle --vehicle "$VEH" --cycle udds --trace "$TMP/udds.csv"
if [ "$rc" -ne 0 ]; then
  fail "cycle --trace" "exit $rc; stderr: $(excerpt "$ERR")"
else
  lines=$(wc -l <"$TMP/udds.csv")
  if ! head -n 1 "$TMP/udds.csv" | grep -q '^time_s,'; then
    fail "cycle --trace header" "$(head -n 1 "$TMP/udds.csv")"
  elif [ "$lines" -ne 13691 ]; then
    fail "cycle --trace rows" "$lines lines, want 13691 (header + 1369 s / 0.1 s)"
  else
    ok "cycle --trace writes a header and one row per step ($lines lines)"
  fi
fi

# A --trace that is a symbolic link: the file it names gets the trace, and
# the link stays a link (the whole-file rename goes to the target).
mkdir -p "$TMP/linkdir"
echo old >"$TMP/linkdir/target.csv"
ln -sf linkdir/target.csv "$TMP/link.csv"
run cycle --vehicle "$VEH" --cycle udds --dt 1 --trace "$TMP/link.csv"
if [ "$rc" -eq 0 ] && [ -L "$TMP/link.csv" ] &&
  [ "$(wc -l <"$TMP/linkdir/target.csv")" -eq 1370 ] &&
  [ ! -e "$TMP/linkdir/target.csv.tmp" ] && [ ! -e "$TMP/link.csv.tmp" ]; then
  ok "cycle --trace through a symbolic link writes the file it names, the link stays"
else
  fail "cycle --trace through a symbolic link" "exit $rc; $(ls -l "$TMP/link.csv" "$TMP/linkdir" 2>&1 | tr '\n' ' ')"
fi

run cycle --vehicle "$VEH" --cycle udds --dt 0.5 --unit kmh
if [ "$rc" -eq 0 ] && grep -qF "warning: --unit applies to CSV cycle files; the built-in cycle 'udds' is used as it is" "$ERR"; then
  ok "cycle --cycle udds --unit kmh: warns that --unit is for CSV files"
else
  fail "--unit with a built-in cycle" "exit $rc: $(excerpt "$ERR")"
fi

# Resampling keeps whole steps: a tail shorter than --dt is warned about.
printf 'time_s,speed_mps\n0,0\n1,2\n2.5,0\n' >"$TMP/tail.csv"
run cycle --vehicle "$VEH" --cycle "$TMP/tail.csv" --dt 1 --driver exact
if [ "$rc" -eq 0 ] && grep -qF "warning: the last 0.5 s of cycle '$TMP/tail.csv' (from 2 to 2.5 s) are shorter than --dt 1" "$ERR"; then
  ok "cycle: a 0.5 s tail shorter than --dt 1 is warned about"
else
  fail "cycle tail warning" "exit $rc: $(excerpt "$ERR")"
fi
run cycle --vehicle "$VEH" --cycle udds --dt 0.5 --driver exact
if grep -qF "warning: the last" "$ERR"; then
  fail "udds at --dt 0.5: no tail warning" "$(excerpt "$ERR")"
else
  ok "udds at --dt 0.5 (a divisor of 1369 s): no tail warning"
fi

# --trace -: stdout is the CSV alone (a tool can read it), the summary goes
# to stderr.
for sub in "cycle --cycle udds" "range --cycle udds" "accel" "topspeed --time 30"; do
  # shellcheck disable=SC2086
  run $sub --vehicle "$VEH" --dt 0.5 --trace -
  if [ "$rc" -eq 0 ] && head -1 "$OUT" | grep -q '^time_s,' &&
    awk -F, 'NR == 1 { n = NF } NF != n { exit 1 }' "$OUT" &&
    grep -qF "aevsim ${sub%% *}: paper-aev" "$ERR" && ! grep -qF "aevsim ${sub%% *}:" "$OUT"; then
    ok "${sub%% *} --trace -: stdout is the CSV alone, the summary on stderr"
  else
    fail "${sub%% *} --trace -" "exit $rc: $(excerpt "$ERR") $(tail -c 300 "$OUT")"
  fi
done

run cycle --vehicle "$VEH" --cycle udds --driver exact --json
if [ "$rc" -ne 0 ] || ! json_ok "$OUT"; then
  fail "cycle --driver exact" "exit $rc: $(excerpt "$ERR")"
else
  exact=$(json_get "$OUT" 'd["max_error_kmh"]')
  pi=$(json_get "$TMP/pi.json" 'd["max_error_kmh"]')
  if num_check "$exact <= $pi"; then
    ok "exact driver max error $exact <= PI driver's $pi km/h"
  else
    fail "exact driver max error" "$exact km/h > PI driver's $pi km/h"
  fi
fi

run cycle --vehicle "$VEH" --cycle udds --no-regen --repeat 2 --dt 0.5 --json
if [ "$rc" -eq 0 ] && json_ok "$OUT" &&
  [ "$(json_get "$OUT" 'd["regen"] is False and d["repeat"] == 2 and d["regen_in_kwh"] == 0')" = True ]; then
  ok "cycle --no-regen --repeat 2"
else
  fail "cycle --no-regen --repeat 2" "exit $rc: $(excerpt "$OUT")"
fi

# ---- usage errors (exit 2) ----

expect "missing --vehicle" 2 "--vehicle" "Try 'aevsim cycle --help'" \
  -- cycle --cycle udds
expect "missing --cycle" 2 "--cycle" -- cycle --vehicle "$VEH"
expect "unknown option" 2 "--frobnicate" "Try 'aevsim cycle --help'" \
  -- cycle --vehicle "$VEH" --cycle udds --frobnicate
expect "bad --dt abc" 2 "--dt" "abc" -- cycle --vehicle "$VEH" --cycle udds --dt abc
expect "--dt 0" 2 "--dt" -- cycle --vehicle "$VEH" --cycle udds --dt 0
expect "--dt 2" 2 "--dt" -- cycle --vehicle "$VEH" --cycle udds --dt 2
expect "--dt 0.1x" 2 "--dt" -- cycle --vehicle "$VEH" --cycle udds --dt 0.1x
expect "--repeat 0" 2 "--repeat" -- cycle --vehicle "$VEH" --cycle udds --repeat 0
expect "--soc-start 1.5" 2 "--soc-start" \
  -- cycle --vehicle "$VEH" --cycle udds --soc-start 1.5
expect "--driver bogus" 2 "--driver" -- cycle --vehicle "$VEH" --cycle udds --driver bogus
expect "--unit bogus" 2 "--unit" -- cycle --vehicle "$VEH" --cycle udds --unit furlongs
expect "--trace - with --json" 2 "--json" \
  -- cycle --vehicle "$VEH" --cycle udds --trace - --json
expect "unexpected argument" 2 "extra" -- cycle --vehicle "$VEH" --cycle udds extra
expect "unknown command" 2 "frobnicate" -- frobnicate
expect "no command" 2 "aevsim" --
expect "range --soc-end >= --soc-start" 2 "--soc-end" \
  -- range --vehicle "$VEH" --soc-start 0.5 --soc-end 0.6
expect "range --soc-end = --soc-start" 2 "--soc-end" \
  -- range --vehicle "$VEH" --soc-start 0.5 --soc-end 0.5
expect "accel --to-kmh -5" 2 "--to-kmh" -- accel --vehicle "$VEH" --to-kmh -5
expect "topspeed --time 0" 2 "--time" -- topspeed --vehicle "$VEH" --time 0

# ---- input errors (exit 3) ----

expect "unknown cycle name" 3 "nosuchcycle" \
  -- cycle --vehicle "$VEH" --cycle nosuchcycle
expect "nonexistent cycle file" 3 "$TMP/missing.csv" \
  -- cycle --vehicle "$VEH" --cycle "$TMP/missing.csv"
expect "nonexistent vehicle file" 3 "$TMP/missing.xml" \
  -- cycle --vehicle "$TMP/missing.xml" --cycle udds

sed 's/mass_kg="[^"]*"/mass_kg="-1549"/' "$VEH" >"$TMP/neg-mass.xml"
if expect "vehicle with a negative mass" 3 "neg-mass.xml" "<body>" "mass_kg" \
  -- cycle --vehicle "$TMP/neg-mass.xml" --cycle udds; then
  if grep -qE 'neg-mass\.xml:[0-9]+:' "$ERR"; then
    ok "negative mass message names the line"
  else
    fail "negative mass message names the line" "$(excerpt "$ERR")"
  fi
fi

printf 'this is not XML\n' >"$TMP/not-xml.xml"
expect "vehicle file that is not XML" 3 "not-xml.xml" \
  -- cycle --vehicle "$TMP/not-xml.xml" --cycle udds

printf 'time,speed\n0,0\n1,fast\n2,3\n3,0\n' >"$TMP/bad-speed.csv"
expect "cycle CSV with a non-numeric speed" 3 "bad-speed.csv:3" \
  -- cycle --vehicle "$VEH" --cycle "$TMP/bad-speed.csv"

printf 'time,speed\n0,0\n10,36\n20,36\n30,0\n' >"$TMP/kmh.csv"
run cycle --vehicle "$VEH" --cycle "$TMP/kmh.csv" --unit kmh --json
if [ "$rc" -eq 0 ] && json_ok "$OUT" &&
  num_check "$(json_get "$OUT" 'd["cycle_distance_km"]') > 0.199 && $(json_get "$OUT" 'd["cycle_distance_km"]') < 0.201"; then
  ok "cycle CSV in km/h (0.2 km)"
else
  fail "cycle CSV in km/h" "exit $rc: $(excerpt "$OUT") $(excerpt "$ERR")"
fi

# ---- run failures ----

run cycle --vehicle "$VEH" --cycle udds --trace /nonexistent/dir/t.csv
if { [ "$rc" -eq 1 ] || [ "$rc" -eq 3 ]; } && grep -qF /nonexistent/dir/t.csv "$ERR"; then
  ok "unwritable trace path (exit $rc)"
else
  fail "unwritable trace path" "exit $rc; stderr: $(excerpt "$ERR")"
fi

if [ -w /dev/full ]; then
  run cycle --vehicle "$VEH" --cycle udds --trace /dev/full
  if [ "$rc" -eq 1 ] && grep -qF INCOMPLETE "$OUT" && grep -qF /dev/full "$ERR"; then
    ok "trace write error: exit 1, summary marked INCOMPLETE"
  else
    fail "trace write error" "exit $rc: $(excerpt "$OUT") $(excerpt "$ERR")"
  fi
  # Written in place: a temporary file renamed over it would replace the
  # device (as root).
  if [ -c /dev/full ]; then ok "trace to /dev/full: the device is still a device"; else
    fail "trace to /dev/full" "/dev/full is no longer a character device"; fi
fi

# ---- range, accel, topspeed, paper ----

run range --vehicle "$VEH" --soc-start 0.9 --soc-end 0.85 --dt 0.5
if [ "$rc" -ne 0 ]; then
  fail "range" "exit $rc; stderr: $(excerpt "$ERR")"
else
  km=$(awk '$1 == "range" { print $2 }' "$OUT")
  if [ -n "$km" ] && num_check "$km > 0"; then
    ok "range 0.9 -> 0.85: $km km"
  else
    fail "range" "no positive range in: $(excerpt "$OUT")"
  fi
fi

run range --vehicle "$VEH" --soc-start 0.9 --soc-end 0.85 --dt 0.5 --json
if [ "$rc" -eq 0 ] && json_ok "$OUT" &&
  [ "$(json_get "$OUT" 'd["range_km"] > 0 and d["stopped_by_soc"] and abs(d["soc_end"] - 0.85) < 1e-3 and "whole_cycles" in d')" = True ]; then
  ok "range --json"
else
  fail "range --json" "exit $rc: $(excerpt "$OUT")"
fi

run accel --vehicle "$VEH" --to-kmh 50
if [ "$rc" -eq 0 ] && grep -qE 'time to 50 km/h +[0-9.]+ s' "$OUT"; then
  ok "accel --to-kmh 50 prints a time"
else
  fail "accel --to-kmh 50" "exit $rc: $(excerpt "$OUT") $(excerpt "$ERR")"
fi

expect "accel not reached" 1 "not reached" \
  -- accel --vehicle "$VEH" --to-kmh 100 --max-time 2
# --max-time bounds the run: 100 km/h comes at 16.15 s, so not within 16.1.
expect "accel --max-time 16.1" 1 "100 km/h not reached within 16.1 s" \
  -- accel --vehicle "$VEH" --max-time 16.1
# Time, distance and energy are all at the crossing within the step: at
# dt 1 s they stay within 1 % of dt 0.01 (the distance had been the step
# end's, 10 % high).
run accel --vehicle "$VEH" --dt 0.01 --json
fine=$(json_get "$OUT" '(d["time_s"], d["distance_m"], d["energy_kwh"])')
run accel --vehicle "$VEH" --dt 1 --json
coarse=$(json_get "$OUT" '(d["time_s"], d["distance_m"], d["energy_kwh"])')
if python3 -c 'import sys; f = eval(sys.argv[1]); c = eval(sys.argv[2]); sys.exit(not all(abs(a / b - 1) < 0.01 for a, b in zip(c, f)))' "$fine" "$coarse"; then
  ok "accel at dt 1 s: time, distance and energy within 1 % of dt 0.01 s ($coarse vs $fine)"
else
  fail "accel crossing" "dt 1: $coarse; dt 0.01: $fine"
fi

# A cycle whose battery reaches its floor says its figures are not the
# cycle's (it had exited 0 with 0.63 of 11.99 km driven, and no word).
run cycle --vehicle "$SRC/tests/fixtures/tiny-battery-aev.xml" --cycle udds --json
if [ "$rc" -eq 0 ] && [ "$(json_get "$OUT" 'd["reached_soc_floor"]')" = True ] &&
  tr '\n' ' ' <"$ERR" | grep -qF "so these are not the cycle's figures"; then
  ok "cycle to the SoC floor: warned, reached_soc_floor in --json"
else
  fail "cycle to the SoC floor" "exit $rc: $(excerpt "$ERR")"
fi

# range gives up at once when the floor is out of reach (it ran the whole
# repeat count, hours for a long cycle): a cycle that does not drain, one
# that charges, a car too heavy to move.
printf 'time_s,speed_mps\n0,0\n100000,0\n' >"$TMP/idle.csv"
printf 'time_s,speed_mps,grade\n0,10,-0.05\n100,10,-0.05\n' >"$TMP/downhill.csv"
expect "range, a cycle that does not drain" 1 \
  "the SoC floor 0.1000 is out of reach: cycle 1 did not change the SoC" \
  -- range --vehicle "$VEH" --cycle "$TMP/idle.csv" --dt 1 --driver exact
expect "range, a cycle that charges" 1 \
  "out of reach: cycle 1 raised the SoC by" "(the cycle charges the battery)" \
  -- range --vehicle "$VEH" --cycle "$TMP/downhill.csv"
run range --vehicle "$VEH" --set body.mass_kg=1e9 --json
if [ "$rc" -eq 1 ] && json_ok "$OUT" &&
  [ "$(json_get "$OUT" '(d["reached_floor"], d["floor_out_of_reach"], d["cycles"])')" = "(False, True, 1.0)" ]; then
  ok "range, a car that cannot move: stops after one cycle, JSON says floor_out_of_reach"
else
  fail "range, immovable car" "exit $rc: $(excerpt "$OUT") $(excerpt "$ERR")"
fi
# A tiny SoC drop that still reaches the floor well within the cap runs on.
run range --vehicle "$VEH" --cycle "$TMP/idle.csv" --dt 1 --driver exact --set auxiliary.power_w=2000 --json
if [ "$rc" -eq 0 ] && [ "$(json_get "$OUT" 'd["reached_floor"]')" = True ]; then
  ok "range, 2 kW idle: the floor is reached after $(json_get "$OUT" 'round(d["cycles"], 2)') cycles"
else
  fail "range, 2 kW idle" "exit $rc: $(excerpt "$OUT") $(excerpt "$ERR")"
fi

# A step below 1 ms gets the decimals its times need (3 had printed 10
# rows per time at dt 0.0001, and the trace could not be read back).
run accel --vehicle "$VEH" --dt 0.0001 --max-time 0.1 --trace "$TMP/fine.csv"
if [ "$(tail -n +2 "$TMP/fine.csv" | cut -d, -f1 | sort -u | wc -l)" = 1000 ] &&
  [ "$(sed -n 2p "$TMP/fine.csv" | cut -d, -f1)" = 0.0001 ]; then
  ok "trace at dt 0.0001: 1000 rows, 1000 distinct times, 4 decimals"
else
  fail "trace at dt 0.0001" "$(cut -d, -f1 "$TMP/fine.csv" | head -4 | tr '\n' ' ')"
fi

run accel --vehicle "$VEH" --to-kmh 50 --dt 0.5 --trace "$TMP/accel.csv" --json
if [ "$rc" -eq 0 ] && json_ok "$OUT" && head -n 1 "$TMP/accel.csv" | grep -q '^time_s,'; then
  ok "accel --json --trace"
else
  fail "accel --json --trace" "exit $rc: $(excerpt "$OUT")"
fi

run topspeed --vehicle "$VEH" --time 60 --dt 0.5
if [ "$rc" -eq 0 ] && grep -qF "top speed" "$OUT"; then
  ok "topspeed --time 60"
else
  fail "topspeed --time 60" "exit $rc: $(excerpt "$OUT") $(excerpt "$ERR")"
fi

# A run too short to find the top speed says so (it had printed the speed
# reached after 5 s, 34 km/h, as the top speed, "first within 1 %").
run topspeed --vehicle "$VEH" --time 5 --json
if [ "$rc" -eq 0 ] && [ "$(json_get "$OUT" 'd["settled"]')" = False ] &&
  tr '\n' ' ' <"$ERR" | grep -qF "is where it got to, not the top speed"; then
  ok "topspeed --time 5: not settled, with a warning"
else
  fail "topspeed --time 5" "exit $rc: $(excerpt "$OUT") $(excerpt "$ERR")"
fi
run topspeed --vehicle "$VEH" --time 300 --json
if [ "$rc" -eq 0 ] && [ "$(json_get "$OUT" 'd["settled"]')" = True ] && ! grep -q warning "$ERR"; then
  ok "topspeed --time 300: settled, no warning"
else
  fail "topspeed --time 300" "exit $rc: $(excerpt "$OUT") $(excerpt "$ERR")"
fi

run paper --json --dt 0.5
if [ "$rc" -ne 0 ]; then
  fail "paper --json" "exit $rc; stderr: $(excerpt "$ERR")"
elif ! json_ok "$OUT"; then
  fail "paper --json" "not valid JSON: $(excerpt "$OUT")"
else
  n=$(json_get "$OUT" 'len(d["rows"])')
  if [ "$n" = 10 ]; then
    ok "paper --json has 10 rows"
  else
    fail "paper --json rows" "$n rows, want 10"
  fi
  if [ "$(json_get "$OUT" 'all(k in d for k in ["tracking", "range_regen", "range_noregen"])')" = True ]; then
    ok "paper --json has the run summaries"
  else
    fail "paper --json summaries" "missing tracking/range_regen/range_noregen"
  fi
fi

# A pack too large to empty in the range runs' 1000 UDDS repeats has no
# range: "not reached" (null in JSON), not the distance at the cap.
run paper --json --dt 0.5 --set battery.capacity_ah=100000
if [ "$rc" -eq 0 ] && [ "$(json_get "$OUT" '[r["ours"] for r in d["rows"] if r["key"] in ("range_regen_cycles", "range_regen_km", "range_noregen_km", "regen_gain_pct")]')" = "[None, None, None, None]" ]; then
  ok "paper: a range not reached in 1000 cycles is null, not the capped distance"
else
  fail "paper capped range" "exit $rc: $(excerpt "$OUT")"
fi

# The paper's range rows are from SoC 0.9 to 0.1: another window is named,
# and the paper's own vehicle gets no such warning.
run paper --dt 0.5 --set battery.soc_min=0.2
if [ "$rc" -eq 0 ] && grep -qF "warning: the paper's range figures are from SoC 0.9 down to 0.1; this vehicle runs from 0.9 down to 0.2" "$ERR"; then
  ok "paper warns when the vehicle's SoC window is not the paper's"
else
  fail "paper SoC window warning" "exit $rc: $(excerpt "$ERR")"
fi
run paper --dt 0.5
if [ "$rc" -eq 0 ] && ! grep -qF "SoC 0.9 down to" "$ERR"; then
  ok "paper: no SoC window warning for the paper's window"
else
  fail "paper SoC window, paper vehicle" "exit $rc: $(excerpt "$ERR")"
fi

# --set overrides: applied in order, validated like the file, errors named.
run accel --vehicle "$VEH" --json --set motor.max_torque_nm=430 --set motor.max_power_w=100000
t=$(json_get "$OUT" 'd["time_s"]' 2>/dev/null)
if [ "$rc" -eq 0 ] && num_check "$t < 10.0 && $t > 9.0"; then
  ok "--set raises torque and power (0-100 in $t s)"
else
  fail "--set torque and power" "exit $rc, time '$t': $(excerpt "$ERR")"
fi
expect "--set negative mass" 2 "--set body.mass_kg=-5" "body.mass_kg" "must be > 0" \
  -- cycle --vehicle "$VEH" --cycle udds --set body.mass_kg=-5
expect "--set unknown key" 2 "unknown parameter 'body.mas_kg'" \
  -- cycle --vehicle "$VEH" --cycle udds --set body.mas_kg=1500
expect "--set without =" 2 "expected KEY=VALUE" \
  -- cycle --vehicle "$VEH" --cycle udds --set body.mass_kg
expect "--set cross-field" 2 "motor.rated_speed_rpm" "motor.max_speed_rpm" \
  -- cycle --vehicle "$VEH" --cycle udds --set motor.rated_speed_rpm=9000

# The PI driver warns when the step is beyond its stability limit.
run cycle --vehicle "$VEH" --cycle udds --dt 0.5
if [ "$rc" -eq 0 ] && grep -qF "stability limit" "$ERR"; then
  ok "PI driver warns at dt 0.5"
else
  fail "PI dt warning" "exit $rc; stderr: $(excerpt "$ERR")"
fi
run cycle --vehicle "$VEH" --cycle udds --dt 0.5 --driver exact
if [ "$rc" -eq 0 ] && ! grep -qF "stability limit" "$ERR"; then
  ok "exact driver does not warn at dt 0.5"
else
  fail "exact driver warning" "exit $rc; stderr: $(excerpt "$ERR")"
fi
# Every shipped vehicle's PI driver is stable at the default step (the
# generic EPA car's kp 3 was not, and read +19 % on UDDS).
for v in "$SRC"/vehicles/*.xml; do
  run cycle --vehicle "$v" --cycle udds
  if [ "$rc" -eq 0 ] && ! grep -qF "stability limit" "$ERR"; then
    ok "$(basename "$v"): PI driver stable at the default dt"
  else
    fail "$(basename "$v") PI stability" "exit $rc; stderr: $(excerpt "$ERR")"
  fi
done

expect "paper with a bad vehicle" 3 "neg-mass.xml" \
  -- paper --vehicle "$TMP/neg-mass.xml" --dt 0.5

# ---- aevsim validate (the EPA test car list) ----

# A copy of ../shared/validation/epa-2022-bev-train.csv (public EPA data), so
# that a clone alone runs the tests.
EPA="$SRC/tests/fixtures/epa-2022-bev-train.csv"
expect "validate without --epa" 2 "--epa" -- validate
expect "validate, missing file" 3 "$TMP/none.csv" "cannot open" \
  -- validate --epa "$TMP/none.csv"
expect "validate, unknown baseline" 2 "--baseline" "constant-efficiency" \
  -- validate --epa "$EPA" --baseline linear
printf 'make,model\nA,B\n' >"$TMP/short-epa.csv"
expect "validate, missing column" 3 "short-epa.csv" "missing required column" \
  -- validate --epa "$TMP/short-epa.csv"
expect "validate, assumptions without a loss model" 3 "loss_model" \
  -- validate --epa "$EPA" --assumptions "$VEH"
if [ -f "$EPA" ]; then
  cp "$EPA" "$TMP/epa-src.csv"
  run validate --epa "$EPA" --baseline constant-efficiency --json --outdir "$TMP/val1"
  cp "$OUT" "$TMP/val1.json"
  run validate --epa "$EPA" --baseline constant-efficiency --json --outdir "$TMP/val2"
  # The JSON names the outdir's reread.csv; all else must be identical.
  if [ "$rc" -eq 0 ] && python3 -c '
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert a.pop("reread").endswith("/val1/reread.csv")
assert b.pop("reread").endswith("/val2/reread.csv")
assert a == b
' "$TMP/val1.json" "$OUT" &&
    cmp -s "$TMP/val1/validation.csv" "$TMP/val2/validation.csv" &&
    cmp -s "$TMP/val1/reread.csv" "$TMP/val2/reread.csv"; then
    ok "validate: deterministic (JSON, validation.csv and reread.csv identical over two runs)"
  else
    fail "validate determinism" "exit $rc: $(excerpt "$ERR")"
  fi
  if python3 - "$TMP/val1.json" <<'PY'; then
import json, sys
d = json.load(open(sys.argv[1]))
v = d["vehicles"]
bad = [x for x in v if x["data_error"]]
assert d["rows"] == 56 and d["clean"] == 43 and len(bad) == 13, (d["rows"], d["clean"])
assert all(x["reason"] for x in bad)
for x in v:
    for c in ("udds", "hwfet"):
        p, m, e = x[c + "_predicted"], x[c + "_measured"], x[c + "_error_pct"]
        assert abs(100 * (p - m) / m - e) < 1e-6 * max(1, abs(e)), x
assert d["abs_error"]["udds"]["rows"] == 43
PY
    ok "validate: 56 rows, 13 data errors with reasons, errors = 100 (pred - meas) / meas"
  else
    fail "validate JSON" "see above"
  fi
  # The rows whose "MPGe" are kWh/100 mi, re-derived into a file of their
  # own, which validate predicts like any other; the Kona and Niro rows stay
  # data errors there (37 and 38 hp cannot drive UDDS).
  RR="$TMP/val1/reread.csv"
  if [ -f "$RR" ] && python3 - "$TMP/val1.json" "$RR" <<'PY'; then
import csv, json, sys
d = json.load(open(sys.argv[1]))
assert d["reread"].endswith("reread.csv") and d["reread_rows"] == 12, d.get("reread")
lines = open(sys.argv[2]).read().splitlines()
assert lines[0].startswith("# aevsim validate: the rows of "), lines[0]
rows = list(csv.DictReader(l for l in lines if not l.startswith("#")))
assert [int(r["source_line"]) for r in rows] == [33] + list(range(36, 47)), rows
src = list(csv.DictReader(open(sys.argv[2].replace("/val1/reread.csv", "/epa-src.csv"))))
for r in rows:
    o = src[int(r["source_line"]) - 2]
    for c in ("udds", "hwfet"):
        wh = float(r[c + "_wh_per_mi_ac"])
        assert abs(wh - 10 * float(o[c + "_mpge_unadj"])) < 0.051, (r, o)
        assert abs(float(r[c + "_mpge_unadj"]) * wh - 33705) < 0.05 * wh, r
    for k in ("rated_hp", "etw_lb", "target_a_lbf", "target_c_lbf_per_mph2"):
        assert float(r[k]) == float(o[k]), (k, r, o)
PY
    ok "validate: reread.csv, 12 kWh/100 mi rows re-derived"
  else
    fail "validate reread.csv" "see above"
  fi
  run validate --epa "$RR" --train "$EPA" --json
  if [ "$rc" -eq 0 ] && python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
bad = [x["line"] for x in d["vehicles"] if x["data_error"]]
assert d["rows"] == 12 and d["clean"] == 10 and bad == [6, 15], (d["clean"], bad)
assert all("rated_hp" in x["reason"] for x in d["vehicles"] if x["data_error"])
' "$OUT"; then
    ok "validate --epa reread.csv: 10 clean rows predicted, Kona and Niro flagged for rated_hp"
  else
    fail "validate reread prediction" "exit $rc: $(excerpt "$ERR")"
  fi
  # A rerun into the same --outdir that writes no reread.csv and no plot
  # removes the earlier run's, which would contradict its validation.csv.
  run validate --epa "$EPA" --outdir "$TMP/val-stale"
  run validate --epa "$RR" --train "$EPA" --outdir "$TMP/val-stale" --no-plots
  if [ "$rc" -eq 0 ] && [ -f "$TMP/val-stale/validation.csv" ] &&
    [ ! -e "$TMP/val-stale/reread.csv" ] && [ ! -e "$TMP/val-stale/validation.png" ] &&
    [ ! -e "$TMP/val-stale/validation.svg" ]; then
    ok "validate: a rerun into the same --outdir leaves no stale reread.csv or plot"
  else
    fail "validate stale outputs" "exit $rc; $(ls "$TMP/val-stale" | tr '\n' ' ')"
  fi
  # Text that is not UTF-8 (a Windows-1252 make and model) stays in the
  # JSON, as U+FFFD, instead of the keys going missing.
  printf '%s\n%s\n' "$(head -1 "$EPA")" \
    "$(printf 'Citro\353n,\212-C4,1,0,2-Wheel Drive Front,134,3500,23.0,0.20,0.0143,214,178,157.5,189.4')" \
    >"$TMP/epa-cp1252.csv"
  run validate --epa "$TMP/epa-cp1252.csv" --json
  if [ "$rc" -eq 0 ] && python3 -c '
import json, sys
d = json.load(open(sys.argv[1], encoding="utf-8"))
v = d["vehicles"][0]
assert v["make"] == "Citro\ufffdn" and v["model"] == "\ufffd-C4", v
' "$OUT"; then
    ok "validate --json: a Windows-1252 make and model kept as U+FFFD"
  else
    fail "validate --json non-UTF-8" "exit $rc: $(excerpt "$ERR")"
  fi
  # Rows with values that cannot be used are refused one by one: the others
  # are still predicted (the same figures as alone), written and summarised;
  # stderr names each refused row, and the exit status is 3.
  good='"Lucid USA, Inc",Lucid Air Dream P,2022111,0,All Wheel Drive,1111,5500,34.190,0.13310,0.014440,155.4,152.6,216.9,220.9'
  printf '%s\n%s\n' "$(head -1 "$EPA")" "$good" >"$TMP/epa-good1.csv"
  printf '%s\n%s\n%s\n%s\n' "$(head -1 "$EPA")" \
    '"Lucid USA, Inc",Lucid Air Dream R,2022112,0,All Wheel Drive,,5500,34.190,0.13310,0.014440,155.4,152.6,216.9,220.9' \
    "$good" \
    '"Lucid USA, Inc",Lucid Air Dream S,2022113,0,Hovercraft,1111,5500,34.190,0.13310,0.014440,155.4,152.6,216.9,220.9' \
    >"$TMP/epa-refused.csv"
  run validate --epa "$TMP/epa-good1.csv" --json
  cp "$OUT" "$TMP/epa-good1.json"
  run validate --epa "$TMP/epa-refused.csv" --json --outdir "$TMP/val-refused" --no-plots
  if [ "$rc" -eq 3 ] && grep -qF "epa-refused.csv:2: column 'rated_hp': empty, a value is required" "$ERR" &&
    grep -qF "epa-refused.csv:4: column 'drive': 'Hovercraft' is not a drive layout" "$ERR" &&
    grep -qF "2 of 3 rows refused (input errors)" "$ERR" && python3 -c '
import csv, json, sys
d = json.load(open(sys.argv[1]))
one = json.load(open(sys.argv[2]))["vehicles"][0]
v = d["vehicles"]
assert d["rows"] == 3 and d["clean"] == 1 and d["input_errors"] == 2, d
assert [x["input_error"] for x in v] == [True, False, True], v
assert v[0]["udds_predicted"] is None and "rated_hp" in v[0]["reason"], v[0]
assert v[1]["udds_predicted"] == one["udds_predicted"], (v[1], one)
assert v[1]["hwfet_predicted"] == one["hwfet_predicted"], (v[1], one)
assert d["abs_error"]["udds"]["median_pct"] == abs(one["udds_error_pct"]), d
rows = list(csv.DictReader(open(sys.argv[3])))
assert [r["input_error"] for r in rows] == ["1", "0", "1"], rows
assert "Hovercraft" in rows[2]["reason"] and rows[2]["udds_predicted_wh_per_mi"] == "", rows[2]
' "$OUT" "$TMP/epa-good1.json" "$TMP/val-refused/validation.csv"; then
    ok "validate: two refused rows (empty rated_hp, unknown drive) are named, exit 3; the third is predicted as alone"
  else
    fail "validate refused rows" "exit $rc: $(excerpt "$ERR") $(excerpt "$OUT")"
  fi
  # A car too weak for the cycle (10 hp, 50,000 lb) is a data error of the
  # list, with its reason, not a failure.
  printf '%s\n%s\n' "$(head -1 "$EPA")" \
    '"Lucid USA, Inc",Lucid Air Dream P,2022111,0,All Wheel Drive,10,50000,1000,10,1,,,,' \
    >"$TMP/epa-weak.csv"
  run validate --epa "$TMP/epa-weak.csv" --no-plots
  if [ "$rc" -eq 0 ] && grep -q "0 clean, 1 data errors" "$OUT" &&
    grep -q "rated_hp: 10 hp (7.5 kW) is less than the" "$OUT"; then
    ok "validate: a 10 hp, 50,000 lb row is a data error naming rated_hp"
  else
    fail "validate weak row" "exit $rc: $(excerpt "$OUT") $(excerpt "$ERR")"
  fi
  # A row that gives only its MPGe is measured by 33,705 / MPGe (the
  # detector judges it so); a row with neither figure for a cycle is
  # predicted but not compared, out of the fit and the baseline (before,
  # its NaN reached both: the fit moved and the baseline's efficiencies
  # were nan).
  { head -1 "$EPA"; sed -n '2,5p;22,24p' "$EPA"
    echo '"Lucid USA, Inc",Lucid Air Dream P,2022111,0,All Wheel Drive,1111,5500,34.190,0.13310,0.014440,155.4,152.6,,'
    echo '"Lucid USA, Inc",Lucid Air Dream P,2022111,0,All Wheel Drive,1111,5500,34.190,0.13310,0.014440,,152.6,,'
  } >"$TMP/epa-mpge-only.csv"
  run validate --epa "$TMP/epa-mpge-only.csv" --fit --baseline constant-efficiency --json
  if [ "$rc" -eq 0 ] && python3 -c '
import json, math, sys
d = json.load(open(sys.argv[1]))
v = {x["line"]: x for x in d["vehicles"]}
assert abs(v[9]["udds_measured"] - 33705 / 155.4) < 1e-6, v[9]  # JSON: 10 digits
assert abs(v[9]["hwfet_measured"] - 33705 / 152.6) < 1e-6, v[9]
assert not v[9]["data_error"] and math.isfinite(v[9]["udds_error_pct"]), v[9]
assert not v[10]["data_error"] and v[10]["no_result"], v[10]
assert v[10]["udds_error_pct"] is None and v[10]["udds_predicted"] > 0, v[10]
assert d["clean"] == 8 and d["without_result"] == 1, (d["clean"], d["without_result"])
b = d["baseline"]
assert math.isfinite(b["drive_efficiency"]) and math.isfinite(b["regen_efficiency"]), b
assert d["abs_error"]["udds"]["rows"] == 8 and math.isfinite(d["abs_error"]["udds"]["median_pct"]), d["abs_error"]
' "$OUT"; then
    ok "validate: a row of MPGe alone is measured by 33,705 / MPGe; one with no result is predicted, not compared, out of the fit"
  else
    fail "validate MPGe-only rows" "exit $rc: $(excerpt "$OUT") $(excerpt "$ERR")"
  fi
  # A list of cars never tested: no test id, no config, no result column.
  # Every row is predicted as in the full file (the results do not enter a
  # prediction), none compared; the rated power check still flags the Kona
  # and Niro rows. A header with the Wh/mi columns left out measures every
  # row by 33,705 / MPGe: the same 43 clean rows.
  python3 - "$EPA" "$TMP" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1], newline="")))
def write(name, drop):
    keep = [i for i, c in enumerate(rows[0]) if c not in drop]
    with open(sys.argv[2] + "/" + name, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        for r in rows:
            w.writerow([r[i] for i in keep])
write("epa-untested.csv", {"test_vehicle_id", "config", "udds_mpge_unadj",
      "hwfet_mpge_unadj", "udds_wh_per_mi_ac", "hwfet_wh_per_mi_ac"})
write("epa-no-wh.csv", {"udds_wh_per_mi_ac", "hwfet_wh_per_mi_ac"})
PY
  run validate --epa "$TMP/epa-untested.csv" --json
  cp "$OUT" "$TMP/untested.json"
  run validate --epa "$TMP/epa-no-wh.csv" --json
  if [ "$rc" -eq 0 ] && python3 - "$TMP/val1.json" "$TMP/untested.json" "$OUT" <<'PY'; then
import json, sys
full, un, nowh = (json.load(open(p)) for p in sys.argv[1:4])
assert un["rows"] == 56 and un["clean"] == 0, (un["rows"], un["clean"])
flagged = [x["line"] for x in un["vehicles"] if x["data_error"]]
assert flagged == [37, 46], flagged  # Kona, Niro: rated_hp
assert un["without_result"] == 54, un["without_result"]
assert un["abs_error"]["udds"]["rows"] == 0, un["abs_error"]
f = {x["line"]: x for x in full["vehicles"]}
for x in un["vehicles"]:
    for c in ("udds", "hwfet"):
        assert x[c + "_measured"] is None and x[c + "_error_pct"] is None, x
        assert x[c + "_predicted"] == f[x["line"]][c + "_predicted"], x
assert nowh["clean"] == 43 and nowh["abs_error"]["udds"]["rows"] == 43
for x in nowh["vehicles"]:
    if not x["data_error"]:
        m = f[x["line"]]["udds_measured"]
        assert abs(x["udds_measured"] - m) < 0.1, (x["udds_measured"], m)
PY
    ok "validate: untested cars (no id, config or results) are predicted as in the full file, not compared; MPGe alone measures by 33,705 / MPGe"
  else
    fail "validate untested cars" "exit $rc: $(excerpt "$OUT") $(excerpt "$ERR")"
  fi
  # The drive texts of EPA lists and their abbreviations: one car (the i4
  # eDrive40 of line 22) under each; one drive unit for the 2WD ones (the
  # same prediction whatever the axle: the regen cap does not bind on these
  # cycles), two for AWD / 4WD; an unknown text is an input error.
  python3 - "$EPA" "$TMP/epa-drives.csv" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1], newline="")))
car = rows[21]
drives = ["2-Wheel Drive, Front", "FWD", "2-Wheel Drive, Rear", "RWD", "2WD",
          "All Wheel Drive", "AWD", "4-Wheel Drive", "Part-time 4-Wheel Drive", "4WD",
          "Front-biased All Wheel Drive"]
with open(sys.argv[2], "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(rows[0])
    for d in drives:
        w.writerow(car[:4] + [d] + car[5:])
PY
  run validate --epa "$TMP/epa-drives.csv" --train "$EPA" --json
  if [ "$rc" -eq 0 ] && python3 -c '
import json, sys
v = json.load(open(sys.argv[1]))["vehicles"]
u = [x["udds_predicted"] for x in v]
assert len(set(u[:5])) == 1 and len(set(u[5:])) == 1 and u[0] != u[5], u
' "$OUT"; then
    ok "validate: FWD/RWD/2WD texts give one drive unit, AWD/4WD texts two"
  else
    fail "validate drive texts" "exit $rc: $(excerpt "$ERR")"
  fi
  # Leaving one make out groups its spellings: "Mercedes-Benz" and
  # "Mercedes Benz" are one make (before, two, each predicted with the other
  # in its fit).
  { head -1 "$EPA"; sed -n '47p;52,55p' "$EPA"; sed -n '49p' "$EPA" | sed 's/^Mercedes-Benz,/Mercedes Benz,/'
  } >"$TMP/epa-spell.csv"
  run validate --epa "$TMP/epa-spell.csv" --cross-validate --bootstrap 0 --no-plots --json
  if [ "$rc" -eq 0 ] && python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
assert d["clean"] == 6, d["clean"]
assert d["leave_one_make_out"]["makes"] == 2, d["leave_one_make_out"]
' "$OUT"; then
    ok "validate --cross-validate: Mercedes-Benz and Mercedes Benz are one make"
  else
    fail "validate make spellings" "exit $rc: $(excerpt "$OUT") $(excerpt "$ERR")"
  fi
  # Fits on one file, predictions of another (the cars not in the fit).
  head -31 "$EPA" >"$TMP/epa-train.csv"
  { head -1 "$EPA"; tail -n +32 "$EPA"; } >"$TMP/epa-test.csv"
  run validate --epa "$TMP/epa-test.csv" --train "$TMP/epa-train.csv" --fit \
    --baseline constant-efficiency --json
  if [ "$rc" -eq 0 ] && python3 -c '
import json, sys
d = json.load(open(sys.argv[1]))
assert d["rows"] == 26 and d["fitted"], d["rows"]
assert d["vehicles"][0]["line"] == 2
' "$OUT"; then
    ok "validate --train: fitted on 30 rows, 26 others predicted"
  else
    fail "validate --train" "exit $rc: $(excerpt "$ERR")"
  fi
  # The make bootstrap of the leave-one-make-out medians, against the exact
  # distribution: 15 rows of 6 makes give 6^6 = 46656 equally likely ordered
  # draws, with enough distinct medians that a wrong quantile shows;
  # each reported 5/50/95 % point must lie between the exact quantiles at
  # p - 0.02 and p + 0.02 (20000 draws: the sample CDF's sd is <= 0.0036),
  # within the 1e-4 of validation.csv's four decimals.
  { head -1 "$EPA"; sed -n '2,3p;8p;10p;16p;19p;22p;25p;29p;31p;35p;52p;54p;56p;57p' "$EPA"; } >"$TMP/epa-boot.csv"
  run validate --epa "$TMP/epa-boot.csv" --cross-validate --no-plots \
    --outdir "$TMP/bootcv" --json
  if [ "$rc" -eq 0 ] && python3 -c '
import csv, itertools, json, statistics, sys
d = json.load(open(sys.argv[1]))
cv = d["leave_one_make_out"]
groups = {}
for r in csv.DictReader(open(sys.argv[2])):
    if r["data_error"] != "0":
        continue
    key = r["make"].split()[0].lower().rstrip("0123456789,")
    groups.setdefault(key, []).append(r)
assert len(groups) == 6, sorted(groups)
for cyc in ("udds", "hwfet"):
    b = cv[cyc + "_makes_resampled"]
    assert b["draws"] == 20000 and b["seed"] == 1, b
    vals = [[abs(float(r[cyc + "_cv_error_pct"])) for r in g] for g in groups.values()]
    meds = sorted(statistics.median([v for g in draw for v in g])
                  for draw in itertools.product(vals, repeat=len(vals)))
    q = lambda p: meds[min(len(meds) - 1, max(0, int(-(-p * len(meds) // 1)) - 1))]
    for name, p in (("p05", 0.05), ("p50", 0.5), ("p95", 0.95)):
        got = b["median_" + name + "_pct"]
        lo, hi = q(max(p - 0.02, 1e-9)), q(min(p + 0.02, 1.0))
        assert lo - 1e-4 <= got <= hi + 1e-4, (cyc, name, got, lo, hi)
    assert b["median_p05_pct"] <= b["median_p50_pct"] <= b["median_p95_pct"], b
' "$OUT" "$TMP/bootcv/validation.csv"; then
    ok "validate --cross-validate: the make bootstrap's 5/50/95 % points match the exact distribution over 6 makes"
  else
    fail "validate make bootstrap" "exit $rc: $(excerpt "$ERR")"
  fi
  # The fit: the point it returns has a sum of the two cycles' median
  # absolute errors no larger than any of its lattice neighbours' (scale a
  # factor 40^(1/160) apart, regen share 0.025), each run on its own with
  # those values written into the assumptions file. 15 rows of 3 makes.
  { head -1 "$EPA"; sed -n '2,7p;16,24p' "$EPA"; } >"$TMP/epa-fit.csv"
  run validate --epa "$TMP/epa-fit.csv" --fit --json
  cp "$OUT" "$TMP/fit.json"
  fit_ok=0
  if [ "$rc" -eq 0 ]; then
    fit_ok=1
    obj() { json_get "$1" 'd["abs_error"]["udds"]["median_pct"] + d["abs_error"]["hwfet"]["median_pct"]'; }
    j_fit=$(obj "$TMP/fit.json")
    neigh=$(python3 -c '
import json, math, sys
d = json.load(open(sys.argv[1]))
i = round(160 * math.log(d["loss_scale"] / 0.1) / math.log(40))
j = round((d["regen_share"] - 0.4) / 0.025)
for di in (-1, 0, 1):
    for dj in (-1, 0, 1):
        if (di or dj) and 0 <= i + di <= 160 and 0 <= j + dj <= 24:
            print("%.12g %.12g" % (0.1 * 40 ** ((i + di) / 160), 0.4 + 0.025 * (j + dj)))
' "$TMP/fit.json")
    while read -r s r; do
      sed -e "s/scale=\"[0-9.]*\"/scale=\"$s\"/" \
        -e "s/regen_share=\"[0-9.]*\"/regen_share=\"$r\"/" \
        "$SRC/vehicles/epa-generic.xml" >"$TMP/neigh.xml"
      run validate --epa "$TMP/epa-fit.csv" --assumptions "$TMP/neigh.xml" --json
      j=$(obj "$OUT")
      if [ "$rc" -ne 0 ] || ! num_check "$j_fit <= $j + 1e-9"; then
        fit_ok=0
        echo "# neighbour scale $s share $r: $j < fitted $j_fit (exit $rc)"
      fi
    done <<<"$neigh"
  fi
  if [ "$fit_ok" -eq 1 ] && [ "$(echo "$neigh" | wc -l)" -ge 3 ]; then
    ok "validate --fit: no lattice neighbour has a smaller sum of medians"
  else
    fail "validate --fit objective" "exit $rc: $(excerpt "$ERR")"
  fi

  # Assumptions with the paper's regen rule (a return fraction): the second
  # scalar is named for what it is, in the text and in --json.
  sed 's/regen_share="[0-9.]*"/regen_efficiency="0.6"/' \
    "$SRC/vehicles/epa-generic.xml" >"$TMP/regen-eff.xml"
  { head -1 "$EPA"; sed -n '2,4p' "$EPA"; } >"$TMP/epa-3.csv"
  run validate --epa "$TMP/epa-3.csv" --assumptions "$TMP/regen-eff.xml" --no-plots
  text_ok=0
  grep -q "loss-model scale 1.100, regen efficiency 0.60," "$OUT" && text_ok=1
  run validate --epa "$TMP/epa-3.csv" --assumptions "$TMP/regen-eff.xml" --json
  if [ "$text_ok" -eq 1 ] && [ "$rc" -eq 0 ] &&
    [ "$(json_get "$OUT" '"regen_share" not in d and d["regen_efficiency"] == 0.6')" = True ]; then
    ok "validate with regen_efficiency assumptions: called regen efficiency, not share"
  else
    fail "validate regen rule name" "exit $rc: $(excerpt "$OUT")"
  fi
else
  echo "# skipped: the validate runs need $EPA"
fi

# ---- cycle warnings a user probe asked for (exit 0, a line on stderr) ----

# A car that cannot follow the cycle: a wheel radius of 284 m (mm typed as m).
expect "cycle: a car that drives under half the cycle is warned about" 0 \
  "warning: the vehicle drove 0.00 of the cycle's 11.99 km (0 %)" \
  "it cannot follow cycle 'udds'; check its values and their units" -- \
  cycle --vehicle "$VEH" --cycle udds --set body.wheel_radius_m=284
run cycle --vehicle "$VEH" --cycle udds
if grep -q "warning" "$ERR"; then
  fail "cycle: no warning on UDDS with the paper car" "$(excerpt "$ERR")"
else
  ok "cycle: no warning on UDDS with the paper car"
fi

# A cycle that starts moving: its energy holds the kinetic energy it sheds.
python3 -c "
import sys
open(sys.argv[1], 'w').write('time_s,speed_mps\n' + ''.join('%d,%g\n' % (t, max(0, 25 - t)) for t in range(40)))
" "$TMP/starts-moving.csv"
expect "cycle: a cycle not from rest to rest is warned about" 0 \
  "warning: cycle '$TMP/starts-moving.csv' does not run from rest to rest (it starts at 25.00 m/s and ends at 0.00 m/s)" -- \
  cycle --vehicle "$VEH" --cycle "$TMP/starts-moving.csv" --driver exact

# A highway run to 60 mph under a plain 'speed' header: read as m/s, it
# reaches 216 km/h; the same run in m/s (26.8 m/s) is not warned about.
python3 -c "
import sys
v = [min(t, 30, 120 - t) * 2.0 for t in range(121)]
open(sys.argv[1], 'w').write('time_s,speed\n' + ''.join('%d,%g\n' % (t, x) for t, x in enumerate(v)))
open(sys.argv[2], 'w').write('time_s,speed\n' + ''.join('%d,%.6f\n' % (t, x * 0.44704) for t, x in enumerate(v)))
" "$TMP/run-mph.csv" "$TMP/run-mps.csv"
expect "cycle: a cycle faster than road cycles go is warned about" 0 \
  "warning: cycle '$TMP/run-mph.csv' reaches 216 km/h (60.0 m/s), faster than road cycles go" -- \
  cycle --vehicle "$VEH" --cycle "$TMP/run-mph.csv" --driver exact
"$AEVSIM" cycle --vehicle "$VEH" --cycle "$TMP/run-mps.csv" --driver exact >"$OUT" 2>"$ERR"
if grep -q "faster than road cycles" "$ERR"; then
  fail "cycle: a 60 mph run in m/s is not warned about as fast" "$(excerpt "$ERR")"
else
  ok "cycle: a 60 mph run in m/s is not warned about as fast"
fi

# A file named like a built-in cycle: the built-in is used, and said so.
mkdir -p "$TMP/named"
cp "$TMP/starts-moving.csv" "$TMP/named/udds"
(cd "$TMP/named" && "$AEVSIM" cycle --vehicle "$VEH" --cycle udds >"$OUT" 2>"$ERR")
if grep -qF "warning: 'udds' is a built-in cycle name, and it is used, not the file of that name here: give ./udds for the file" "$ERR" &&
  grep -qF "11.99 km" "$OUT"; then
  ok "cycle: a file named like a built-in cycle: the built-in, with a warning"
else
  fail "cycle: file named like a built-in" "$(excerpt "$ERR")"
fi
(cd "$TMP/named" && "$AEVSIM" cycle --vehicle "$VEH" --cycle ./udds --driver exact >"$OUT" 2>"$ERR")
if grep -qF "on ./udds" "$OUT" && ! grep -q "built-in" "$ERR"; then
  ok "cycle: ./udds is the file"
else
  fail "cycle: ./udds" "$(excerpt "$OUT")"
fi

finish
