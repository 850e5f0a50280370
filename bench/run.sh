#!/usr/bin/env bash
# bench/run.sh - the powertrain benchmarks, side by side in one run:
#  1. steps/s of the powertrain step (bench_step), against the 20 M target;
#  2. whole-process time of `aevsim range` on UDDS at 0.1 s versus SUMO's
#     emissionsDrivingCycle on the same cycle repeated the same number of
#     times at the same 0.1 s resolution (hyperfine, alternating runs).
# Usage: bench/run.sh [BUILD_DIR]   (needs hyperfine and sumo installed)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$here/build}
vehicle=$here/vehicles/paper-aev.xml
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "== machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2)"
echo "== 1. powertrain step"
"$build/bench_step" "$vehicle" 2
# Instructions per step: a count, not a time, so it does not depend on load.
steps=$("$build/bench_step" "$vehicle" --passes 20 2>/dev/null | cut -d' ' -f1)
valgrind --tool=callgrind --callgrind-out-file="$work/cg.out" \
  "$build/bench_step" "$vehicle" --passes 20 >/dev/null 2>"$work/cg.log"
refs=$(grep -o 'refs: *[0-9,]*' "$work/cg.log" | tr -dc 0-9)
echo "instructions per step (callgrind, whole process / $steps steps): $((refs / steps))"

echo "== 2. aevsim range vs emissionsDrivingCycle, UDDS at 0.1 s"
cycles=$("$build/aevsim" range --vehicle "$vehicle" --cycle udds --json |
  python3 -c 'import json,sys; print(int(json.load(sys.stdin)["whole_cycles"]) + 1)')
echo "aevsim range drives $cycles UDDS cycles (whole + the partial one)"
# The same work for SUMO: UDDS repeated $cycles times, resampled to 0.1 s.
python3 - "$here/data/cycles/udds.csv" "$cycles" "$work/udds-rep.csv" <<'PY'
import csv, sys
src, reps, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
rows = [(float(r["cycSecs"]), float(r["cycMps"])) for r in csv.DictReader(open(src))]
t_end = rows[-1][0]
with open(out, "w") as f:
    for rep in range(reps):
        for k in range(int(round(t_end * 10)) + (1 if rep == reps - 1 else 0)):
            t = k / 10.0
            i = min(int(t), len(rows) - 2)
            v = rows[i][1] + (t - rows[i][0]) * (rows[i + 1][1] - rows[i][1])
            f.write(f"{rep * t_end + t:.1f};{v:.4f}\n")
PY
echo "emissionsDrivingCycle input: $(wc -l < "$work/udds-rep.csv") rows"
hyperfine --warmup 2 --runs 10 -N --export-markdown "$work/range.md" \
  -n "aevsim range (UDDS x$cycles, dt 0.1 s)" \
  "$build/aevsim range --vehicle $vehicle --cycle udds --json" \
  -n "aevsim range + per-step CSV trace (like EDC's output)" \
  "$build/aevsim range --vehicle $vehicle --cycle udds --json --trace $work/trace.csv" \
  -n "emissionsDrivingCycle Energy (same timeline)" \
  "emissionsDrivingCycle -t $work/udds-rep.csv -e Energy/unknown --compute-a -o $work/edc.csv" \
  -n "emissionsDrivingCycle MMPEVEM BMW_i3 (same timeline)" \
  "emissionsDrivingCycle -t $work/udds-rep.csv --additional-files /usr/share/sumo/data/emissions/MMPEVEM/BMW_i3.xml --vtype BMW_i3 -e MMPEVEM --compute-a -o $work/edc2.csv"
cat "$work/range.md"
