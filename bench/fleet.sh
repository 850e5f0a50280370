#!/usr/bin/env bash
# bench/fleet.sh - a fleet of N (default 50,000) equipped vehicles over a synthetic
# net, run by `aevsim sumo` to the end with traces on, next to plain SUMO on the same
# files. Everything is generated at run time into WORK_DIR (nothing is committed):
#
#   net     netgenerate: 26 x 26 signalised grid (676 junctions), 400 m blocks, 2 lanes
#           each way at 13.89 m/s, 60 s signal cycle: 10 x 10 km
#   routes  randomTrips.py (with duarouter, --validate): one trip every 0.02 s from
#           t = 0 (50 vehicles/s: ~10,000 running at once on this net), 300-1000 m
#           between origin and destination edges, seed 1; about 6 % of the generated
#           trips fail validation, so 10 % more are generated and the route file is
#           cut to the first N vehicles (checked: exactly N)
#   A       sumo -c fleet.sumocfg --duration-log.statistics --summary-output (plain
#           SUMO; its summary gives the vehicles running at each step)
#   B       aevsim sumo -c fleet.sumocfg --equip-prob 1=vehicles/paper-aev.xml
#           --trace-period TP (every vehicle equipped, traces every TP s; default 10 s
#           to keep soc-trace.csv + battery.xml near 0.6 GB instead of ~6 GB at 1 s),
#           with SUMO's summary too (--sumo-arg), and VmRSS / VmHWM polled every 0.5 s
#
# Reported: wall time and peak RSS of both, max running (SUMO's summary and aevsim's
# --json), RSS at 25 / 50 / 100 % of B's wall time with the vehicles running then, the
# output sizes, and the checks: vehicles.csv has exactly one row per vehicle (N rows,
# N distinct ids), how many completed, and vehicles_equipped = N.
#
# Usage: bench/fleet.sh [BUILD_DIR] [WORK_DIR]
#   BUILD_DIR  holds aevsim and libaev_sumo.so (default: build)
#   WORK_DIR   where the net, routes and outputs go; default a temporary directory,
#              deleted at the end (a given WORK_DIR is kept)
# Environment: N (vehicles, default 50000), TP (trace period, default 10),
#   SIDE=0 skips plain SUMO. Needs SUMO 1.15 (sumo, netgenerate, duarouter,
#   $SUMO_HOME/tools/randomTrips.py), python3, /usr/bin/time, ~2 GB free.
# Takes ~10 min on the 2-core project machine under load (generation 1 min, A 3.3 min,
# B 5.6 min; docs/performance.md section 5). Exit status 1 if a check fails.
# Smoke test of the script itself: N=2000 bench/fleet.sh build (about 20 s).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
. "$here/bench/rss.sh"
build=$(cd "${1:-$here/build}" && pwd)
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
n=${N:-50000}
tp=${TP:-10}
side=${SIDE:-1}
aevsim=$build/aevsim
veh=$here/vehicles/paper-aev.xml
[[ -x $aevsim ]] || { echo "$aevsim not found: build first" >&2; exit 1; }
for b in sumo netgenerate duarouter python3; do
  command -v $b >/dev/null || { echo "$b not found" >&2; exit 1; }
done
[[ -f $SUMO_HOME/tools/randomTrips.py ]] || { echo "no $SUMO_HOME/tools/randomTrips.py" >&2; exit 1; }
[[ -x /usr/bin/time ]] || { echo "/usr/bin/time not found (apt-get install time)" >&2; exit 1; }
[[ $n =~ ^[1-9][0-9]*$ ]] || { echo "N must be a positive integer" >&2; exit 2; }
if [[ -n ${2:-} ]]; then
  mkdir -p "$2"; work=$(cd "$2" && pwd)
else
  work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
fi
cd "$work"

echo "== machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "== $(sumo --version | head -1)"
echo "== aevsim: $aevsim (sha256 $(sha256sum "$aevsim" | cut -c1-12), built $(date -r "$aevsim" '+%F %T'))"
echo "== work dir: $work; N = $n, trace period $tp s"

maxrss() { awk -F': ' '/Maximum resident set size/ {printf "%.1f", $2 / 1024}' "$1"; }
wall() { awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, p, ":"); s = 0;
  for (i = 1; i <= n; i++) s = s * 60 + p[i]; printf "%.1f", s}' "$1"; }
cpu() { awk -F': ' '/User time|System time/ {s += $2} END {printf "%.1f", s}' "$1"; }
json() { sed -n "s/^ *\"$2\": *\"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}$/\1/p" "$1" | head -1; }
size_mb() { if [[ -f $1 ]]; then awk -v b="$(stat -c %s "$1")" 'BEGIN {printf "%.1f", b / 1e6}'; else echo -; fi; }
# summary.xml -> "time<TAB>running" per step
running_of() { sed -n 's/.*<step time="\([0-9.]*\)".* running="\([0-9]*\)".*/\1\t\2/p' "$1"; }

# ---- generation ---------------------------------------------------------------------
t=$EPOCHREALTIME
netgenerate --grid --grid.number 26 --grid.length 400 --default.lanenumber 2 \
  --default.speed 13.89 --default-junction-type traffic_light --tls.cycle.time 60 \
  --no-turnarounds true --seed 1 -o grid.net.xml > netgenerate.log 2>&1
period=0.02
gen_end=$(awk -v n="$n" -v p=$period 'BEGIN {printf "%d", n * 1.1 * p + 1}')
python3 "$SUMO_HOME/tools/randomTrips.py" -n grid.net.xml -b 0 -e "$gen_end" -p $period \
  --seed 1 --min-distance 300 --max-distance 1000 --validate \
  -o trips.xml -r all.rou.xml > randomTrips.log 2>&1
# keep the first N vehicles (a <vehicle> element spans three lines: vehicle, route, /vehicle)
awk -v n="$n" '/<vehicle /{c++} c > n && !/<\/routes>/ {next} {print}' all.rou.xml > fleet.rou.xml
rm -f all.rou.xml
have=$(grep -c '<vehicle ' fleet.rou.xml)
last_depart=$(grep -o '<vehicle [^>]*depart="[0-9.]*"' fleet.rou.xml | tail -1 | sed 's/.*depart="//; s/"//')
((have == n)) || { echo "the route file has $have vehicles, not $n (randomTrips.log:)" >&2; tail randomTrips.log >&2; exit 1; }
cat > fleet.sumocfg <<'EOF'
<?xml version="1.0" encoding="UTF-8"?>
<!-- generated by bench/fleet.sh -->
<sumoConfiguration>
    <input>
        <net-file value="grid.net.xml"/>
        <route-files value="fleet.rou.xml"/>
    </input>
    <time>
        <begin value="0"/>
        <step-length value="1"/>
    </time>
    <random_number>
        <seed value="42"/>
    </random_number>
    <report>
        <no-step-log value="true"/>
    </report>
</sumoConfiguration>
EOF
gen_s=$(awk -v a="$EPOCHREALTIME" -v b="$t" 'BEGIN {printf "%.1f", a - b}')
echo "== generated in $gen_s s: grid.net.xml $(size_mb grid.net.xml) MB, fleet.rou.xml $(size_mb fleet.rou.xml) MB," \
  "$have vehicles departing 0..$last_depart s"

# ---- A: plain SUMO ------------------------------------------------------------------
if [[ $side == 1 ]]; then
  echo "== A: sumo -c fleet.sumocfg --duration-log.statistics --summary-output A-summary.xml"
  /usr/bin/time -v -o A.time sumo -c fleet.sumocfg --duration-log.statistics \
    --summary-output A-summary.xml > A.log 2>&1
  running_of A-summary.xml > A-running.tsv
  a_max=$(sort -t$'\t' -k2,2n A-running.tsv | tail -1)
  echo "   wall $(wall A.time) s, CPU $(cpu A.time) s, peak RSS $(maxrss A.time) MB, max running ${a_max#*$'\t'} at t = ${a_max%$'\t'*} s," \
    "end t = $(tail -1 A-running.tsv | cut -f1) s"
  sed -n '/^Performance/,$p' A.log | sed 's/^/   /'
  rm -f A-summary.xml
fi

# ---- B: aevsim, every vehicle equipped, traces on, RSS polled -------------------------
echo "== B: $aevsim sumo -c fleet.sumocfg --equip-prob 1=vehicles/paper-aev.xml --trace-period $tp" \
  "--outdir out --quiet --json --sumo-arg=--summary-output --sumo-arg=B-summary.xml"
/usr/bin/time -v -o B.time "$aevsim" sumo -c fleet.sumocfg --equip-prob "1=$veh" \
  --trace-period "$tp" --outdir out --quiet --json \
  --sumo-arg=--summary-output --sumo-arg=B-summary.xml > B.json 2> B.err &
tpid=$!
time_child "$tpid"
t0=$EPOCHREALTIME
poll_rss "$pid" out/soc-trace.csv rss.raw
st=0; wait "$tpid" || st=$?
running_of B-summary.xml > B-running.tsv
rm -f B-summary.xml
awk -F'\t' -v t0="$t0" 'NR == FNR {r[$1 + 0] = $2; next}
  FNR == 1 {print $0 "\trunning"; next}
  {s = $4 + 0; printf "%.2f\t%s\t%s\t%s\t%s\n", $1 - t0, $2, $3, $4, ($4 >= 0 && (s in r)) ? r[s] : 0}' \
  B-running.tsv rss.raw > rss.tsv
echo "   exit $st, wall $(wall B.time) s, CPU $(cpu B.time) s, peak RSS $(maxrss B.time) MB; --json:"
grep -E '"(completed|time_s|steps|vehicles_departed|vehicles_equipped|vehicles_arrived|max_running|max_equipped|teleports|soc_floor_events)"' B.json | sed 's/^ */   /'
echo "   B's RSS over its wall time (running = SUMO's summary at the simulated time then reached):"
printf '   %-8s %8s %8s %10s %10s %8s\n' "wall %" "wall s" "sim s" "VmRSS MB" "VmHWM MB" running
last=$(awk -F'\t' 'NR > 1 {w = $1} END {print w}' rss.tsv)
for pct in 10 25 50 75 90 100; do
  awk -F'\t' -v want="$(awk -v l="$last" -v p=$pct 'BEGIN {print l * p / 100}')" -v pct=$pct '
    NR > 1 {d = $1 - want; if (d < 0) d = -d; if (best == "" || d < best) {best = d; line = $0}}
    END {split(line, f, "\t"); printf "   %-8s %8.1f %8s %10.1f %10.1f %8s\n", pct " %", f[1], f[4],
         f[2] / 1024, f[3] / 1024, f[5]}' rss.tsv
done
b_max=$(sort -t$'\t' -k2,2n B-running.tsv | tail -1)
echo "   max running (SUMO's summary): ${b_max#*$'\t'} at t = ${b_max%$'\t'*} s"

# ---- checks ---------------------------------------------------------------------------
bad=0
rows=$(($(wc -l < out/vehicles.csv) - 1))
ids=$(awk -F, 'NR > 1 {print $1}' out/vehicles.csv | sort -u | wc -l)
col=$(head -1 out/vehicles.csv | tr ',' '\n' | grep -nx completed | cut -d: -f1)
done_n=$(awk -F, -v c="$col" 'NR > 1 && $c == 1' out/vehicles.csv | wc -l)
equipped=$(json B.json vehicles_equipped)
echo "== checks"
check() { if eval "$2"; then echo "   ok   - $1"; else echo "   FAIL - $1"; bad=1; fi; }
check "aevsim exit status 0 (was $st)" '((st == 0))'
check "vehicles.csv has $n rows (has $rows)" '((rows == n))'
check "vehicles.csv has $n distinct ids (has $ids)" '((ids == n))'
check "vehicles_equipped = $n (is $equipped)" '[[ $equipped == "$n" ]]'
echo "   completed = 1: $done_n of $rows rows; stranded / not arrived: $((rows - done_n))"
echo "== outputs: soc-trace.csv $(size_mb out/soc-trace.csv) MB, battery.xml $(size_mb out/battery.xml) MB," \
  "vehicles.csv $(size_mb out/vehicles.csv) MB, strandings.csv $(($(wc -l < out/strandings.csv) - 1)) events"
echo
echo "| run | wall s | CPU s (user + sys) | peak RSS MB | max running | end t (s) |"
echo "|---|---|---|---|---|---|"
if [[ $side == 1 ]]; then
  echo "| A. plain sumo | $(wall A.time) | $(cpu A.time) | $(maxrss A.time) | ${a_max#*$'\t'} | $(tail -1 A-running.tsv | cut -f1) |"
fi
echo "| B. aevsim, all $n equipped, traces every $tp s | $(wall B.time) | $(cpu B.time) | $(maxrss B.time) | $(json B.json max_running) | $(json B.json time_s) |"
[[ -n ${2:-} ]] || rm -rf out
exit $bad
