#!/usr/bin/env bash
# bench/memory.sh - memory of a long `aevsim sumo` run: Bologna Pasubio with EVERY
# vehicle equipped (--equip-prob 1: the passenger cars, the vClass "ignoring" cars and
# the buses) and the default 1 s traces on (soc-trace.csv and battery.xml).
#
#  1. One full run (to the scenario's end, or until every vehicle has arrived) while a
#     poller reads /proc/PID/status (VmRSS, VmHWM) every 0.5 s, together with the
#     simulated time reached (the last whole row of soc-trace.csv). The vehicles
#     running at that simulated time are counted afterwards from soc-trace.csv (every
#     vehicle is equipped and the trace period equals the 1 s step, so there is one
#     row per running vehicle and step). Printed at 25 / 50 / 100 % of the wall time.
#  2. Separate runs with --end at 25 % and 50 % of the full run's end time (the full
#     run is the 100 % one): peak RSS (/usr/bin/time -v "Maximum resident set size"),
#     max_running / max_equipped (--json) and the output sizes; plain `sumo -c CFG
#     --end X` at the same times, and aevsim with nothing equipped (the process with
#     libsumo loaded, but no fleet), so the plugin's own share is visible.
#
# Usage: bench/memory.sh [BUILD_DIR] [KEEP_DIR]
#   BUILD_DIR  holds aevsim and libaev_sumo.so (default: build)
#   KEEP_DIR   if given, the RSS samples (rss.tsv) and the run summaries are copied
#              there; the traces themselves (~2 GB) are always deleted.
# Needs: SUMO 1.15 (sumo on PATH, SUMO_HOME), /usr/bin/time, ~3 GB free in $TMPDIR.
# Takes ~3-4 min on the 2-core project machine (the full run is ~1 min of it).
# Smoke test of the script itself: END=600 bench/memory.sh build (the full run then
# stops at 600 s; the figures are not the benchmark's).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
. "$here/bench/rss.sh"
build=$(cd "${1:-$here/build}" && pwd)
keep=${2:-}
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
cd "$here"
cfg=scenarios/bologna/bologna.sumocfg
veh=vehicles/paper-aev.xml
aevsim=$build/aevsim
[[ -x $aevsim ]] || { echo "$aevsim not found: build first" >&2; exit 1; }
command -v sumo >/dev/null || { echo "sumo not found" >&2; exit 1; }
[[ -x /usr/bin/time ]] || { echo "/usr/bin/time not found (apt-get install time)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "== machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "== $(sumo --version | head -1)"
echo "== aevsim: $aevsim (sha256 $(sha256sum "$aevsim" | cut -c1-12), built $(date -r "$aevsim" '+%F %T'))"

# json FILE KEY -> the value of a top-level key of aevsim's --json output
json() { sed -n "s/^ *\"$2\": *\"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}$/\1/p" "$1" | head -1; }
# maxrss FILE -> peak RSS in kB from /usr/bin/time -v
maxrss() { awk -F': ' '/Maximum resident set size/ {print $2}' "$1"; }
wall() { awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, p, ":"); s = 0;
  for (i = 1; i <= n; i++) s = s * 60 + p[i]; printf "%.1f", s}' "$1"; }
size_mb() { if [[ -f $1 ]]; then awk -v b="$(stat -c %s "$1")" 'BEGIN {printf "%.1f", b / 1e6}'; else echo -; fi; }

# ---- 1. the full run, sampled ------------------------------------------------------
full=$work/full
echo "== 1. full run: $aevsim sumo -c $cfg --equip-prob 1=$veh --outdir OUT --quiet --json"
/usr/bin/time -v -o "$work/full.time" "$aevsim" sumo -c "$cfg" --equip-prob "1=$veh" \
  --outdir "$full" --quiet --json ${END:+--end "$END"} > "$work/full.json" &
tpid=$!
time_child "$tpid"
t0=$EPOCHREALTIME
trace=$full/soc-trace.csv
poll_rss "$pid" "$trace" "$work/rss.raw"
wait "$tpid" || { echo "the full run failed:" >&2; cat "$work/full.time" >&2; exit 1; }
end=$(json "$work/full.json" time_s)
# running vehicles per simulated second = soc-trace.csv rows per time
awk -F, 'NR > 1 {c[$1 + 0]++} END {for (t in c) print t "\t" c[t]}' "$full/soc-trace.csv" \
  | sort -n > "$work/running.tsv"
awk -F'\t' -v t0="$t0" 'NR == FNR {r[$1] = $2; next}
  FNR == 1 {print $0 "\trunning"; next}
  {s = $4 + 0; printf "%.2f\t%s\t%s\t%s\t%s\n", $1 - t0, $2, $3, $4,
   ($4 >= 0 && (s in r)) ? r[s] : 0}' \
  "$work/running.tsv" "$work/rss.raw" > "$work/rss.tsv"
declare -A R
R[full_rss]=$(maxrss "$work/full.time"); R[full_wall]=$(wall "$work/full.time")
R[full_run]=$(json "$work/full.json" max_running); R[full_eq]=$(json "$work/full.json" max_equipped)
R[full_dep]=$(json "$work/full.json" vehicles_departed); R[full_arr]=$(json "$work/full.json" vehicles_arrived)
R[full_trace]=$(size_mb "$full/soc-trace.csv"); R[full_batt]=$(size_mb "$full/battery.xml")
R[full_veh]=$(size_mb "$full/vehicles.csv")
echo "   end of run: t = $end s, $(json "$work/full.json" vehicles_departed) departed," \
  "$(json "$work/full.json" vehicles_arrived) arrived, max running $(json "$work/full.json" max_running)," \
  "wall ${R[full_wall]} s, completed $(json "$work/full.json" completed)"
rm -rf "$full"

echo
echo "RSS of the full run over wall time (poll every 0.5 s; 'running' = vehicles on the road"
echo "at the simulated time then reached, from soc-trace.csv):"
printf '%-10s %8s %8s %10s %10s %8s\n' "wall %" "wall s" "sim s" "VmRSS MB" "VmHWM MB" running
last=$(awk -F'\t' 'NR > 1 {w = $1} END {print w}' "$work/rss.tsv")
for pct in 10 25 50 75 90 100; do
  awk -F'\t' -v want="$(awk -v l="$last" -v p=$pct 'BEGIN {print l * p / 100}')" -v pct=$pct '
    NR > 1 {d = $1 - want; if (d < 0) d = -d; if (best == "" || d < best) {best = d; line = $0}}
    END {split(line, f, "\t"); printf "%-10s %8.1f %8s %10.1f %10.1f %8s\n", pct " %", f[1], f[4],
         f[2] / 1024, f[3] / 1024, f[5]}' "$work/rss.tsv"
done
echo "peak VmRSS sample: $(awk -F'\t' 'NR > 1 && $2 > m {m = $2; l = $0} END {split(l, f, "\t");
  printf "%.1f MB at wall %.1f s, sim %s s, %s running", m / 1024, f[1], f[4], f[5]}' "$work/rss.tsv")"
echo "max running: $(sort -t$'\t' -k2,2n "$work/running.tsv" | tail -1 | awk '{printf "%s at sim %s s", $2, $1}')"
# least squares VmRSS ~ a + b * running over the samples with vehicles on the road
awk -F'\t' 'NR > 1 && $5 > 0 {n++; x = $5; y = $2 * 1024; sx += x; sy += y; sxx += x * x; sxy += x * y}
  END {if (n > 2) {b = (n * sxy - sx * sy) / (n * sxx - sx * sx); a = (sy - b * sx) / n;
       printf "fit over %d samples: VmRSS = %.1f MB + %.1f kB x running\n", n, a / 1048576, b / 1024}}' \
  "$work/rss.tsv"

# ---- 2. --end at 25 / 50 % of the run, plain SUMO and nothing equipped at each ---
echo
echo "== 2. runs ending at 25 / 50 / 100 % of t = $end s"
for pct in 25 50 100; do
  e=$(awk -v t="$end" -v p=$pct 'BEGIN {printf "%d", t * p / 100}')
  R[end_$pct]=$e
  if [[ $pct != 100 ]]; then
    o=$work/a$pct
    /usr/bin/time -v -o "$work/a$pct.time" "$aevsim" sumo -c "$cfg" --equip-prob "1=$veh" \
      --outdir "$o" --quiet --json --end "$e" > "$work/a$pct.json"
    R[a_rss_$pct]=$(maxrss "$work/a$pct.time"); R[a_wall_$pct]=$(wall "$work/a$pct.time")
    R[a_run_$pct]=$(json "$work/a$pct.json" max_running); R[a_eq_$pct]=$(json "$work/a$pct.json" max_equipped)
    R[a_dep_$pct]=$(json "$work/a$pct.json" vehicles_departed)
    R[a_trace_$pct]=$(size_mb "$o/soc-trace.csv"); R[a_batt_$pct]=$(size_mb "$o/battery.xml")
    R[a_veh_$pct]=$(size_mb "$o/vehicles.csv")
    rm -rf "$o"
  else
    for k in rss wall run eq dep trace batt veh; do R[a_${k}_100]=${R[full_$k]}; done
  fi
  /usr/bin/time -v -o "$work/s$pct.time" sumo -c "$cfg" --end "$e" --no-step-log > /dev/null 2>&1
  R[s_rss_$pct]=$(maxrss "$work/s$pct.time"); R[s_wall_$pct]=$(wall "$work/s$pct.time")
  /usr/bin/time -v -o "$work/g$pct.time" "$aevsim" sumo -c "$cfg" --equip-prob "0=$veh" \
    --outdir "$work/g$pct" --quiet --json --end "$e" > "$work/g$pct.json" 2> "$work/g$pct.err"
  R[g_rss_$pct]=$(maxrss "$work/g$pct.time"); R[g_run_$pct]=$(json "$work/g$pct.json" max_running)
  rm -rf "$work/g$pct"
done
echo
echo "| --end (s) | aevsim, all equipped: peak RSS MB | max running = equipped | departed | wall s | soc-trace.csv MB | battery.xml MB | vehicles.csv MB | plain sumo: peak RSS MB | aevsim, none equipped: peak RSS MB (max running) |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for pct in 25 50 100; do
  printf '| %s (%s %%) | %.1f | %s = %s | %s | %s | %s | %s | %s | %.1f | %.1f (%s) |\n' \
    "${R[end_$pct]}" $pct "$(awk -v k="${R[a_rss_$pct]}" 'BEGIN {print k / 1024}')" \
    "${R[a_run_$pct]}" "${R[a_eq_$pct]}" "${R[a_dep_$pct]}" "${R[a_wall_$pct]}" \
    "${R[a_trace_$pct]}" "${R[a_batt_$pct]}" "${R[a_veh_$pct]}" \
    "$(awk -v k="${R[s_rss_$pct]}" 'BEGIN {print k / 1024}')" \
    "$(awk -v k="${R[g_rss_$pct]}" 'BEGIN {print k / 1024}')" "${R[g_run_$pct]}"
done
echo
echo "plugin + fleet share (all equipped - none equipped) per running vehicle at the peak:"
for pct in 25 50 100; do
  awk -v a="${R[a_rss_$pct]}" -v g="${R[g_rss_$pct]}" -v n="${R[a_run_$pct]}" -v p=$pct \
    'BEGIN {printf "  %3d %%: (%.1f - %.1f) MB / %d = %.1f kB per running vehicle\n",
            p, a / 1024, g / 1024, n, (a - g) / n}'
done

if [[ -n $keep ]]; then
  mkdir -p "$keep"
  cp "$work"/rss.tsv "$work"/running.tsv "$work"/*.json "$work"/*.time "$keep"/
  echo "== samples and summaries kept in $keep"
fi
