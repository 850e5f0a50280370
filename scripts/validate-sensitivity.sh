#!/usr/bin/env bash
# How much the unfitted assumptions of `aevsim validate` matter.
#
# Usage: scripts/validate-sensitivity.sh AEVSIM TRAIN.csv WORKDIR [VARIANT ...]
#
# For each variant, writes a copy of vehicles/epa-generic.xml with one value
# changed, refits the two global scalars on TRAIN.csv with leave-one-make-out
# cross-validation (`validate --fit --cross-validate`), then predicts the
# re-read rows (the rows whose MPGe columns are kWh/100 mi, which no fit sees)
# with the pair fitted on TRAIN.csv. Prints one markdown row per variant:
# fitted scale and regen share, in-sample, leave-one-make-out and re-read
# UDDS / HWFET medians of |error|. About 70 s a variant on one core.
# Without VARIANT arguments, runs all of them (listed below).
set -euo pipefail

if [ $# -lt 3 ]; then
  sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
aevsim=$1 train=$2 work=$3
shift 3
here=$(cd "$(dirname "$0")/.." && pwd)
base=$here/vehicles/epa-generic.xml

# name|sed expression on the shipped assumptions ("" for the shipped file)
variants=(
  'shipped|'
  'reference unit 100 kW|s/reference_power_w="150000"/reference_power_w="100000"/'
  'reference unit 170 kW|s/reference_power_w="150000"/reference_power_w="170000"/'
  'reference unit 175 kW|s/reference_power_w="150000"/reference_power_w="175000"/'
  'reference unit 200 kW|s/reference_power_w="150000"/reference_power_w="200000"/'
  'reference unit 250 kW|s/reference_power_w="150000"/reference_power_w="250000"/'
  'accessories 150 W|s/<auxiliary power_w="300"/<auxiliary power_w="150"/'
  'accessories 450 W|s/<auxiliary power_w="300"/<auxiliary power_w="450"/'
  'accessories 600 W|s/<auxiliary power_w="300"/<auxiliary power_w="600"/'
  'regen fade 0.2-1 m/s|s/regen_fade_low_mps="0.5" regen_fade_high_mps="2.0"/regen_fade_low_mps="0.2" regen_fade_high_mps="1.0"/'
  'regen fade 1-3 m/s|s/regen_fade_low_mps="0.5" regen_fade_high_mps="2.0"/regen_fade_low_mps="1.0" regen_fade_high_mps="3.0"/'
  'pack resistance 40 mOhm|s/internal_resistance_ohm="0.08"/internal_resistance_ohm="0.04"/'
  'pack resistance 160 mOhm|s/internal_resistance_ohm="0.08"/internal_resistance_ohm="0.16"/'
  'charger 0.85|s/<charger efficiency="0.9"/<charger efficiency="0.85"/'
  'charger 0.95|s/<charger efficiency="0.9"/<charger efficiency="0.95"/'
  'gear 95 %|s/gear_ratio="9.0" efficiency="0.97"/gear_ratio="9.0" efficiency="0.95"/'
  'rotating mass 4 %|s/rotating_mass_factor="1.02"/rotating_mass_factor="1.04"/'
  'gear ratio 8:1|s/gear_ratio="9.0"/gear_ratio="8.0"/'
  'gear ratio 10:1|s/gear_ratio="9.0"/gear_ratio="10.0"/'
  'wheel radius 0.32 m|s/wheel_radius_m="0.34"/wheel_radius_m="0.32"/'
  'wheel radius 0.36 m|s/wheel_radius_m="0.34"/wheel_radius_m="0.36"/'
  'base speed 4250 rpm|s/max_torque_nm="334"/max_torque_nm="418"/'
  'base speed 6400 rpm|s/max_torque_nm="334"/max_torque_nm="278"/'
)

median_of() { # FILE LABEL: the median figure of the line starting with LABEL
  grep -E "^  $2" "$1" | sed -E 's/.*median ([0-9.]+) %.*/\1/'
}

mkdir -p "$work"
echo "| variant | fitted scale, regen share | in sample UDDS / HWFET | leave one make out UDDS / HWFET | re-read rows UDDS / HWFET |"
echo "|---|---|---|---|---|"
for v in "${variants[@]}"; do
  name=${v%%|*} expr=${v#*|}
  if [ $# -gt 0 ]; then
    wanted=0
    for w in "$@"; do [ "$w" = "$name" ] && wanted=1; done
    [ $wanted = 1 ] || continue
  fi
  slug=$(echo "$name" | tr -c 'A-Za-z0-9\n' '-')
  xml=$work/$slug.xml
  cp "$base" "$xml"
  if [ -n "$expr" ]; then
    sed -i "$expr" "$xml"
    if cmp -s "$base" "$xml"; then
      echo "validate-sensitivity: variant '$name' changed nothing in $base" >&2
      exit 1
    fi
  fi
  "$aevsim" validate --epa "$train" --assumptions "$xml" --fit \
    --cross-validate --no-plots --outdir "$work/$slug" >"$work/$slug.txt"
  "$aevsim" validate --epa "$work/$slug/reread.csv" --train "$train" \
    --assumptions "$xml" --fit --no-plots >"$work/$slug-reread.txt"
  fit=$(sed -nE 's/.*loss-model scale ([0-9.]+), regen share ([0-9.]+),.*/\1, \2/p' "$work/$slug.txt")
  printf '| %s | %s | %s / %s %% | %s / %s %% | %s / %s %% |\n' "$name" "$fit" \
    "$(median_of "$work/$slug.txt" 'UDDS \|')" \
    "$(median_of "$work/$slug.txt" 'HWFET \|')" \
    "$(median_of "$work/$slug.txt" 'leave-make-out UDDS')" \
    "$(median_of "$work/$slug.txt" 'leave-make-out HWFET')" \
    "$(median_of "$work/$slug-reread.txt" 'UDDS \|')" \
    "$(median_of "$work/$slug-reread.txt" 'HWFET \|')"
done
