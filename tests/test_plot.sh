#!/usr/bin/env bash
# test_plot.sh - `aevsim plot` end to end: PNG and SVG of the asked size from
# a cycle trace, one line per vehicle from a SUMO soc-trace, stdout holding
# only the "wrote" line, and one check per error (exit status and message).
#
# Usage: AEVSIM=/path/to/aevsim bash tests/test_plot.sh SOURCE_DIR SCRATCH_DIR
# Prints "ok - NAME" or "FAIL - NAME: WHY" per check, then "N passed, M failed";
# exits 1 if any check failed. Needs python3.
set -u

SRC=${1:?usage: test_plot.sh SOURCE_DIR SCRATCH_DIR}
TMP=${2:?usage: test_plot.sh SOURCE_DIR SCRATCH_DIR}
AEVSIM=${AEVSIM:?set AEVSIM to the aevsim binary}
VEH=$SRC/vehicles/paper-aev.xml
SOC=$SRC/tests/fixtures/soc-trace-3ids.csv
# A fresh folder, so that no figure of an earlier run can pass for this one.
rm -rf "$TMP" && mkdir -p "$TMP" || exit 1
OUT=$TMP/out
ERR=$TMP/err
. "$SRC/tests/lib.sh"

# png_size FILE: "WIDTH HEIGHT" from the IHDR chunk, or nothing if FILE is
# not a PNG.
png_size() {
  python3 - "$1" <<'EOF'
import struct, sys
with open(sys.argv[1], "rb") as f:
    b = f.read(24)
if b[:8] == b"\x89PNG\r\n\x1a\n" and b[12:16] == b"IHDR":
    print(*struct.unpack(">II", b[16:24]))
EOF
}

# svg_size FILE: "WIDTH HEIGHT" of the root element if FILE parses as XML.
svg_size() {
  python3 - "$1" <<'EOF' 2>/dev/null
import sys, xml.dom.minidom
root = xml.dom.minidom.parse(sys.argv[1]).documentElement
if root.tagName == "svg":
    print(root.getAttribute("width"), root.getAttribute("height"))
EOF
}

# wrote_line NAME FILE N_LINES: stdout is the one "wrote FILE (... N lines)".
wrote_line() {
  local name=$1 file=$2 lines=$3
  if [ "$(wc -l <"$OUT")" -eq 1 ] &&
    grep -Eq "^wrote $file \([0-9]+ points, $lines lines\)$" "$OUT"; then
    ok "$name"
  else
    fail "$name" "stdout: $(excerpt "$OUT")"
  fi
}

# ---- a cycle trace ----

TRACE=$TMP/udds.csv
run cycle --vehicle "$VEH" --cycle udds --trace "$TRACE"
[ "$rc" -eq 0 ] || fail "udds trace" "exit $rc: $(excerpt "$ERR")"

run plot "$TRACE" --y speed,soc --width 900 --height 700 --out "$TMP/udds.png"
if [ "$rc" -eq 0 ]; then
  wrote_line "png: one line on stdout" "$TMP/udds.png" 2
  size=$(png_size "$TMP/udds.png")
  if [ "$size" = "900 700" ]; then
    ok "png: signature and IHDR size"
  else
    fail "png: signature and IHDR size" "got '$size', want '900 700'"
  fi
  [ ! -s "$ERR" ] && ok "png: nothing on stderr" ||
    fail "png: nothing on stderr" "$(excerpt "$ERR")"
else
  fail "png of a cycle trace" "exit $rc: $(excerpt "$ERR")"
fi

run plot "$TRACE" --y motor_torque_nm --x speed --width 640 --height 480 \
  --title "torque # speed" --out "$TMP/udds.svg"
if [ "$rc" -eq 0 ]; then
  wrote_line "svg: one line on stdout" "$TMP/udds.svg" 1
  size=$(svg_size "$TMP/udds.svg")
  if [ "$size" = "640pt 480pt" ]; then
    ok "svg: parses as XML, width and height"
  else
    fail "svg: parses as XML, width and height" "got '$size'"
  fi
else
  fail "svg of a cycle trace" "exit $rc: $(excerpt "$ERR")"
fi

# ---- several vehicles ----

# The fixture's limits column holds flags such as regen|tracking: not plotted,
# never parsed.
run plot "$SOC" --y soc --out "$TMP/soc.png"
if [ "$rc" -eq 0 ]; then
  wrote_line "soc-trace: one line per id" "$TMP/soc.png" 3
  [ "$(png_size "$TMP/soc.png")" = "1000 600" ] && ok "soc-trace: default size" ||
    fail "soc-trace: default size" "$(png_size "$TMP/soc.png")"
else
  fail "soc-trace: one line per id" "exit $rc: $(excerpt "$ERR")"
fi

run plot "$SOC" --y soc,speed --out "$TMP/soc2.png"
[ "$rc" -eq 0 ] && wrote_line "soc-trace: two panels of three lines" \
  "$TMP/soc2.png" 6 || fail "soc-trace: two panels" "exit $rc"

run plot "$SOC" --y soc --max-lines 2 --out "$TMP/soc-max.png"
if [ "$rc" -eq 0 ]; then
  wrote_line "--max-lines 2: two lines" "$TMP/soc-max.png" 2
  grep -qF "1 left out" "$ERR" && ok "--max-lines: says how many were left out" ||
    fail "--max-lines: says how many were left out" "$(excerpt "$ERR")"
else
  fail "--max-lines 2" "exit $rc: $(excerpt "$ERR")"
fi

run plot "$SOC" --y soc --ids mix0,car1 --out "$TMP/soc-ids.svg"
[ "$rc" -eq 0 ] && wrote_line "--ids: the lines asked for" "$TMP/soc-ids.svg" 2 ||
  fail "--ids" "exit $rc: $(excerpt "$ERR")"

# A table of one row per vehicle, as vehicles.csv: --points draws every row
# as one cloud (without it, each vehicle is a one-point line and only the
# first --max-lines are drawn).
PER=$TMP/per-vehicle.csv
{
  echo 'id,distance_m,wh_per_km'
  for i in $(seq 0 29); do echo "\"car$i\",$((1000 + 100 * i)),$((150 + i))"; done
} >"$PER"
run plot "$PER" --x distance_m --y wh_per_km --points --out "$TMP/per.png"
if [ "$rc" -eq 0 ] && grep -Eq "^wrote $TMP/per.png \(30 points, 1 lines\)$" "$OUT"; then
  ok "--points: 30 vehicles' rows are one series of 30 points"
else
  fail "--points" "exit $rc: $(excerpt "$OUT") $(excerpt "$ERR")"
fi
run plot "$PER" --x distance_m --y wh_per_km --out "$TMP/per-lines.png"
grep -qF -- "--points for a table of one row per vehicle" "$ERR" &&
  ok "without --points: the left-out warning points to --points" ||
  fail "left-out warning names --points" "$(excerpt "$ERR")"

# ---- errors ----

expect "missing file" 3 "$TMP/none.csv" "No such file" -- \
  plot "$TMP/none.csv" --y soc --out "$TMP/e.png"
expect "unknown column lists the columns" 2 "unknown column 'nope'" \
  "speed_mps" "soc" -- plot "$SOC" --y soc,nope --out "$TMP/e.png"
expect "unknown --x column" 2 "--x" "unknown column 'when'" -- \
  plot "$SOC" --y soc --x when --out "$TMP/e.png"

BAD=$TMP/bad.csv
# Line 5 of the file, field 11 (soc).
awk -F, -v OFS=, 'NR == 5 { $11 = "abc" } { print }' "$SOC" >"$BAD"
expect "non-numeric value: file:line:column" 3 "$BAD:5:11:" "'soc'" \
  "'abc' is not a number" -- plot "$BAD" --y soc --out "$TMP/e.png"
expect "non-numeric value in the limits column" 3 "column 'limits'" \
  "is not a number" -- plot "$SOC" --y limits --out "$TMP/e.png"
expect "unwritable output path" 1 "$TMP/no/such/dir/e.png" "cannot write" \
  "No such file or directory" -- plot "$SOC" --y soc --out "$TMP/no/such/dir/e.png"
expect "unknown extension" 2 "e.pdf" ".png or .svg" -- \
  plot "$SOC" --y soc --out "$TMP/e.pdf"
expect "missing --out" 2 "missing required option --out" -- plot "$SOC" --y soc
expect "missing --y" 2 "missing required option --y" -- \
  plot "$SOC" --out "$TMP/e.png"
expect "missing the CSV file" 2 "missing the CSV file" -- \
  plot --y soc --out "$TMP/e.png"
expect "unknown id" 2 "no rows for id 'car9'" -- \
  plot "$SOC" --y soc --ids car0,car9 --out "$TMP/e.png"
expect "--ids without an id column" 2 "no id column" -- \
  plot "$TRACE" --y soc --ids car0 --out "$TMP/e.png"
expect "bad --width" 2 "--width" -- \
  plot "$SOC" --y soc --width 5 --out "$TMP/e.png"
[ ! -e "$TMP/e.png" ] && ok "no figure left behind by the errors" ||
  fail "no figure left behind by the errors" "$TMP/e.png exists"

run plot --help
if [ "$rc" -eq 0 ] && grep -qF -- "--max-lines" "$OUT" &&
  grep -qF "Example" "$OUT"; then
  ok "plot --help"
else
  fail "plot --help" "exit $rc"
fi

finish
