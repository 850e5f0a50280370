#!/usr/bin/env bash
# reproduction.sh - every command whose output docs/reproduction.md quotes,
# grouped by experiment (the paper table first). Usage:
# scripts/reproduction.sh [BUILD]
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
aevsim=${1:-$here/build}/aevsim
veh=$here/vehicles/paper-aev.xml
run() { echo "\$ aevsim $*"; "$aevsim" "$@"; echo; }
field() { python3 -c "import json,sys; d=json.load(sys.stdin); print($1)"; }

(cd "$here" && run paper --vehicle vehicles/paper-aev.xml)

echo "== gear ratio: 0-100 km/h and top speed"
for g in 4.5 5.5 7 8.5; do
  a=$("$aevsim" accel --vehicle "$veh" --set transmission.gear_ratio=$g --json | field 'd["time_s"]')
  t=$("$aevsim" topspeed --vehicle "$veh" --set transmission.gear_ratio=$g --json | field '"%.1f" % d["top_speed_kmh"]')
  echo "gear_ratio=$g: 0-100 km/h $a s, top speed $t km/h"
done
echo

echo "== what the performance figures need"
run accel --vehicle "$veh" --set motor.max_torque_nm=350
run accel --vehicle "$veh" --set motor.max_torque_nm=430 --set motor.max_power_w=100000
run topspeed --vehicle "$veh" --set motor.max_power_w=100000
run accel --vehicle "$veh" --set motor.max_torque_nm=350 --set motor.max_power_w=250000
run topspeed --vehicle "$veh" --set motor.max_torque_nm=350 --set motor.max_power_w=250000

echo "== braking without regen: the 800 N friction limit"
run cycle --vehicle "$veh" --cycle udds --no-regen
run cycle --vehicle "$veh" --cycle udds --no-regen --set brakes.max_friction_force_n=2817
run range --vehicle "$veh" --no-regen --set brakes.max_friction_force_n=2817

echo "== regen efficiency needed for +23 %"
for r in 0.5 0.7 0.9 1.0; do
  km=$("$aevsim" range --vehicle "$veh" --set brakes.max_friction_force_n=2817 --set brakes.regen_efficiency=$r --json | field '"%.1f" % d["range_km"]')
  echo "regen_efficiency=$r (friction 2817 N): range $km km"
done
echo

echo "== the battery: 216 kWh read literally (600 Ah at 360 V)"
run range --vehicle "$veh" --set battery.capacity_ah=600

echo "== PI gains and the UDDS speed error"
for g in "1 0.1" "2 0.2" "3 0.3"; do
  set -- $g
  for dt in 0.01 0.1 0.2; do
    e=$("$aevsim" cycle --vehicle "$veh" --cycle udds --dt $dt --set driver.kp_per_mps=$1 --set driver.ki_per_m=$2 --json | field '"%.2f km/h (%.2f %%)" % (d["max_error_kmh"], d["max_error_pct"])')
    echo "kp=$1 ki=$2 dt=$dt: max error $e"
  done
done

echo
echo "== where the energy goes on one UDDS (energy_j, kWh)"
"$aevsim" cycle --vehicle "$veh" --cycle udds --json | field '" ".join("%s %.2f" % (k, v / 3.6e6) for k, v in d["energy_j"].items())'

echo
echo "== the imposed speed (the SUMO coupling's mode) against the PI driver"
"$aevsim" cycle --vehicle "$veh" --cycle udds --driver exact --json | field '"exact: %.1f Wh/km" % d["wh_per_km"]'
