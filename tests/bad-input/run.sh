#!/usr/bin/env bash
# tests/bad-input/run.sh - every row of docs/errors.md run as a case: aevsim
# given one wrong input must exit with the documented status and say what
# is wrong, and must not crash, print NaN as a result or leave a half-written
# output.
#
# Usage: AEVSIM=/path/to/aevsim bash run.sh [--case ID] SOURCE_DIR SCRATCH_DIR
#
# The cases are the rows of cases.tsv (next to this script), tab-separated:
#   id        the case name (ctest: bad_input.ID)
#   needs     "-", or a comma-separated list of: sumo (registered only in a
#             build with the SUMO shim; skipped here without it), notroot
#             (skipped when run as root, who can read any file)
#   class     the input class (vehicle XML, cycle CSV, EPA CSV, CLI option,
#             sumocfg)
#   wrong     what is wrong with it
#   exit      the expected exit status
#   keywords  " | "-separated texts that must all appear in stderr
#             (case-sensitive); name the file, line and field
#   setup     "-", or the name of a setup_* function below that makes the
#             input in the case's scratch folder (huge or unreadable files)
#   outputs   "-", or " | "-separated checks of outputs: absent:PATH (must
#             not exist) or whole:PATH (every file in it ends with a
#             newline and XML files are closed) or same:A=B (file A is
#             still byte for byte B, an input left intact); no *.tmp file may be left
#             anywhere in the scratch folder in any case
#   command   aevsim's arguments, split at spaces; @NOARGS@ for none
# In keywords, outputs and command, @F@ is tests/bad-input/files, @SRC@ the
# source tree, @T@ the case's scratch folder (the working directory of the
# run), @VEH@ vehicles/paper-aev.xml, @X4096@ 4096 x's (a name longer
# than a path can be), and @D1K@ and @D4K@ folders under @T@ nested 1004 and
# 4019 bytes deep, as relative paths (setup deep_folders makes them).
#
# Each case runs in SCRATCH_DIR/ID (emptied first), with a time limit. Prints
# "ok - ID", "FAIL - ID: why" or "skip - ID: why" per case, then a summary;
# exits 1 if any case failed. With --case, runs that case only and exits 77
# when it is skipped (ctest's SKIP_RETURN_CODE).
set -u

usage() {
  echo "usage: AEVSIM=/path/to/aevsim bash run.sh [--case ID] SOURCE_DIR SCRATCH_DIR" >&2
  exit 2
}

only=
if [ "${1:-}" = "--case" ]; then
  only=${2:?$(usage)}
  shift 2
fi
[ $# -eq 2 ] || usage
SRC=$(cd "$1" && pwd) || exit 2
mkdir -p "$2" || exit 2
TMP=$(cd "$2" && pwd) || exit 2
AEVSIM=${AEVSIM:?set AEVSIM to the aevsim binary}
case $AEVSIM in
/*) ;;
*) AEVSIM=$(cd "$(dirname "$AEVSIM")" && pwd)/$(basename "$AEVSIM") ;;
esac
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
HERE=$SRC/tests/bad-input
CASES=$HERE/cases.tsv
F=$HERE/files
VEH=$SRC/vehicles/paper-aev.xml
X4096=$(printf 'x%.0s' $(seq 1 4096))
# deep N: N nested folder names of 200 bytes (a name may have 255).
deep() {
  local i d=
  for i in $(seq 1 "$1"); do
    d=$d${d:+/}deep-$(printf %02d "$i")-$(printf 'x%.0s' $(seq 1 192))
  done
  printf '%s' "$d"
}
D1K=$(deep 5)
D4K=$(deep 20)
TIME_LIMIT=${AEV_BAD_INPUT_TIMEOUT:-300}

[ -r "$CASES" ] || {
  echo "FAIL - cases.tsv: cannot read $CASES"
  exit 1
}

# ---- setups: inputs too big to commit, or that need a file mode ----

# A 50 MB cycle CSV of valid rows whose last row goes back in time.
setup_huge_cycle() {
  # at 0.2 s, so that 4e6 rows span 8e5 s, less than the longest cycle read
  awk 'BEGIN { print "time_s,speed_mps"
               for (i = 0; i < 4000000; i++)
                 printf "%d.%d,%d.5\n", i / 5, 2 * (i % 5), i % 30
               print "1,0" }' >"$T/huge.csv"
}

# One 50 MB line without a single separator.
setup_huge_line() {
  head -c 52428800 /dev/zero | tr '\0' '7' >"$T/line.csv"
}

# A 17 MB vehicle file (a comment that long): above the 16 MiB limit.
setup_huge_vehicle() {
  {
    printf '<aev-vehicle id="big">\n<!-- '
    head -c 17825792 /dev/zero | tr '\0' 'x'
    printf ' -->\n</aev-vehicle>\n'
  } >"$T/big.xml"
}

# An 11 MB attribute value in a file under the size limit.
setup_huge_attribute() {
  {
    printf '<aev-vehicle id="'
    head -c 11534336 /dev/zero | tr '\0' 'x'
    printf '"/>\n'
  } >"$T/attr.xml"
}

# A 20 MB EPA list of valid rows whose last row has a non-numeric weight.
setup_huge_epa() {
  local head row
  head=$(sed -n 1p "$F/epa-ok.csv")
  row=$(sed -n 2p "$F/epa-ok.csv")
  {
    printf '%s\n' "$head"
    awk -v row="$row" 'BEGIN { for (i = 0; i < 150000; i++) print row }'
    printf '%s\n' "$row" | sed 's/,5500,/,55,00,/'
  } >"$T/huge-epa.csv"
}

# Bad cycle and vehicle files in folders nested 1004 and 4019 bytes deep:
# their paths, as given (relative), are 1031 and 4046 bytes long, and 1028
# and 4043.
setup_deep_folders() {
  mkdir -p "$T/$D4K" &&
    cp "$F/cyc-time-backwards.csv" "$F/veh-mass-text.xml" "$T/$D1K/" &&
    cp "$F/cyc-time-backwards.csv" "$F/veh-mass-text.xml" "$T/$D4K/"
}

# Files nobody may read (the case is skipped for root).
setup_unreadable() {
  cp "$F/veh-ok.xml" "$T/locked.xml" && chmod 000 "$T/locked.xml"
  cp "$F/cyc-ok.csv" "$T/locked.csv" && chmod 000 "$T/locked.csv"
  cp "$F/epa-ok.csv" "$T/locked-epa.csv" && chmod 000 "$T/locked-epa.csv"
  cp "$F/sumo/ok.sumocfg" "$T/locked.sumocfg" && chmod 000 "$T/locked.sumocfg"
}

# Inputs where an output would go (each case checks the input is intact).
setup_inputs_in_outputs() {
  cp "$F/veh-ok.xml" "$T/veh.xml" && cp "$F/cyc-ok.csv" "$T/cyc.csv" &&
    cp "$F/cyc-ok.csv" "$T/trace.svg" && mkdir -p "$T/val" "$T/cmp" &&
    cp "$F/epa-ok.csv" "$T/val/validation.csv" &&
    cp "$F/cyc-ok.csv" "$T/cmp/representative-cycle.csv"
}

# Inputs of aevsim sumo inside its --outdir under an output's name: the
# vehicle file as battery.xml, a sumocfg (its files named absolutely) as
# run.json.
setup_sumo_inputs_in_outdir() {
  mkdir -p "$T/so" && cp "$F/veh-ok.xml" "$T/so/battery.xml" &&
    sed "s#\.\./\.\./\.\./\.\./#$F/../../../#" "$F/sumo/ok.sumocfg" >"$T/so/run.json"
}

# A folder where validate's table goes: the write fails after the run.
setup_table_is_folder() {
  mkdir -p "$T/val/validation.csv"
}

# A file where a folder is expected.
setup_file_not_folder() {
  echo "not a folder" >"$T/outfile"
}

# ---- checks ----

passed=0
failed=0
skipped=0

excerpt() { head -c 600 "$1" 2>/dev/null | tr '\n' ' '; }

# subst TEXT: TEXT with the @..@ names replaced.
subst() {
  local s=$1
  s=${s//@SRC@/"$SRC"}
  s=${s//@F@/"$F"}
  s=${s//@T@/"$T"}
  s=${s//@VEH@/"$VEH"}
  s=${s//@X4096@/"$X4096"}
  s=${s//@D1K@/"$D1K"}
  s=${s//@D4K@/"$D4K"}
  printf '%s' "$s"
}

have_sumo() {
  [ -n "${AEVSIM_SUMO_SHIM:-}" ] || [ -e "$(dirname "$AEVSIM")/libaev_sumo.so" ]
}

# check_whole PATH: a file or every file in a folder ends with a newline; an
# XML file has its closing root tag. Prints the first problem.
check_whole() {
  local p=$1 f
  [ -e "$p" ] || return 0
  while IFS= read -r -d '' f; do
    [ -s "$f" ] || continue
    if [ "$(tail -c 1 "$f" | od -An -c | tr -d ' ')" != '\n' ]; then
      echo "$f does not end with a newline (half-written)"
      return 1
    fi
    case $f in
    *.xml)
      if ! tail -n 3 "$f" | grep -q '</[A-Za-z_-]*>[[:space:]]*$'; then
        echo "$f is not closed (half-written XML)"
        return 1
      fi
      ;;
    esac
  done < <(find "$p" -type f -print0)
  return 0
}

# run_case LINE: runs one row; counts it; prints its verdict.
run_case() {
  local id needs class wrong want keywords setup outputs command as_user
  IFS=$'\t' read -r id needs class wrong want keywords setup outputs command <<<"$1"
  if [ -z "${command:-}" ] || ! [[ $want =~ ^[0-9]+$ ]]; then
    echo "FAIL - ${id:-?}: malformed row in cases.tsv (9 tab-separated columns needed)"
    failed=$((failed + 1))
    return
  fi
  # Root reads any file: as root, an unreadable-file case runs aevsim as
  # the unprivileged user nobody (setpriv, util-linux), else it is skipped.
  as_user=()
  case ",$needs," in
  *,notroot,*)
    if [ "$(id -u)" -eq 0 ]; then
      if command -v setpriv >/dev/null &&
        setpriv --reuid=65534 --regid=65534 --clear-groups test -x "$AEVSIM"; then
        as_user=(setpriv --reuid=65534 --regid=65534 --clear-groups)
      else
        echo "skip - $id: running as root, who can read any file, and user nobody cannot run $AEVSIM"
        skipped=$((skipped + 1))
        return
      fi
    fi
    ;;
  esac
  case ",$needs," in
  *,sumo,*)
    if ! have_sumo; then
      echo "skip - $id: aevsim was built without SUMO"
      skipped=$((skipped + 1))
      return
    fi
    ;;
  esac

  T=$TMP/$id
  chmod -R u+rwX "$T" 2>/dev/null
  rm -rf "$T" && mkdir -p "$T" || {
    echo "FAIL - $id: cannot make $T"
    failed=$((failed + 1))
    return
  }
  if [ "$setup" != "-" ]; then
    if ! declare -F "setup_$setup" >/dev/null; then
      echo "FAIL - $id: no setup function setup_$setup in run.sh"
      failed=$((failed + 1))
      return
    fi
    "setup_$setup" || {
      echo "FAIL - $id: setup_$setup failed"
      failed=$((failed + 1))
      return
    }
  fi

  local args=() words word
  words=()
  [ "$command" = "@NOARGS@" ] || read -r -a words <<<"$command"
  for word in ${words[@]+"${words[@]}"}; do
    args+=("$(subst "$word")")
  done
  local out=$T/.stdout err=$T/.stderr rc
  (cd "$T" && timeout "$TIME_LIMIT" ${as_user[@]+"${as_user[@]}"} "$AEVSIM" ${args[@]+"${args[@]}"} >"$out" 2>"$err")
  rc=$?

  local why=
  if [ "$rc" -eq 124 ]; then
    why="timed out after $TIME_LIMIT s"
  elif grep -qE 'ERROR: (AddressSanitizer|LeakSanitizer)|runtime error:|Segmentation fault|core dumped' "$err"; then
    why="sanitizer or crash report in stderr: $(excerpt "$err")"
  elif [ "$rc" -ge 128 ] && [ "$rc" -ne "$want" ]; then
    why="crashed (exit $rc, signal $((rc - 128))); stderr: $(excerpt "$err")"
  elif [ "$rc" -ne "$want" ]; then
    why="exit $rc, want $want; stderr: $(excerpt "$err")"
  fi
  if [ -z "$why" ] && [ "$keywords" != "-" ]; then
    local kw rest=$keywords
    while [ -n "$rest" ]; do
      kw=${rest%% | *}
      if [ "$kw" = "$rest" ]; then rest=; else rest=${rest#* | }; fi
      kw=$(subst "$kw")
      if ! grep -qF -- "$kw" "$err"; then
        why="stderr lacks '$kw': $(excerpt "$err")"
        break
      fi
    done
  fi
  # docs/errors.md: a usage error (status 2) is followed by the Try line.
  if [ -z "$why" ] && [ "$want" -eq 2 ] && ! grep -qF -- "Try 'aevsim " "$err"; then
    why="a usage error without the \"Try 'aevsim ... --help'\" line: $(excerpt "$err")"
  fi
  if [ -z "$why" ] && grep -qEiw -- '-?nan|-?inf(inity)?' "$out"; then
    why="stdout shows a NaN or infinite result: $(grep -Eiw -m 2 -- '-?nan|-?inf(inity)?' "$out" | tr '\n' ' ')"
  fi
  if [ -z "$why" ]; then
    local tmpfile
    tmpfile=$(find "$T" -name '*.tmp' -print -quit)
    [ -n "$tmpfile" ] && why="left a half-written output: $tmpfile"
  fi
  if [ -z "$why" ] && [ "$outputs" != "-" ]; then
    local check rest=$outputs path problem
    while [ -n "$rest" ]; do
      check=${rest%% | *}
      if [ "$check" = "$rest" ]; then rest=; else rest=${rest#* | }; fi
      path=$(subst "${check#*:}")
      case $check in
      absent:*)
        if [ -e "$path" ]; then
          why="$path exists; after this failure it must not"
          break
        fi
        ;;
      whole:*)
        if ! problem=$(check_whole "$path"); then
          why=$problem
          break
        fi
        ;;
      same:*)
        # same:A=B: file A is byte for byte B (an input left intact)
        if ! cmp -s "${path%%=*}" "${path#*=}"; then
          why="${path%%=*} is no longer its original ${path#*=}"
          break
        fi
        ;;
      *)
        why="unknown output check '$check' in cases.tsv"
        break
        ;;
      esac
    done
  fi

  if [ -n "$why" ]; then
    echo "FAIL - $id ($class: $wrong): $why"
    failed=$((failed + 1))
  else
    echo "ok - $id (exit $rc)"
    passed=$((passed + 1))
  fi
  chmod -R u+rwX "$T" 2>/dev/null
}

# ---- the cases ----

# CMake splits lines at ';' (file(STRINGS)), so the table must not hold one.
if grep -q ';' "$CASES"; then
  echo "FAIL - cases.tsv: has a ';' (line $(grep -n ';' "$CASES" | head -n 1 | cut -d: -f1)), which CMake would split at"
  exit 1
fi

found=0
declare -A seen=()
while IFS= read -r line || [ -n "$line" ]; do
  case $line in
  '' | '#'*) continue ;;
  "id"$'\t'*) continue ;; # the header
  esac
  id=${line%%$'\t'*}
  if [ -n "$only" ]; then
    [ "$id" = "$only" ] || continue
    found=1
    run_case "$line"
    break
  fi
  if [ -n "${seen[$id]:-}" ]; then
    echo "FAIL - $id: appears twice in cases.tsv"
    failed=$((failed + 1))
    continue
  fi
  seen[$id]=1
  found=$((found + 1))
  run_case "$line"
done <"$CASES"

if [ -n "$only" ]; then
  if [ "$found" -eq 0 ]; then
    echo "FAIL - $only: no such case in cases.tsv"
    exit 1
  fi
  [ "$failed" -gt 0 ] && exit 1
  [ "$skipped" -gt 0 ] && exit 77
  exit 0
fi
echo "$passed passed, $failed failed, $skipped skipped ($found cases)"
[ "$failed" -eq 0 ]
