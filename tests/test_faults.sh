#!/usr/bin/env bash
# test_faults.sh SRC TMP - runs that meet faults end with a clear message and
# a non-zero exit, and leave outputs that are whole and valid up to the last
# finished step and marked incomplete (run.json, battery.xml's comment).
#   - values no vehicle can have, from the fake shim (tests/fake_sumo_shim.c,
#     $FAKE_SHIM): NaN/inf/negative/absurd speeds, NaN/impossible slopes,
#     a teleport, a vehicle another TraCI client removes, the end time of a
#     SUMO connected to; a throw in a step and in a command; SIGTERM; SIGINT
#     and SIGTERM while SUMO does not answer (in a read, between two reads,
#     and a step no signal ends), to sumo and compare
#   - with the real SUMO (AEV_HAVE_SUMO=1): a refused port, a scenario error
#     in the middle of the run (libsumo throws; the TraCI SUMO quits), the
#     TraCI SUMO process killed from here, SIGINT and SIGTERM to aevsim, and
#     while its TraCI SUMO is stopped (SIGSTOP; started by aevsim, or
#     connected to), a --connect peer that never answers, a SUMO that waits
#     for a second client
# Env: AEVSIM, FAKE_SHIM, AEV_HAVE_SUMO.
set -u
SRC=$1
TMP=$2
. "$SRC/tests/lib.sh"
prepare_sumo_run
PY=$SRC/tests/faults_check.py
OUT=$TMP/out.txt
ERR=$TMP/err.txt
VEH=$SRC/vehicles/paper-aev.xml

# fake NAME SCRIPT ARGS...: aevsim sumo on the fake shim's scripted scenario
# (--connect: no sumocfg), JSON summary on stdout.
fake() {
  local name=$1 script=$2
  shift 2
  AEV_FAKE_SUMO=$script AEVSIM_SUMO_SHIM=$FAKE_SHIM run sumo --connect \
    localhost:1 --vehicle "${FAKE_VEH:-$VEH}" --outdir "$TMP/$name" --quiet --json "$@"
}

# status NAME WANT: the exit status of the last run.
status() {
  if [ "$rc" -eq "$2" ]; then ok "$1: exit $2"; else
    fail "$1" "exit $rc, want $2; stderr: $(excerpt "$ERR")"
  fi
}

# says NAME TEXT...: stderr holds every TEXT.
says() {
  local name=$1 t
  shift
  for t in "$@"; do
    if ! grep -qF -- "$t" "$ERR"; then
      fail "$name" "stderr lacks '$t': $(excerpt "$ERR")"
      return
    fi
  done
  ok "$name: says $*"
}

no_nan_stdout() {
  if grep -qiE '(^|[^a-z])(nan|inf)([^a-z]|$)' "$OUT"; then
    fail "$1" "stdout has NaN/inf: $(excerpt "$OUT")"
  else ok "$1: no NaN/inf in the summary"; fi
}

# wait_for PID FILE LINES: until FILE has LINES lines (or PID ended, or 60 s).
wait_for() {
  local i
  for ((i = 0; i < 1200; i++)); do
    kill -0 "$1" 2>/dev/null || return 1
    [ -f "$2" ] && [ "$(wc -l <"$2")" -ge "$3" ] && return 0
    sleep 0.05
  done
  return 1
}

# no_step LABEL DIR REASON: the outputs in DIR are whole and say the run was
# stopped before its first step (run.json: incomplete, 0 steps, no last
# step, a reason that starts with REASON).
no_step() {
  pycheck "$1" outputs "$2" incomplete
  if python3 -c '
import json, sys
r = json.load(open(sys.argv[1] + "/run.json"))
sys.exit(not (r["steps"] == 0 and r["last_step_s"] is None and r["reason"].startswith(sys.argv[2])))
' "$2" "$3" 2>/dev/null; then
    ok "$1: run.json says the run was stopped with no step ($3...)"
  else fail "$1" "run.json: $(excerpt "$2/run.json")"; fi
}

# signal_and_wait PID SIG: sends SIG to PID and waits for it to end; its exit
# status in $rc, the seconds that took in $took.
signal_and_wait() {
  local t0
  t0=$(date +%s)
  kill -"$2" "$1"
  wait "$1"
  rc=$?
  took=$(($(date +%s) - t0))
}

# launch NAME CMD...: CMD in the background, stdout and stderr in
# $TMP/NAME.out and .err, its pid in $TMP/NAME.pid; once it has ended, its
# exit status in $TMP/NAME.rc and then the time in $TMP/NAME.end. (Runs
# side by side each keep their own end time.)
launch() {
  local name=$1 i
  shift
  rm -f "$TMP/$name".{pid,rc,end,t0}
  (
    "$@" >"$TMP/$name.out" 2>"$TMP/$name.err" &
    echo $! >"$TMP/$name.pid"
    wait $!
    echo $? >"$TMP/$name.rc"
    echo "$EPOCHREALTIME" >"$TMP/$name.end"
  ) &
  for ((i = 0; i < 100; i++)); do
    [ -s "$TMP/$name.pid" ] && break
    sleep 0.05
  done
}

# await_text NAME TEXT: until the launched run's stderr holds TEXT (or it
# ended, or 30 s); 0 if it does.
await_text() {
  local i
  for ((i = 0; i < 600; i++)); do
    grep -qF -- "$2" "$TMP/$1.err" 2>/dev/null && return 0
    [ -e "$TMP/$1.end" ] && return 1
    sleep 0.05
  done
  return 1
}

# signal_launched NAME SIG: sends SIG to the launched run, noting the time.
signal_launched() {
  echo "$EPOCHREALTIME" >"$TMP/$1.t0"
  kill -"$2" "$(cat "$TMP/$1.pid")"
}

# ended NAME: waits (up to 60 s) for the launched run to end; then its exit
# status in $rc, the seconds from its signal to its end in $took, and OUT
# and ERR name its files. 1 if it did not end (it is then killed).
ended() {
  local i
  OUT=$TMP/$1.out
  ERR=$TMP/$1.err
  for ((i = 0; i < 1200; i++)); do
    [ -s "$TMP/$1.end" ] && break
    sleep 0.05
  done
  if [ ! -s "$TMP/$1.end" ]; then
    kill -KILL "$(cat "$TMP/$1.pid")" 2>/dev/null
    return 1
  fi
  rc=$(cat "$TMP/$1.rc")
  took=$(awk -v a="$(cat "$TMP/$1.t0" 2>/dev/null || echo 0)" \
    -v b="$(cat "$TMP/$1.end")" 'BEGIN { printf "%.1f", b - a }')
}

# took_within NAME LO HI: the run ended LO to HI s after its signal.
took_within() {
  if awk -v t="$took" -v lo="$2" -v hi="$3" 'BEGIN { exit !(t >= lo && t <= hi) }'; then
    ok "$1: ended $took s after the signal (within $2-$3 s)"
  else fail "$1" "ended $took s after the signal, want $2-$3 s"; fi
}

# ---- values from SUMO (fake shim) -------------------------------------------

fake clean ""
status "clean fake run" 0
pycheck clean outputs "$TMP/clean" complete
pycheck clean json "$OUT" sumo_speeds_rejected 0

# car1 departs at 2 s and gains 1 m/s per step: 7 m/s at 9 s, 8 at 10 s.
for bad in nan inf -3 900; do
  fake "speed$bad" "speed=1@10:$bad"
  status "speed $bad from SUMO" 0
  no_nan_stdout "speed $bad"
  pycheck "speed $bad" json "$OUT" sumo_speeds_rejected 1
  pycheck "speed $bad" json "$OUT" sumo_slopes_rejected 0
  pycheck "speed $bad" value "$TMP/speed$bad" car1 10 speed_mps 7
  pycheck "speed $bad" value "$TMP/speed$bad" car1 11 speed_mps 9
  pycheck "speed $bad" column "$TMP/speed$bad" car1 sumo_values_rejected 1
  pycheck "speed $bad" column "$TMP/speed$bad" car0 sumo_values_rejected 0
  pycheck "speed $bad" outputs "$TMP/speed$bad" complete
done

for bad in nan -80; do
  fake "slope$bad" "slope=0@10:$bad"
  status "slope $bad from SUMO" 0
  pycheck "slope $bad" json "$OUT" sumo_slopes_rejected 1
  pycheck "slope $bad" value "$TMP/slope$bad" car0 10 grade 0
  pycheck "slope $bad" column "$TMP/slope$bad" car0 sumo_values_rejected 1
  pycheck "slope $bad" outputs "$TMP/slope$bad" complete
done
# A steep but real slope is used, not rejected: the trace's grade is
# tan(-5 deg) in the sample of the step that read it.
fake slope-5 "slope=0@10:-5"
status "slope -5 from SUMO" 0
pycheck "slope -5" json "$OUT" sumo_slopes_rejected 0
pycheck "slope -5" value "$TMP/slope-5" car0 10 grade -0.0875

fake teleport "teleport=2@20"
status "teleport" 0
pycheck teleport json "$OUT" teleports 1
pycheck teleport column "$TMP/teleport" car2 teleports 1
if grep -q '^20.000,car2,teleported,' "$TMP/teleport/strandings.csv"; then
  ok "teleport: recorded in strandings.csv"
else fail teleport "no teleported event: $(excerpt "$TMP/teleport/strandings.csv")"; fi

# A car another TraCI client removes (it vanishes without arriving): its row
# says removed, it is not counted as arrived, the others finish.
fake vanish "vanish=1@20"
status "vehicle removed by another client" 0
pycheck vanish outputs "$TMP/vanish" complete
pycheck vanish column "$TMP/vanish" car1 completed 0
pycheck vanish column "$TMP/vanish" car1 removed 1
pycheck vanish column "$TMP/vanish" car1 arrival_s 20.000
pycheck vanish column "$TMP/vanish" car0 completed 1
pycheck vanish column "$TMP/vanish" car2 completed 1
pycheck vanish json "$OUT" removed 1
pycheck vanish json "$OUT" vehicles_arrived 2
if grep -q '^20.000,car1,removed,' "$TMP/vanish/strandings.csv"; then
  ok "vehicle removed by another client: a removed event in strandings.csv"
else fail "vehicle removed by another client" "no removed event: $(excerpt "$TMP/vanish/strandings.csv")"; fi

# The same for a car aevsim did not equip (car0; --equip-ids equips the two
# others): its departure was counted, so the vehicles running drop when it
# goes: 2 at most (car1 departs as car0 leaves, then car2), not 3; nobody
# equipped was removed.
AEV_FAKE_SUMO="vanish=0@2" AEVSIM_SUMO_SHIM=$FAKE_SHIM run sumo --connect \
  localhost:1 --equip-ids "car1,car2=$VEH" --outdir "$TMP/vanishfree" --quiet --json
status "unequipped vehicle removed by another client" 0
pycheck vanishfree outputs "$TMP/vanishfree" complete
pycheck vanishfree json "$OUT" max_running 2
pycheck vanishfree json "$OUT" vehicles_departed 3
pycheck vanishfree json "$OUT" vehicles_equipped 2
pycheck vanishfree json "$OUT" removed 0

# A stranded car whose parking stop SUMO refuses: the refusal is recorded
# after the stranding, and is not a SoC-floor event of its own.
FAKE_VEH=$SRC/tests/fixtures/tiny-battery-aev.xml fake parkrefused \
  "vehicles=1,steps=300,refuse_stop=1"
status "parking stop refused" 0
pycheck parkrefused json "$OUT" soc_floor_events 1
pycheck parkrefused column "$TMP/parkrefused" car0 stranded 1
events=$(cut -d, -f2,3 "$TMP/parkrefused/strandings.csv" | tail -n +2 | tr '\n' ' ')
if [ "$events" = "car0,stranded car0,park-refused " ] &&
  [ "$(sed -n 2p "$TMP/parkrefused/strandings.csv" | cut -d, -f1)" = \
    "$(sed -n 3p "$TMP/parkrefused/strandings.csv" | cut -d, -f1)" ]; then
  ok "parking stop refused: strandings.csv has stranded then park-refused, at one time"
else fail "parking stop refused" "events: $events ($(excerpt "$TMP/parkrefused/strandings.csv"))"; fi

# A stranded car that SUMO teleports anyway (its stop was refused, as on a
# junction lane) is parked again where it lands: a second parking attempt
# (refused here too) follows the teleport, at its time. (--end: the run
# would otherwise end when only stranded cars are left.)
FAKE_VEH=$SRC/tests/fixtures/tiny-battery-aev.xml fake strandtele \
  "vehicles=1,steps=300,refuse_stop=1,teleport=0@100" --end 200
status "stranded car teleported" 0
events=$(cut -d, -f1,3 "$TMP/strandtele/strandings.csv" | tail -n +2 | tr '\n' ' ')
if [ "$events" = "59.000,stranded 59.000,park-refused 100.000,teleported 100.000,park-refused " ]; then
  ok "stranded car teleported: parked again where it lands"
else fail "stranded car teleported" "events: $events"; fi
pycheck strandtele column "$TMP/strandtele" car0 stranded 1

# A SUMO connected to that has an end time (getEndTime): the run stops at
# the last step before it, which SUMO under TraCI would not do by itself;
# --end replaces it.
fake connend "steps=100,end=20"
status "--connect, SUMO's end 20 s" 0
pycheck connend json "$OUT" time_s 19
pycheck connend outputs "$TMP/connend" complete
fake connendown "steps=100,end=20" --end 30
status "--connect, SUMO's end 20 s, --end 30" 0
pycheck connendown json "$OUT" time_s 29
# An end the running SUMO has reached already (the fake connects at 0 s):
# refused before any step or output, rather than run for one step past it.
fake connendpast "steps=100,at=50" --end 40
status "--connect, --end 40 at SUMO's time 50 s" 2
says "--connect, --end already reached" \
  "--end 40 s is not after the running SUMO's time, 50 s: no step would be run (give a later --end)"
if [ -e "$TMP/connendpast/run.json" ]; then
  fail "--connect, --end already reached: no outputs" "run.json was written"
else ok "--connect, --end already reached: no outputs"; fi
fake connendpast2 "steps=100,end=0"
status "--connect, SUMO's end 0 s at its time 0 s" 2
says "--connect, SUMO's end already reached" \
  "the running SUMO's end, 0 s, is not after its time, 0 s: no step would be run (give a later --end)"
fake connendlater "steps=100,at=50" --end 60
status "--connect at SUMO's time 50 s, --end 60" 0
pycheck connendlater json "$OUT" time_s 59

# ---- failures inside a run (fake shim) --------------------------------------

fake throw "fail=30"
status "libsumo throws in a step" 1
says "throw in a step" "failed in the step after t = 29.0 s" \
  "ProcessError thrown in simulationStep at 30 s" "run.json says \"incomplete\""
pycheck throw outputs "$TMP/throw" incomplete 29
pycheck throw column "$TMP/throw" car0 completed 0
pycheck throw json "$OUT" completed False

# The command fails half-way through the 20 s step (setAccel for car10,
# after the samples of the cars before it): the traces lose what
# that step had written and end at 19 s.
fake throwcall "vehicles=25,fail_call=20"
status "a command throws" 1
says "throw in a command" "TraCIException in a command at 20 s"
pycheck throwcall outputs "$TMP/throwcall" incomplete 19

AEV_FAKE_SUMO="steps=100000000,vehicles=20" AEVSIM_SUMO_SHIM=$FAKE_SHIM \
  "$AEVSIM" sumo --connect localhost:1 --vehicle "$VEH" --outdir \
  "$TMP/fterm" --quiet >"$OUT" 2>"$ERR" &
pid=$!
if wait_for "$pid" "$TMP/fterm/soc-trace.csv" 2000; then
  kill -TERM "$pid"
  wait "$pid"
  rc=$?
  status "SIGTERM (fake)" 143
  says "SIGTERM (fake)" "interrupted at t =" "by SIGTERM"
  pycheck fterm outputs "$TMP/fterm" incomplete
else
  wait "$pid"
  fail "SIGTERM (fake)" "the run ended or stalled before 2000 trace rows"
fi

# SUMO stops answering (the fake, from its step to 30 s), and a stop signal
# comes; the three ways, each with SIGINT and SIGTERM, run side by side:
#   stopped  the signal cuts the step's wait short (as a TraCI SUMO stopped
#            with SIGSTOP while aevsim waits for its answer): the run ends,
#            closes its outputs, and the close waits for SUMO until the grace
#            alarm cuts it short 10 s after the signal; the run's own
#            message, exit 130/143. (Before, aevsim gave up at 10 s with its
#            one line, without the run's message or summary.)
#   between  the signal came between two reads, so the step's wait goes on:
#            the alarm cuts it short at 10 s, the close's at 13 s; the same
#            end. (Before: killed at 10 s with battery.xml unclosed and
#            run.json "running".)
#   hang     the step waits through every signal (as a libsumo step that
#            does not end): after the last cut (16 s), 20 s after the signal,
#            aevsim gives up with its one line; the outputs are unclosed,
#            whole up to the last finished step.
# And compare, between, SIGTERM: the same as sumo.
for sig in INT TERM; do
  for how in stopped between hang; do
    launch "f$how-$sig" env AEV_FAKE_SUMO="$how=30" AEVSIM_SUMO_SHIM="$FAKE_SHIM" \
      "$AEVSIM" sumo --connect localhost:1 --vehicle "$VEH" \
      --outdir "$TMP/f$how-$sig" --quiet
  done
done
launch fcompare-TERM env AEV_FAKE_SUMO="between=30" AEVSIM_SUMO_SHIM="$FAKE_SHIM" \
  "$AEVSIM" compare --connect localhost:1 --vehicle "$VEH" \
  --outdir "$TMP/fcompare-TERM" --quiet
names="fstopped-INT fbetween-INT fhang-INT fstopped-TERM fbetween-TERM fhang-TERM fcompare-TERM"
for name in $names; do
  await_text "$name" "the step to 30 s waits for SUMO"
done
sleep 0.2
for name in $names; do
  signal_launched "$name" "${name##*-}"
done
for name in $names; do
  sig=${name##*-}
  how=${name%-*}
  how=${how#f}
  cmd=sumo
  [ "$how" = compare ] && cmd=compare how=between
  want=130
  [ "$sig" = TERM ] && want=143
  label="$cmd, SUMO not answering ($how, fake), SIG$sig"
  if ! ended "$name"; then
    fail "$label" "the fake never waited, or the run did not end: $(excerpt "$TMP/$name.err")"
    continue
  fi
  status "$label" "$want"
  if [ "$how" = hang ]; then
    took_within "$label" 19.5 22.5
    says "$label" \
      "aevsim sumo: gave up waiting for SUMO 20 s after SIG$sig (the run did not end, though its waits for SUMO were cut short from 10 s on): the outputs, if any, end at the last finished step; run.json says \"incomplete\" if they were closed, \"running\" if not"
    if [ ! -s "$OUT" ] && [ "$(grep -c '^aevsim sumo:' "$ERR")" -eq 1 ]; then
      ok "$label: that one line on stderr, no summary"
    else fail "$label" "stdout: '$(excerpt "$OUT")'; stderr: $(excerpt "$ERR")"; fi
    pycheck "$name" unclosed "$TMP/$name" 29
  else
    if [ "$how" = stopped ]; then took_within "$label" 9.5 12.5; else
      took_within "$label" 12.5 15.5; fi
    outdir=$TMP/$name
    [ "$cmd" = compare ] && outdir=$TMP/$name/sumo
    says "$label" "fake: the close waits for SUMO" "fake: the close was cut short" \
      "aevsim $cmd: interrupted at t = 29.00 s (after 29 steps) by SIG$sig" \
      "aevsim $cmd: the outputs in $outdir end at the last finished step; run.json says \"incomplete\""
    if grep -q "gave up" "$ERR" || ! grep -q "INCOMPLETE" "$OUT"; then
      fail "$label" "not the run's own end: stdout '$(excerpt "$OUT")'; stderr: $(excerpt "$ERR")"
    else ok "$label: the run's own message and its summary (INCOMPLETE), no grace line"; fi
    pycheck "$name" outputs "$outdir" incomplete 29
  fi
done
OUT=$TMP/out.txt
ERR=$TMP/err.txt

# A SIGTERM that comes just after compare's SUMO part has ended (the fake
# shim sends it as the simulation closes): compare stops there, exit 143,
# the SUMO outputs complete and no report; it had been ignored (exit 0).
AEV_FAKE_SUMO="term_on_close=1" AEVSIM_SUMO_SHIM=$FAKE_SHIM run compare \
  --connect localhost:1 --vehicle "$VEH" --outdir "$TMP/cterm" --quiet --json
status "SIGTERM after compare's SUMO part" 143
says "SIGTERM after compare's SUMO part" "SIGTERM: stopped after the SUMO run had ended" \
  "the report were not written" "$TMP/cterm/sumo are complete"
pycheck cterm outputs "$TMP/cterm/sumo" complete
pycheck cterm json "$OUT" completed False
if [ -e "$TMP/cterm/report.html" ] || [ -e "$TMP/cterm/compare.csv" ]; then
  fail "SIGTERM after compare's SUMO part" "a report was written"
else ok "SIGTERM after compare's SUMO part: no report written"; fi

# ---- the real SUMO -----------------------------------------------------------

if [ "${AEV_HAVE_SUMO:-0}" != 1 ]; then
  echo "# no SUMO shim in this build: real-SUMO faults skipped"
  finish
  exit
fi

# A port nobody listens on.
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
run sumo --connect "localhost:$port" --vehicle "$VEH" --outdir "$TMP/refused" --quiet
status "refused port" 1
says "refused port" "cannot connect to SUMO at localhost:$port" \
  "no SUMO accepted the connection (is one running there with --remote-port $port?); libtraci's attempts are printed above" \
  "Connection refused"
if [ -e "$TMP/refused/run.json" ]; then fail "refused port" "outputs were opened"; else
  ok "refused port: no outputs opened"; fi

# The grid town with one more route file: a vehicle on edges the net lacks,
# read by SUMO only at about 200 s (routes load 200 s ahead).
mkdir -p "$TMP/bad" && cp "$SRC"/scenarios/grid/* "$TMP/bad/"
sed -i "s|../../nets|$SRC/nets|; s|value=\"grid.rou.xml\"|value=\"grid.rou.xml,bad.rou.xml\"|" \
  "$TMP/bad/grid.sumocfg"
cat >"$TMP/bad/bad.rou.xml" <<'EOF'
<routes>
    <vehicle id="fine" type="car" depart="300">
        <route edges="C1D1 D1D2"/>
    </vehicle>
    <vehicle id="broken" type="car" depart="700">
        <route edges="no_such_edge"/>
    </vehicle>
</routes>
EOF
for backend in libsumo traci; do
  run sumo -c "$TMP/bad/grid.sumocfg" --vehicle "$VEH" --backend "$backend" \
    --outdir "$TMP/bad-$backend" --quiet
  status "scenario error mid-run ($backend)" 1
  if [ "$backend" = libsumo ]; then
    says "scenario error ($backend)" "failed in the step after t = 209.0 s" "no_such_edge"
  else
    says "scenario error ($backend)" "failed in the step after t = 209.0 s" \
      "the connection to the SUMO process broke" "no_such_edge"
  fi
  pycheck "bad-$backend" outputs "$TMP/bad-$backend" incomplete 209
done

# The TraCI SUMO killed (SIGKILL) from here in the middle of the run.
mkdir -p "$TMP/kill" && cp "$SRC"/scenarios/grid/* "$TMP/kill/"
sed -i "s|../../nets|$SRC/nets|" "$TMP/kill/grid.sumocfg"
"$AEVSIM" sumo -c "$TMP/kill/grid.sumocfg" --vehicle "$VEH" --backend traci \
  --sumo-arg --step-length --sumo-arg 0.1 --outdir "$TMP/killed" --quiet \
  >"$OUT" 2>"$ERR" &
pid=$!
if wait_for "$pid" "$TMP/killed/soc-trace.csv" 1000; then
  child=$(pgrep -f -- "-c $TMP/kill/grid.sumocfg" | grep -vx "$pid" | head -n 1)
  if [ -n "$child" ]; then
    kill -KILL "$child"
    wait "$pid"
    rc=$?
    status "TraCI SUMO killed" 1
    says "TraCI SUMO killed" "SUMO (traci) failed" \
      "the connection to the SUMO process broke"
    pycheck killed outputs "$TMP/killed" incomplete
  else
    kill -KILL "$pid"
    wait "$pid"
    fail "TraCI SUMO killed" "no SUMO process found"
  fi
else
  wait "$pid"
  fail "TraCI SUMO killed" "the run ended or stalled before 1000 trace rows"
fi

# SIGINT and SIGTERM to aevsim itself, with each backend.
for sig in INT TERM; do
  for backend in libsumo traci; do
    name=sig$sig-$backend
    # LeakSanitizer's own tracer can crash (signal 11 in its stop-the-world
    # step) at the exit of an interrupted run, as at the end of test_sumo's
    # libsumo runs (tests/CMakeLists.txt), and the crash turns exit 130/143
    # into 1: seen with libsumo in a sanitized CI run, and on 2026-12-21
    # with traci (SIGTERM, 2 of 7 runs of a sanitized build; 0 of 7 for the
    # commit before, within chance). So no leak check here for either
    # backend; without the sanitizers ASAN_OPTIONS does nothing.
    # test_valgrind's sumo-sigint and sumo-sigint-traci runs check the
    # interrupted exit of both backends for leaks instead.
    leaks=detect_leaks=0
    ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}$leaks" \
      "$AEVSIM" sumo -c "$TMP/kill/grid.sumocfg" --vehicle "$VEH" \
        --backend "$backend" --sumo-arg --step-length --sumo-arg 0.1 \
        --outdir "$TMP/$name" --quiet >"$OUT" 2>"$ERR" &
    pid=$!
    if wait_for "$pid" "$TMP/$name/soc-trace.csv" 1000; then
      kill -"$sig" "$pid"
      wait "$pid"
      rc=$?
      want=130
      [ "$sig" = TERM ] && want=143
      status "SIG$sig ($backend)" "$want"
      says "SIG$sig ($backend)" "interrupted at t =" "by SIG$sig"
      pycheck "$name" outputs "$TMP/$name" incomplete
      if pgrep -f -- "-c $TMP/kill/grid.sumocfg" >/dev/null; then
        fail "SIG$sig ($backend)" "a SUMO process outlived aevsim"
      else ok "SIG$sig ($backend): no SUMO process left"; fi
    else
      wait "$pid"
      fail "SIG$sig ($backend)" "the run ended or stalled before 1000 trace rows"
    fi
  done
done

# A TraCI SUMO that stops answering (SIGSTOP from here) in the middle of the
# run, then a stop signal to aevsim: SIGINT and SIGTERM to runs on their own
# copies of the scenario, and SIGINT to a run with --connect to a SUMO
# started here, side by side. The signal cuts a wait for SUMO short (or,
# when it came between two reads, the grace alarm does 10 s after it), the
# run ends and closes its outputs, the close waits for SUMO until the
# alarm cuts it short (10 or 13 s after the signal), and the run's own
# message is printed. The SUMO aevsim started did not answer the close: it
# is killed at once, none is left. The SUMO connected to is not aevsim's:
# it is left as it is, stopped. (Before: aevsim gave up at 10 s with its
# grace line, the summary and the run's message unprinted, and left its
# stopped SUMO behind.) No leak check, as for SIGINT (traci) above.
leaks=detect_leaks=0
for sig in INT TERM; do
  mkdir -p "$TMP/rstop-$sig-sc" && cp "$SRC"/scenarios/grid/* "$TMP/rstop-$sig-sc/"
  sed -i "s|../../nets|$SRC/nets|" "$TMP/rstop-$sig-sc/grid.sumocfg"
  launch "rstop-$sig" env ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}$leaks" \
    "$AEVSIM" sumo -c "$TMP/rstop-$sig-sc/grid.sumocfg" --vehicle "$VEH" \
    --backend traci --sumo-arg --step-length --sumo-arg 0.1 \
    --outdir "$TMP/rstop-$sig" --quiet
done
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
sumo -c "$TMP/kill/grid.sumocfg" --step-length 0.1 --remote-port "$port" \
  >"$TMP/rconn-sumo.log" 2>&1 &
server=$!
sleep 1 # it loads its net before it listens (libtraci retries for 2 s more)
launch rconn-INT env ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}$leaks" \
  "$AEVSIM" sumo --connect "localhost:$port" --vehicle "$VEH" \
  --outdir "$TMP/rconn-INT" --quiet
started=1
for name in rstop-INT rstop-TERM rconn-INT; do
  wait_for "$(cat "$TMP/$name.pid")" "$TMP/$name/soc-trace.csv" 1000 || started=0
done
child_INT=$(pgrep -P "$(cat "$TMP/rstop-INT.pid")" -x sumo)
child_TERM=$(pgrep -P "$(cat "$TMP/rstop-TERM.pid")" -x sumo)
if [ "$started" = 1 ] && [ -n "$child_INT" ] && [ -n "$child_TERM" ]; then
  kill -STOP "$child_INT" "$child_TERM" "$server"
  sleep 0.3
  for name in rstop-INT rstop-TERM rconn-INT; do
    signal_launched "$name" "${name##*-}"
  done
  for name in rstop-INT rstop-TERM rconn-INT; do
    sig=${name##*-}
    want=130
    [ "$sig" = TERM ] && want=143
    label="SIG$sig while the TraCI SUMO is stopped"
    [ "$name" = rconn-INT ] && label="$label (--connect)"
    if ! ended "$name"; then
      fail "$label" "the run did not end: $(excerpt "$TMP/$name.err")"
      continue
    fi
    status "$label" "$want"
    took_within "$label" 9.5 16.5
    says "$label" "aevsim sumo: interrupted at t =" "by SIG$sig" \
      "aevsim sumo: the outputs in $TMP/$name end at the last finished step; run.json says \"incomplete\""
    if grep -q "gave up" "$ERR" || ! grep -q "INCOMPLETE" "$OUT"; then
      fail "$label" "not the run's own end: stdout '$(excerpt "$OUT")'; stderr: $(excerpt "$ERR")"
    else ok "$label: the run's own message and its summary (INCOMPLETE), no grace line"; fi
    pycheck "$name" outputs "$TMP/$name" incomplete
  done
  for sig in INT TERM; do
    child=child_$sig
    if kill -0 "${!child}" 2>/dev/null; then
      fail "SIG$sig while the TraCI SUMO is stopped" "the stopped SUMO outlived aevsim"
      kill -KILL "${!child}"
    else ok "SIG$sig while the TraCI SUMO is stopped: the SUMO it started was killed, none left"; fi
  done
  if [ "$(ps -o stat= -p "$server" | cut -c1)" = T ]; then
    ok "SIGINT while the TraCI SUMO is stopped (--connect): the SUMO connected to is left as it was (stopped)"
  else fail "SIGINT while the TraCI SUMO is stopped (--connect)" "the SUMO connected to: '$(ps -o stat= -p "$server")'"; fi
else
  fail "SIGINT/SIGTERM while the TraCI SUMO is stopped" "the runs did not reach 1000 trace rows, or no SUMO process found"
  for name in rstop-INT rstop-TERM rconn-INT; do
    kill -KILL "$(cat "$TMP/$name.pid")" 2>/dev/null
  done
fi
kill -KILL "$server" 2>/dev/null
wait "$server" 2>/dev/null
OUT=$TMP/out.txt
ERR=$TMP/err.txt

# A --connect peer that accepts the connection and never answers (a hung
# server): SIGINT cuts the wait for its first answer short, and aevsim ends
# at once, exit 130, saying so; the outputs say the run was stopped with no
# step. (Before: exit 1, "no SUMO accepted the connection"; until
# 2026-12-24 no output was opened.)
python3 - "$TMP/hung" <<'PY' &
import os, socket, sys, time
s = socket.socket()
s.bind(("127.0.0.1", 0))
s.listen(1)
open(sys.argv[1] + ".port", "w").write(str(s.getsockname()[1]))
c, _ = s.accept()
open(sys.argv[1] + ".accepted", "w").close()
time.sleep(60)
PY
peer=$!
for ((i = 0; i < 200; i++)); do
  [ -s "$TMP/hung.port" ] && break
  sleep 0.05
done
hport=$(cat "$TMP/hung.port")
launch hungpeer "$AEVSIM" sumo --connect "localhost:$hport" --vehicle "$VEH" \
  --outdir "$TMP/hungpeer" --quiet
for ((i = 0; i < 600; i++)); do
  [ -e "$TMP/hung.accepted" ] && break
  sleep 0.05
done
sleep 0.3
signal_launched hungpeer INT
label="SIGINT to a run whose --connect peer never answers"
if ended hungpeer; then
  status "$label" 130
  took_within "$label" 0 2
  says "$label" \
    "aevsim sumo: stopped by SIGINT: cannot connect to SUMO at localhost:$hport: a signal came before SUMO had answered"
  no_step "$label" "$TMP/hungpeer" \
    "interrupted before the first step: cannot connect to SUMO at localhost:$hport: a signal came before SUMO had answered"
else fail "$label" "the run did not end"; fi
kill "$peer" 2>/dev/null
wait "$peer" 2>/dev/null
OUT=$TMP/out.txt
ERR=$TMP/err.txt

# A TraCI SUMO that never answers (it waits for a second client that never
# comes): SIGTERM cuts aevsim's wait for SUMO's first answer short (or its
# wait for SUMO to accept the connection); the SUMO it started, which has
# simulated nothing and would wait for ever (SIGTERM does not end it
# there), is killed at once, and aevsim exits 143 at once, saying so; the
# outputs say the run was stopped with no step. (Before: stuck in the
# socket read until the 10 s grace ran out, then its grace line; its SUMO
# quit later, on the closed connection. Until 2026-12-24 no output was
# opened.)
"$AEVSIM" sumo -c "$TMP/kill/grid.sumocfg" --vehicle "$VEH" --backend traci \
  --sumo-arg --num-clients --sumo-arg 2 --outdir "$TMP/hang" --quiet \
  >"$OUT" 2>"$ERR" &
pid=$!
sleep 2
signal_and_wait "$pid" TERM
label="SIGTERM to a run whose SUMO never answers"
status "$label" 143
says "$label" \
  "aevsim sumo: stopped by SIGTERM: SUMO (traci) could not load $TMP/kill/grid.sumocfg: a signal came before SUMO had answered: the SUMO started was killed"
if grep -q "gave up" "$ERR"; then fail "$label" "the grace line: $(excerpt "$ERR")"; else
  ok "$label: no grace line"; fi
no_step "$label" "$TMP/hang" \
  "interrupted before the first step: SUMO (traci) could not load $TMP/kill/grid.sumocfg: a signal came before SUMO had answered"
if [ "$took" -le 2 ]; then
  ok "$label: ended $took s after the signal (at once)"
else
  fail "$label" "ended $took s after the signal, want at once"
fi
if pgrep -f -- "-c $TMP/kill/grid.sumocfg" >/dev/null; then
  fail "$label" "its SUMO outlived aevsim"
  pkill -f -- "-c $TMP/kill/grid.sumocfg"
else ok "$label: no SUMO process left"; fi

finish
