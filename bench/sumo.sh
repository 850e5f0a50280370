#!/usr/bin/env bash
# bench/sumo.sh - `aevsim sumo` on the real Bologna Pasubio scenario (~8800
# vehicles, 5400 s) against plain SUMO and SUMO's own battery device, side by
# side in one run: each round runs every configuration once, in the order
# A B C D E F G, so load on a shared machine hits all of them alike.
#   A  plain SUMO
#   B  SUMO with its battery device on every vehicle, no output
#   C  B with --battery-output (the comparable of our battery.xml)
#   D  aevsim sumo, libsumo, every passenger car equipped, traces off
#   E  D with the default outputs (soc-trace.csv and battery.xml every 1 s)
#   F  D with --backend traci
#   G  aevsim sumo, libsumo, nothing equipped: the libsumo loop alone
# Wall time and peak RSS from /usr/bin/time -f '%e %M' (plus %U %S: CPU time,
# which the other load on a shared machine disturbs less). For F, the sumo server
# is a separate process (libtraci starts it in the background, so it is not
# aevsim's child to wait for): a `sumo` wrapper first in PATH times it too, and
# F's RSS and CPU time are aevsim's plus sumo's.
# Usage: bench/sumo.sh [BUILD_DIR] [ROUNDS]   (defaults: build, 2; 3-4 min a round
# on the 2-core project machine, up to ~10 min under load)
# Smoke test of the script itself: END=300 bench/sumo.sh build 1 adds --end 300
# to every command (the figures are then not the benchmark's).
# shellcheck disable=SC2034  # the commands A..G are used through ${!c}
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$(cd "${1:-$here/build}" && pwd)
rounds=${2:-2}
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
cd "$here"                     # the commands below use paths relative to the root
cfg=scenarios/bologna/bologna.sumocfg
veh=vehicles/paper-aev.xml
aevsim=$build/aevsim
sumo_bin=$(command -v sumo) || { echo "sumo not found" >&2; exit 1; }
[[ -x $aevsim ]] || { echo "$aevsim not found: build first" >&2; exit 1; }
[[ -x /usr/bin/time ]] || { echo "/usr/bin/time not found (apt-get install time)" >&2; exit 1; }
[[ $rounds =~ ^[1-9][0-9]*$ ]] || { echo "ROUNDS must be a positive integer" >&2; exit 2; }
work=$(mktemp -d)              # every output goes here; deleted after each run
trap 'rm -rf "$work"' EXIT

echo "== machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
echo "== $(sumo --version | head -1)"
echo "== aevsim: $aevsim (sha256 $(sha256sum "$aevsim" | cut -c1-12), built $(date -r "$aevsim" '+%F %T'))"
echo "== scenario: $cfg, $rounds round(s), order A..G in each round"
echo "== free disk space for the outputs:"
df -h /tmp
free_kb=$(df -Pk "$work" | awk 'NR == 2 {print $4}')
big=1                          # C and E each write > 1 GB (deleted after the run)
if ((free_kb < 5 * 1024 * 1024)); then
  big=0
  echo "!! less than 5 GB free in $(dirname "$work"): skipping C and E (battery outputs > 1 GB)"
fi

# For F: time the sumo server that libtraci starts through the shell.
mkdir -p "$work/wrap"
cat > "$work/wrap/sumo" <<EOF
#!/bin/sh
exec /usr/bin/time -o "$work/server.time" -f '%e %M %U %S' "$sumo_bin" "\$@"
EOF
chmod +x "$work/wrap/sumo"

# The commands, by configuration letter (used through ${!c}).
A="sumo -c $cfg --no-step-log"
B="$A --device.battery.probability 1"
C="$B --battery-output TMP/sumo-battery.xml"
aev="$aevsim sumo -c $cfg"
D="$aev --vehicle $veh --outdir TMP/d --quiet --trace-period 86400"
E="$aev --vehicle $veh --outdir TMP/e --quiet --trace-period 1"
F="$aev --vehicle $veh --outdir TMP/f --quiet --trace-period 86400 --backend traci"
G="$aev --equip-prob 0=$veh --outdir TMP/g --quiet --trace-period 86400"
if [[ -n ${END:-} ]]; then
  for c in A B C D E F G; do printf -v "$c" '%s --end %s' "${!c}" "$END"; done
  echo "!! END=$END: smoke test, every run stops at $END s"
fi
configs=(A B C D E F G)
((big)) || configs=(A B D F G)
echo "== commands (TMP = a temporary directory, emptied after each run):"
for c in "${configs[@]}"; do echo "  $c  ${!c}"; done

# Warm the page cache with the net and routes (untimed), so A is not the one
# that reads them from disk.
sumo -c $cfg --no-step-log --end 1 > /dev/null 2>&1

results=$work/results.txt      # config round wall_s rss_kb cpu_s output_bytes
: > "$results"
echo "== runs (outputs = what the run wrote, measured before deleting it)"
for ((r = 1; r <= rounds; r++)); do
  for c in "${configs[@]}"; do
    cmd=${!c//TMP/$work/out}
    mkdir -p "$work/out"
    rm -f "$work/server.time"
    path=$PATH
    [[ $c == F ]] && path=$work/wrap:$PATH
    # $cmd unquoted on purpose: split into words (no path here has a space).
    # shellcheck disable=SC2086
    if ! PATH=$path /usr/bin/time -o "$work/time.txt" -f '%e %M %U %S' $cmd \
        > "$work/run.log" 2>&1; then
      echo "!! $c round $r failed: $cmd" >&2
      tail -20 "$work/run.log" >&2
      exit 1
    fi
    read -r wall rss usr sys < "$work/time.txt"
    cpu=$(awk -v u="$usr" -v s="$sys" 'BEGIN {printf "%.2f", u + s}')
    if [[ $c == F ]]; then
      # The server exits just after aevsim closes the connection.
      for _ in $(seq 100); do [[ -s $work/server.time ]] && break; sleep 0.2; done
      read -r _ srss susr ssys < "$work/server.time" ||
        { echo "!! no sumo server timing" >&2; exit 1; }
      scpu=$(awk -v u="$susr" -v s="$ssys" 'BEGIN {printf "%.2f", u + s}')
      echo "   F: aevsim $((rss / 1024)) MB, $cpu s CPU + sumo server $((srss / 1024)) MB, $scpu s CPU"
      rss=$((rss + srss))
      cpu=$(awk -v a="$cpu" -v b="$scpu" 'BEGIN {printf "%.2f", a + b}')
    fi
    bytes=$(du -sb "$work/out" | cut -f1)
    rm -rf "$work/out"
    echo "$c $r $wall $rss $cpu $bytes" >> "$results"
    printf '   round %d  %s  %7.2f s wall  %7.2f s CPU  %5d MB  outputs %s\n' "$r" "$c" \
      "$wall" "$cpu" $((rss / 1024)) "$(numfmt --to=iec "$bytes")"
  done
done

echo "== results (wall s per round; CPU = user + sys, mean; peak RSS = the largest over the rounds)"
python3 - "$results" "$rounds" <<'PY'
import sys
from collections import defaultdict
path, rounds = sys.argv[1], int(sys.argv[2])
wall, cpu, rss, out = defaultdict(list), defaultdict(list), defaultdict(int), defaultdict(int)
for line in open(path):
    c, r, w, m, u, b = line.split()
    wall[c].append(float(w)); cpu[c].append(float(u))
    rss[c] = max(rss[c], int(m)); out[c] = max(out[c], int(b))
what = {"A": "plain SUMO", "B": "SUMO + battery device", "C": "B + --battery-output",
        "D": "aevsim libsumo, traces off", "E": "aevsim libsumo, 1 s traces",
        "F": "aevsim traci, traces off", "G": "aevsim libsumo, none equipped"}
mean = {c: sum(v) / len(v) for c, v in wall.items()}
mcpu = {c: sum(v) / len(v) for c, v in cpu.items()}
head = ["config"] + [f"r{i + 1} s" for i in range(rounds)] + [
    "mean s", "vs A", "CPU s", "CPU vs A", "peak RSS MB", "outputs"]
print("| " + " | ".join(head) + " |")
print("|" + "---|" * len(head))
def size(b):
    return f"{b / 1e9:.2f} GB" if b >= 1e9 else f"{b / 1e6:.1f} MB" if b >= 1e6 else f"{b / 1e3:.0f} kB"
for c in "ABCDEFG":
    if c not in wall:
        continue
    cells = [f"{c}. {what[c]}"] + [f"{w:.2f}" for w in wall[c]] + [
        f"{mean[c]:.2f}", f"{mean[c] / mean['A']:.2f}x", f"{mcpu[c]:.2f}",
        f"{mcpu[c] / mcpu['A']:.2f}x",
        f"{rss[c] / 1024:.0f}" + (" (aevsim + sumo)" if c == "F" else ""), size(out[c])]
    print("| " + " | ".join(cells) + " |")
print()
def target(name, x, y, limit, text):
    if x not in mean or y not in mean:
        print(f"{name}: skipped ({x} or {y} not run)")
        return
    q = mean[x] / mean[y]
    print(f"{name}: {x}/{y} = {q:.3f} (target <= {limit}): {'PASS' if q <= limit else 'MISS'}"
          f"  {text}  [CPU time: {mcpu[x] / mcpu[y]:.3f}]")
target("D within 1.15x of A", "D", "A", 1.15, "aevsim (traces off) vs plain SUMO")
target("D no slower than B ", "D", "B", 1.0, "aevsim vs SUMO's battery device")
target("E no slower than C ", "E", "C", 1.0, "aevsim 1 s traces vs SUMO --battery-output")
target("F within 2.5x of D ", "F", "D", 2.5, "traci vs libsumo")
PY
