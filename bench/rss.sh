# bench/rss.sh - sourced by bench/memory.sh and bench/fleet.sh: the RSS
# sampling of a running aevsim.

# time_child TPID: the pid of the process /usr/bin/time (TPID) started, in
# $pid; exits the script when none appears within 5 s.
time_child() {
  pid=
  for _ in $(seq 100); do
    pid=$(cat "/proc/$1/task/$1/children" 2>/dev/null | awk '{print $1}') || true
    [[ -n $pid ]] && break
    sleep 0.05
  done
  [[ -n $pid ]] || { echo "could not find the aevsim process" >&2; exit 1; }
}

# poll_rss PID TRACE OUT: every 0.5 s until PID ends, appends to OUT
# "wall_s vmrss_kb vmhwm_kb sim_s" (tab-separated), sim_s being the time of
# the last whole row of TRACE (soc-trace.csv), -1 before there is one.
# Builtins only, but tail and sleep.
poll_rss() {
  local p=$1 trace=$2 out=$3 rss hwm k v sim n lines
  printf 'wall_s\tvmrss_kb\tvmhwm_kb\tsim_s\n' > "$out"
  while :; do
    rss='' hwm=''
    { while read -r k v _; do
        case $k in VmRSS:) rss=$v ;; VmHWM:) hwm=$v ;; esac
      done < "/proc/$p/status"; } 2>/dev/null || break
    [[ -n $rss ]] || break                     # a zombie has no VmRSS
    sim=-1
    if [[ -s $trace ]]; then
      mapfile -t lines < <(tail -c 8192 "$trace")
      n=${#lines[@]}
      if ((n >= 2)); then sim=${lines[n - 2]%%,*}; fi
      [[ $sim =~ ^[0-9.]+$ ]] || sim=-1
    fi
    printf '%s\t%s\t%s\t%s\n' "$EPOCHREALTIME" "$rss" "$hwm" "$sim" >> "$out"
    sleep 0.5
  done
}
