# tests/lib.sh - the check helpers shared by the shell test scripts (sourced).
# Callers set OUT and ERR (files for a run's stdout and stderr) and may set
# RUN_PREFIX (an array, e.g. a timeout command) before calling run.

passed=0
failed=0
rc=0

ok() {
  echo "ok - $1"
  passed=$((passed + 1))
}
fail() {
  echo "FAIL - $1: $2"
  failed=$((failed + 1))
}

# A short excerpt of a file for a failure message.
excerpt() { head -c 400 "$1" 2>/dev/null | tr '\n' ' '; }

# run ARGS...: aevsim's stdout to $OUT, stderr to $ERR, exit status to $rc.
run() {
  ${RUN_PREFIX[@]+"${RUN_PREFIX[@]}"} "$AEVSIM" "$@" >"$OUT" 2>"$ERR"
  rc=$?
}

# expect NAME STATUS [TEXT...] -- ARGS...: runs aevsim with ARGS and checks
# the exit status and that stderr holds every TEXT (fixed strings).
expect() {
  local name=$1 want=$2 text
  local texts=()
  shift 2
  while [ $# -gt 0 ] && [ "$1" != "--" ]; do
    texts+=("$1")
    shift
  done
  shift
  run "$@"
  if [ "$rc" -ne "$want" ]; then
    fail "$name" "exit $rc, want $want; stderr: $(excerpt "$ERR")"
    return 1
  fi
  for text in ${texts[@]+"${texts[@]}"}; do
    if ! grep -qF -- "$text" "$ERR"; then
      fail "$name" "stderr lacks '$text': $(excerpt "$ERR")"
      return 1
    fi
  done
  ok "$name"
}

# The closing line, and the status: non-zero if any check failed.
finish() {
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ]
}

# pycheck NAME FUNCTION ARGS...: runs FUNCTION of the Python check script $PY (set by the caller), which prints
# "ok - ..." / "FAIL - ...: ..." lines; each is counted. A Python error or
# no verdict at all is a failure of NAME.
pycheck() {
  local name=$1 line n=0 st out
  shift
  out=$(python3 "$PY" "$@" 2>&1)
  st=$?
  while IFS= read -r line; do
    case $line in
    "ok - "*)
      echo "$line"
      passed=$((passed + 1))
      n=$((n + 1))
      ;;
    "FAIL - "*)
      echo "$line"
      failed=$((failed + 1))
      n=$((n + 1))
      ;;
    "") ;;
    *) echo "# $line" ;;
    esac
  done <<<"$out"
  if [ "$st" -ne 0 ] || [ "$n" -eq 0 ]; then
    fail "$name" "check script exited $st: $(printf '%s' "$out" | tail -n 3 | tr '\n' ' ')"
  fi
}

# prepare_sumo_run: the common start of the SUMO test scripts, after SRC,
# TMP and AEVSIM are set. SRC becomes absolute, SUMO_HOME and AEV_TESTS_DIR
# (tests/checklib.py) are exported, AEVSIM becomes absolute (so that it is
# still found with a PATH that lacks it) and exported, and TMP a fresh run/
# under the scratch dir, so that no file of an earlier run can stand in for
# one this run failed to write.
prepare_sumo_run() {
  export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
  SRC=$(cd "$SRC" && pwd) || exit 1
  export AEV_TESTS_DIR=$SRC/tests
  case $AEVSIM in
  /*) ;;
  *) AEVSIM=$(cd "$(dirname "$AEVSIM")" && pwd)/$(basename "$AEVSIM") ;;
  esac
  export AEVSIM
  mkdir -p "$TMP" || exit 1
  TMP=$(cd "$TMP" && pwd)/run
  rm -rf "$TMP" && mkdir -p "$TMP" || exit 1
}
