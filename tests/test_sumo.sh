#!/usr/bin/env bash
# test_sumo.sh - `aevsim sumo` end to end against the real SUMO 1.15: the
# coupled run agrees with the offline powertrain, the powertrain's limits
# reach SUMO, an empty battery strands the vehicle, libsumo and TraCI give the
# same files, the outputs are valid, the SoC reaches SUMO's battery device,
# errors are reported properly, a vehicle another TraCI client removes is
# taken as removed, --connect ends at the running SUMO's end, and the
# --equip-* rules pick the right vehicles.
#
# Usage: AEVSIM=/path/to/aevsim SUMO_HOME=/usr/share/sumo \
#          bash tests/test_sumo.sh SOURCE_DIR SCRATCH_DIR
# Prints "ok - NAME" or "FAIL - NAME: WHY" per check, then "N passed, M failed";
# exits 1 if any check failed. Needs sumo (Debian's package) and python3.
set -u

SRC=${1:?usage: test_sumo.sh SOURCE_DIR SCRATCH_DIR}
TMP=${2:?usage: test_sumo.sh SOURCE_DIR SCRATCH_DIR}
AEVSIM=${AEVSIM:?set AEVSIM to the aevsim binary}
. "$SRC/tests/lib.sh"
prepare_sumo_run

VEH=$SRC/vehicles/paper-aev.xml
FIX=$SRC/tests/fixtures
WEAK=$FIX/weak-aev.xml
TINY=$FIX/tiny-battery-aev.xml
NEGMASS=$FIX/neg-mass-aev.xml
SC=$SRC/scenarios
STRAIGHT=$SC/straight/straight.sumocfg
HILLY=$SC/hilly/hilly.sumocfg
GRID=$SC/grid/grid.sumocfg
OUT=$TMP/out
ERR=$TMP/err
PY=$TMP/sumo_checks.py
T0=$(date +%s)


# A run that hangs must not hang the suite.
if command -v timeout >/dev/null 2>&1; then
  RUN_PREFIX=("$(command -v timeout)" -k 5 120)
else
  RUN_PREFIX=()
fi

# sumo_run NAME OUTDIR ARGS...: `aevsim sumo --quiet --json --outdir OUTDIR
# ARGS...`; keeps stdout in OUTDIR.json and stderr in OUTDIR.err. Counts a
# failure of NAME and returns 1 unless it exits 0.
sumo_run() {
  local name=$1 dir=$2
  shift 2
  run sumo --quiet --json --outdir "$dir" "$@"
  cp "$OUT" "$dir.json"
  cp "$ERR" "$dir.err"
  if [ "$rc" -ne 0 ]; then
    fail "$name" "aevsim sumo $* exited $rc; stderr: $(excerpt "$ERR")"
    return 1
  fi
  return 0
}

# A TCP port nobody listens on now.
free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()'
}

if ! command -v sumo >/dev/null 2>&1; then
  echo "sumo is not on PATH: these tests need Debian's sumo package"
  echo "0 passed, 1 failed"
  exit 1
fi

# ---- the checks that need parsing -------------------------------------------

cat >"$PY" <<'PYEOF'
import collections, csv, json, math, os, subprocess, sys
import xml.etree.ElementTree as ET

AEVSIM = os.environ["AEVSIM"]

sys.path.insert(0, os.environ["AEV_TESTS_DIR"])
from checklib import ok, fail, verdict, rows, num  # noqa: E402

def trace_by_id(outdir):
    by = collections.OrderedDict()
    for r in rows(os.path.join(outdir, "soc-trace.csv")):
        by.setdefault(r["id"], []).append(r)
    return by

def vehicles(outdir):
    return rows(os.path.join(outdir, "vehicles.csv"))

def declared_types(rou):
    """vehicle id -> the type attribute written in the route file."""
    out = {}
    for ev, el in ET.iterparse(rou):
        if el.tag in ("vehicle", "trip", "flow"):
            out[el.get("id")] = (el.get("type") or "DEFAULT_VEHTYPE",
                                 float(el.get("depart", "nan")))
            el.clear()
    return out

# 1. coupled vs offline --------------------------------------------------------

def offline(label, outdir, vehfile, workdir, min_n):
    min_n = int(min_n)
    by = trace_by_id(outdir)
    vs = vehicles(outdir)
    os.makedirs(workdir, exist_ok=True)
    e_bad, d_bad, errs = [], [], []
    e_worst = d_worst = (0.0, "-")
    n = skipped = 0
    for v in vs:
        tr = by.get(v["id"], [])
        if len(tr) < 3:
            skipped += 1
            continue
        cyc = os.path.join(workdir, "%s.csv" % v["id"].replace("/", "_"))
        with open(cyc, "w") as f:
            f.write("time,speed,grade\n")
            for r in tr:
                f.write("%s,%s,%s\n" % (r["time_s"], r["speed_mps"], r["grade"]))
        p = subprocess.run([AEVSIM, "cycle", "--vehicle", vehfile, "--cycle", cyc,
                            "--unit", "mps", "--dt", "1", "--driver", "exact",
                            "--json"], capture_output=True, text=True)
        try:
            d = json.loads(p.stdout)
        except ValueError:
            d = None
        if p.returncode != 0 or d is None:
            errs.append("%s: aevsim cycle exit %d: %s" % (v["id"], p.returncode,
                                                       p.stderr.strip()[:200]))
            continue
        n += 1
        ej = d["energy_j"]
        off_wh = (ej["terminal_out_j"] - ej["terminal_in_j"]) / 3600.0
        cpl_wh = num(v["net_wh"])
        rel = abs(cpl_wh - off_wh) / max(abs(off_wh), 1e-3)
        if rel > e_worst[0]:
            e_worst = (rel, v["id"])
        if not rel <= 0.005:
            e_bad.append("%s coupled %.3f Wh vs offline %.3f Wh (%.2f %%)"
                         % (v["id"], cpl_wh, off_wh, 100 * rel))
        off_m = 1000.0 * d["distance_km"]
        cpl_m = num(v["distance_m"])
        rel = abs(cpl_m - off_m) / max(abs(off_m), 1e-3)
        if rel > d_worst[0]:
            d_worst = (rel, v["id"])
        if not rel <= 0.005:
            d_bad.append("%s coupled %.1f m vs offline %.1f m (%.2f %%)"
                         % (v["id"], cpl_m, off_m, 100 * rel))
    if errs:
        fail("%s: offline runs of the coupled traces" % label, "; ".join(errs[:3]))
    if n < min_n:
        fail("%s: coupled vs offline" % label,
             "only %d vehicles compared, want >= %d (%d skipped)" % (n, min_n, skipped))
        return
    verdict("%s: coupled net battery energy = offline within 0.5 %% for %d vehicles"
            % (label, n), e_bad, "worst %.3f %% %s" % (100 * e_worst[0], e_worst[1]))
    verdict("%s: coupled distance = offline within 0.5 %% for %d vehicles"
            % (label, n), d_bad, "worst %.3f %% %s" % (100 * d_worst[0], d_worst[1]))

# 2. limits bite ---------------------------------------------------------------

def teleports(outdir):
    """(id, time_s) of every step in which SUMO teleported the vehicle: it
    did not drive that step, so neither the limits nor the powertrain's
    distance speak of it."""
    path = os.path.join(outdir, "strandings.csv")
    with open(path, newline="") as f:
        return {(r["id"], num(r["time_s"])) for r in csv.DictReader(f)
                if r["event"] == "teleported"}

def accel_limits(outdir):
    tol = 0.01
    jumps = teleports(outdir)
    prev_bad, same_bad = [], []
    worst_prev = worst_same = -math.inf
    steps = 0
    for vid, tr in trace_by_id(outdir).items():
        for p, r in zip(tr, tr[1:]):
            if (vid, num(r["time_s"])) in jumps:
                continue
            a = num(r["accel_mps2"])
            lim_prev = num(p["accel_limit_mps2"])
            lim_same = num(r["accel_limit_mps2"])
            steps += 1
            worst_prev = max(worst_prev, a - lim_prev)
            worst_same = max(worst_same, a - lim_same)
            if not a <= lim_prev + tol:
                prev_bad.append("%s t=%s accel %.4f > previous row's limit %.4f"
                                % (vid, r["time_s"], a, lim_prev))
            if not a <= lim_same + tol:
                same_bad.append("%s t=%s accel %.4f > limit in force %.4f"
                                % (vid, r["time_s"], a, lim_same))
    if steps == 0:
        fail("weak vehicle: accel within its limits", "no steps in soc-trace.csv")
        return
    verdict("weak vehicle: accel never exceeds the limit written on the previous "
            "row by > 0.01 m/s^2 (%d steps)" % steps, prev_bad,
            "largest excess %+.4f" % worst_prev)
    # couple.c writes on each row the limit that was in force during the step
    # that row ends (fleet_entry.accel_limit, "in force during the last step").
    verdict("weak vehicle: accel never exceeds the limit in force during the step "
            "(that row's accel_limit_mps2) by > 0.01 m/s^2", same_bad,
            "largest excess %+.4f" % worst_same)

def decel_limits(label, outdir):
    """SUMO does not brake harder than the decel limit in force. (In traffic
    SUMO may, for safety, up to its emergencyDecel; this is for runs where
    nothing forces it to.) couple.c sends a limit only when it moved by more
    than 2 % or 0.02 m/s^2, so the limit in SUMO may differ from the row's by
    that much."""
    bad = []
    worst = (-math.inf, "-")
    n = 0
    for vid, tr in trace_by_id(outdir).items():
        for p, r in zip(tr, tr[1:]):
            n += 1
            d = -num(r["accel_mps2"])
            lim = num(r["decel_limit_mps2"])
            if d - lim > worst[0]:
                worst = (d - lim, "%s t=%s" % (vid, r["time_s"]))
            if not d <= lim * 1.02 + 0.02 + 0.01:
                bad.append("%s t=%s decel %.3f m/s^2, limit in force %.3f"
                           % (vid, r["time_s"], d, lim))
    verdict("%s: SUMO never brakes harder than the decel limit in force (+2 %% + 0.03 "
            "m/s^2; %d steps)" % (label, n), bad, "largest excess %+.4f at %s" % worst)

def _durations(outdir, end_s):
    out = {}
    for v in vehicles(outdir):
        dep, arr = num(v["depart_s"]), num(v["arrival_s"])
        out[v["id"]] = (arr - dep, True) if not math.isnan(arr) else (end_s - dep, False)
    return out

def trips_longer(weakdir, paperdir, end_s):
    w = _durations(weakdir, float(end_s))
    p = _durations(paperdir, float(end_s))
    common = sorted(set(w) & set(p))
    bad = []
    for vid in common:
        (dw, aw), (dp, ap) = w[vid], p[vid]
        if not ap:
            bad.append("%s: the paper vehicle did not arrive" % vid)
        elif not dw > dp:
            bad.append("%s: weak %s %.0f s, paper %.0f s"
                       % (vid, "trip" if aw else "not arrived after", dw, dp))
    if not common:
        fail("weak vehicle: trips take longer", "no common vehicle ids")
        return
    verdict("weak vehicle: every trip takes longer than the paper vehicle's (%d ids)"
            % len(common), bad, ", ".join("%s %.0f/%.0f s%s" % (k, w[k][0], p[k][0],
                                                         "" if w[k][1] else "+")
                                          for k in common))

def time_limited(outdir):
    vs = vehicles(outdir)
    bad = ["%s time_limited_s %s" % (v["id"], v["time_limited_s"])
           for v in vs if not num(v["time_limited_s"]) > 0]
    if not vs:
        bad = ["no vehicles"]
    verdict("weak vehicle: time_limited_s > 0 for every vehicle (%d)" % len(vs), bad)

def tracks_sumo(label, outdir, rel_tol):
    """The powertrain's distance is the distance SUMO moved the vehicle (the
    trapezoidal integral of SUMO's speeds in soc-trace.csv)."""
    rel_tol = float(rel_tol)
    by = trace_by_id(outdir)
    bad = []
    worst = (0.0, "-")
    vs = vehicles(outdir)
    jumps = teleports(outdir)
    for v in vs:
        tr = by.get(v["id"], [])
        sumo_m = sum(0.5 * (num(a["speed_mps"]) + num(b["speed_mps"]))
                     * (num(b["time_s"]) - num(a["time_s"])) for a, b in zip(tr, tr[1:])
                     if (v["id"], num(b["time_s"])) not in jumps)
        model_m = num(v["distance_m"])
        rel = abs(model_m - sumo_m) / max(sumo_m, 1.0)
        if rel > worst[0]:
            worst = (rel, v["id"])
        if not rel <= rel_tol:
            bad.append("%s powertrain %.1f m, SUMO drove %.1f m" % (v["id"], model_m, sumo_m))
    verdict("%s: the powertrain's distance follows SUMO's motion within %g %% (%d vehicles)"
            % (label, 100 * rel_tol, len(vs)), bad, "worst %.3f %% %s" % (100 * worst[0], worst[1]))

# 3. empty battery -------------------------------------------------------------

def strandings(outdir):
    return rows(os.path.join(outdir, "strandings.csv"))

def empty_stop(outdir, soc_min):
    soc_min = float(soc_min)
    st = [s for s in strandings(outdir) if s["event"] == "stranded"]
    bad = []
    for s in st:
        for k in ("time_s", "pos_m"):
            try:
                float(s[k])
            except (TypeError, ValueError):
                bad.append("row %s: %s '%s' is not a number" % (s, k, s[k]))
        for k in ("id", "edge"):
            if not s[k]:
                bad.append("row %s: empty %s" % (s, k))
    if not st:
        bad.append("no 'stranded' row in strandings.csv")
    verdict("tiny battery, stop: strandings.csv has 'stranded' rows with time, id, "
            "edge, position (%d)" % len(st), bad,
            ", ".join("%s at %s s on %s %s m" % (s["id"], s["time_s"], s["edge"], s["pos_m"])
                      for s in st[:3]))
    vs = {v["id"]: v for v in vehicles(outdir)}
    bad = ["%s: stranded=%s in vehicles.csv" % (s["id"], vs[s["id"]]["stranded"]
                                                if s["id"] in vs else "(no row)")
           for s in st if s["id"] not in vs or vs[s["id"]]["stranded"] != "1"]
    if not st:
        bad.append("nothing stranded")
    verdict("tiny battery, stop: vehicles.csv marks the stranded vehicles stranded=1", bad)
    low = [(num(r["soc"]), r["id"], r["time_s"]) for r in
           rows(os.path.join(outdir, "soc-trace.csv"))]
    bad = ["%s t=%s soc %.10f" % (i, t, s) for s, i, t in low if not s >= soc_min - 1e-9]
    bad += ["%s soc_min %s in vehicles.csv" % (v["id"], v["soc_min"])
            for v in vs.values() if not num(v["soc_min"]) >= soc_min - 1e-9]
    verdict("tiny battery, stop: SoC never below soc_min %g in soc-trace.csv (%d rows)"
            % (soc_min, len(low)), bad, "lowest %.9f" % min(low)[0] if low else "")

def stays_stranded(outdir):
    """AEV_EMPTY_STOP: "it brakes to a halt and stays stranded"."""
    st = [s for s in strandings(outdir) if s["event"] == "stranded"]
    samples = collections.defaultdict(list)
    for ts in ET.parse(os.path.join(outdir, "battery.xml")).getroot().iter("timestep"):
        t = float(ts.get("time"))
        for v in ts.iter("vehicle"):
            samples[v.get("id")].append((t, v))
    vs = {v["id"]: v for v in vehicles(outdir)}
    bad = []
    for s in st:
        vid, t0 = s["id"], float(s["time_s"])
        if vid in vs and vs[vid]["arrival_s"] != "":
            bad.append("%s stranded at %g s but arrived at %s s" % (vid, t0, vs[vid]["arrival_s"]))
        at = [v for t, v in samples[vid] if abs(t - t0) < 1e-6]
        if not at:
            bad.append("%s: no battery.xml sample at %g s" % (vid, t0))
            continue
        lane, pos = at[0].get("lane"), float(at[0].get("posOnLane"))
        for t, v in samples[vid]:
            if t <= t0:
                continue
            if (float(v.get("speed")) >= 0.1 or v.get("lane") != lane
                    or abs(float(v.get("posOnLane")) - pos) > 0.5):
                bad.append("%s stranded at %g s on %s %.2f m, at %g s: %s %s m at %s m/s"
                           % (vid, t0, lane, pos, t, v.get("lane"), v.get("posOnLane"),
                              v.get("speed")))
                break
    if not st:
        bad.append("nothing stranded")
    verdict("tiny battery, stop: stranded vehicles stay where they stranded to the end "
            "(speed < 0.1 m/s, same lane and position, no arrival)", bad)

def teleport_arrivals(outdir, jsonpath):
    """Behind the stranded flat0, flat1 waits until SUMO teleports it; its
    teleport would end beyond its arrival edge, so SUMO ends its trip there.
    That trip was not driven to its end: vehicles.csv counts the teleport,
    strandings.csv has its event without a place (it has left the net), and
    the summary counts it."""
    ev = [s for s in strandings(outdir) if s["event"] == "teleported"]
    vs = {v["id"]: v for v in vehicles(outdir)}
    bad = []
    gone = [s for s in ev if s["edge"] == ""]
    if not gone:
        bad.append("no teleport with an empty edge (past the arrival edge): %s" % ev)
    for s in gone:
        v = vs.get(s["id"])
        if s["pos_m"] != "":
            bad.append("%s: pos_m %r, want empty" % (s["id"], s["pos_m"]))
        if v is None or v["teleports"] != "1" or v["arrival_s"] == "":
            bad.append("%s: vehicles.csv %s" % (s["id"], v and (v["teleports"], v["arrival_s"])))
        elif abs(float(v["arrival_s"]) - float(s["time_s"])) > 1e-6:
            bad.append("%s: arrived at %s s, event at %s s" % (s["id"], v["arrival_s"], s["time_s"]))
    n = sum(int(v["teleports"]) for v in vs.values())
    with open(jsonpath) as f:
        js = json.load(f)["teleports"]
    if not (n == len(ev) == js):
        bad.append("teleports: vehicles.csv %d, events %d, --json %d" % (n, len(ev), js))
    verdict("tiny battery, stop: a teleport past the arrival edge is counted as a teleport "
            "(vehicles.csv, strandings.csv with no edge, --json)", bad,
            ", ".join("%s at %s s" % (s["id"], s["time_s"]) for s in gone))

def same_vehicles(a_dir, b_dir, b_json, override):
    """Two runs whose vehicles.csv must agree in every column but the
    vehicle file (a: an edited file, b: the paper car with --set)."""
    a = {v["id"]: v for v in vehicles(a_dir)}
    b = {v["id"]: v for v in vehicles(b_dir)}
    bad = [] if sorted(a) == sorted(b) else ["ids %s against %s" % (sorted(a), sorted(b))]
    for i in sorted(set(a) & set(b)):
        for k in a[i]:
            if k != "vehicle_file" and a[i][k] != b[i][k]:
                bad.append("%s %s: %s against %s" % (i, k, a[i][k], b[i][k]))
    for k in ("strandings.csv",):
        if open(os.path.join(a_dir, k)).read() != open(os.path.join(b_dir, k)).read():
            bad.append("%s differs" % k)
    with open(b_json) as f:
        sets = json.load(f)["sets"]
    if sets != [override]:
        bad.append("--json sets %r" % (sets,))
    with open(os.path.join(b_dir, "run.json")) as f:
        run = json.load(f)["run"]
    files = sorted({v["vehicle_file"] for v in b.values()})
    if run["sets"] != [override] or run["vehicle_files"] != files or not run["sumocfg"]:
        bad.append("run.json run %r (vehicles.csv files %r)" % (run, files))
    # the paths are relative to aevsim's working directory (this one), which
    # run.json names
    cwd = run.get("cwd")
    if cwd != os.getcwd():
        bad.append("run.json cwd %r, aevsim ran in %r" % (cwd, os.getcwd()))
    elif not all(os.path.isfile(os.path.join(cwd, p)) for p in [run["sumocfg"]] + files):
        bad.append("run.json paths do not resolve against its cwd: %r" % (run,))
    verdict("--set %s gives the edited file's run (vehicles.csv, strandings.csv; "
            "--json sets; run.json names the files, the override and the working "
            "directory they are relative to)" % override, bad,
            "%d vehicles" % len(a))

def event(label, outdir, name):
    ev = [s for s in strandings(outdir) if s["event"] == name]
    verdict("%s: strandings.csv has a '%s' event" % (label, name),
            [] if ev else ["events: %s" % sorted({s["event"] for s in strandings(outdir)})],
            "%d, first %s at %s s" % (len(ev), ev[0]["id"], ev[0]["time_s"]) if ev else "")

def soc_below(label, outdir, soc_min):
    soc_min = float(soc_min)
    low = min((num(r["soc"]), r["id"]) for r in rows(os.path.join(outdir, "soc-trace.csv")))
    verdict("%s: SoC below the floor %g is recorded" % (label, soc_min),
            [] if low[0] < soc_min - 1e-9 else ["lowest SoC %.6f" % low[0]],
            "lowest %.4f (%s)" % low)

# 4./5. outputs ----------------------------------------------------------------

BATT_ATTRS = ["energyConsumed", "totalEnergyConsumed", "totalEnergyRegenerated",
              "actualBatteryCapacity", "maximumBatteryCapacity", "speed",
              "acceleration", "x", "y", "lane", "posOnLane", "timeStopped"]

def _valid_battery(path):
    bad = []
    with open(path, "rb") as f:
        text = f.read()
    if not text.rstrip().endswith(b"</battery-export>"):
        bad.append("%s does not end with </battery-export>" % path)
    try:
        root = ET.fromstring(text)
    except ET.ParseError as e:
        return bad + ["%s: %s" % (path, e)]
    if root.tag != "battery-export":
        bad.append("root <%s>, want <battery-export>" % root.tag)
    nts = nveh = 0
    for ts in root:
        if ts.tag != "timestep":
            bad.append("<%s> under the root" % ts.tag)
            continue
        nts += 1
        try:
            float(ts.get("time"))
        except (TypeError, ValueError):
            bad.append("timestep time '%s'" % ts.get("time"))
        for v in ts:
            nveh += 1
            if v.tag != "vehicle":
                bad.append("<%s> in a timestep" % v.tag)
                continue
            miss = [a for a in ["id"] + BATT_ATTRS if v.get(a) is None]
            if miss:
                bad.append("vehicle %s lacks %s" % (v.get("id"), miss))
                continue
            for a in BATT_ATTRS:
                if a == "lane":
                    continue
                try:
                    float(v.get(a))
                except ValueError:
                    bad.append("vehicle %s %s='%s'" % (v.get("id"), a, v.get(a)))
    if nveh == 0:
        bad.append("%s has no <vehicle> samples" % path)
    return bad, nts, nveh

def _valid_csv(path):
    with open(path, "rb") as f:
        data = f.read()
    bad = []
    if not data.endswith(b"\n"):
        bad.append("%s: the last line is incomplete" % path)
    lines = data.decode().splitlines()
    if not lines:
        return ["%s is empty (no header)" % path], 0
    rdr = list(csv.reader(lines))
    n = len(rdr[0])
    for i, r in enumerate(rdr[1:], 2):
        if len(r) != n:
            bad.append("%s:%d has %d fields, the header %d" % (path, i, len(r), n))
    return bad, len(rdr) - 1

def valid(label, *dirs):
    bad, counts = [], []
    for d in dirs:
        b = _valid_battery(os.path.join(d, "battery.xml"))
        if isinstance(b, tuple):
            bad += b[0]
            counts.append("%d timesteps" % b[1])
        else:
            bad += b
    verdict("%s: battery.xml parses: <battery-export>, <timestep>s, <vehicle>s with "
            "SUMO's attribute names (%d dirs)" % (label, len(dirs)), bad)
    bad, n = [], 0
    for d in dirs:
        for f in ("soc-trace.csv", "vehicles.csv", "strandings.csv"):
            b, k = _valid_csv(os.path.join(d, f))
            bad += b
            n += k
    verdict("%s: every CSV row has the header's field count (%d rows)" % (label, n), bad)

def json_ok(label, *files):
    bad = []
    moving = {}
    for p in files:
        try:
            with open(p) as f:
                d = json.load(f)
        except (OSError, ValueError) as e:
            bad.append("%s: %s" % (os.path.basename(p), e))
            continue
        if d.get("completed") is not True:
            bad.append("%s: completed = %r" % (os.path.basename(p), d.get("completed")))
        vd = p[:-len(".json")]
        if os.path.isdir(vd):
            vs = vehicles(vd)
            nrows = len(vs)
            if d.get("vehicles_equipped") != nrows:
                bad.append("%s: vehicles_equipped %r but vehicles.csv has %d rows"
                           % (os.path.basename(p), d.get("vehicles_equipped"), nrows))
            # trip ends: above 5 m/s at the first sample / at the last step
            # of an arrived vehicle, from vehicles.csv's speed columns
            dep = sum(num(r["speed_first_mps"]) > 5.0 for r in vs)
            arr = sum(r["completed"] == "1" and num(r["speed_last_mps"]) > 5.0 for r in vs)
            if (d.get("departed_moving"), d.get("arrived_moving")) != (dep, arr):
                bad.append("%s: departed_moving %r, arrived_moving %r; vehicles.csv says %d, %d"
                           % (os.path.basename(p), d.get("departed_moving"),
                              d.get("arrived_moving"), dep, arr))
            moving[os.path.basename(vd)] = (dep, nrows)
    # straight's and the grid's vehicles depart at rest, hilly's at speed
    for name, want_all in (("straight", False), ("grid-libsumo", False), ("hilly", True)):
        if name in moving:
            dep, n = moving[name]
            if dep != (n if want_all else 0):
                bad.append("%s: %d of %d equipped departed above 5 m/s" % (name, dep, n))
    verdict("%s: --json is valid JSON with completed true, one vehicles.csv row per "
            "equipped vehicle, departed_moving and arrived_moving as vehicles.csv's "
            "speed_first_mps/speed_last_mps say (%d runs; straight and grid depart at "
            "rest, hilly at speed)" % (label, len(files)), bad)

# 6. SUMO's battery device -----------------------------------------------------

def _batt(path):
    out = {}
    for ts in ET.parse(path).getroot().iter("timestep"):
        t = round(float(ts.get("time")), 3)
        for v in ts.iter("vehicle"):
            out[(t, v.get("id"))] = v
    return out

def sparse_samples(every_dir, sparse_dir):
    """A run sampled every 10 s (positions fetched only for the samples)
    writes, at its sample times, the rows of a run sampled every step
    (positions subscribed every step), except energyConsumed, which is per
    sample interval; and the same vehicles.csv."""
    def load(d):
        out = {}
        for ts in ET.parse(os.path.join(d, "battery.xml")).getroot():
            for v in ts:
                a = dict(v.attrib)
                a.pop("energyConsumed", None)
                out[(ts.get("time"), v.get("id"))] = a
        return out
    full, sparse = load(every_dir), load(sparse_dir)
    bad = ["%s %s: %s" % (k[0], k[1], "missing" if k not in full else "differs")
           for k in sparse if full.get(k) != sparse[k]]
    if not sparse:
        bad.append("no samples in the sparse run")
    with open(os.path.join(every_dir, "vehicles.csv")) as f1, \
         open(os.path.join(sparse_dir, "vehicles.csv")) as f2:
        if f1.read() != f2.read():
            bad.append("vehicles.csv differs")
    verdict("--trace-period 10: %d battery.xml rows equal the every-step run's, "
            "vehicles.csv identical" % len(sparse), bad)

def sumo_battery(outdir, tol_wh):
    tol_wh = float(tol_wh)
    ours = _batt(os.path.join(outdir, "battery.xml"))
    sumo = _batt(os.path.join(outdir, "sumo-battery.xml"))
    common = sorted(set(ours) & set(sumo))
    ids = sorted({k[1] for k in common})
    bad = []
    worst = (0.0, "-")
    for k in common:
        d = abs(float(ours[k].get("actualBatteryCapacity")) -
                float(sumo[k].get("actualBatteryCapacity")))
        if d > worst[0]:
            worst = (d, "%s t=%g" % (k[1], k[0]))
        if not d <= tol_wh:
            bad.append("%s t=%g: SUMO %s Wh, ours %s Wh" % (k[1], k[0],
                       sumo[k].get("actualBatteryCapacity"), ours[k].get("actualBatteryCapacity")))
    if len(ids) < 5:
        bad.append("only %d vehicles (%s) in both files, want 5" % (len(ids), ids))
    verdict("SUMO's battery device follows our SoC: actualBatteryCapacity within %g Wh "
            "at the same times (%d samples, %d vehicles)" % (tol_wh, len(common), len(ids)),
            bad, "largest difference %.2f Wh at %s" % worst)
    # Both files label a sample with the simulation time; the same time must be
    # the same vehicle state (SUMO writes speed and posOnLane with 2 decimals).
    bad = []
    for k in common:
        for a in ("speed", "posOnLane"):
            if abs(float(ours[k].get(a)) - float(sumo[k].get(a))) > 0.011:
                bad.append("%s t=%g: %s ours %s, SUMO's %s" % (k[1], k[0], a,
                           ours[k].get(a), sumo[k].get(a)))
                break
    verdict("battery.xml times are SUMO's times: speed and posOnLane equal SUMO's "
            "battery output at the same time (%d samples)" % len(common), bad)

def tripinfo(outdir):
    ti = {}
    for el in ET.parse(os.path.join(outdir, "tripinfo.xml")).getroot().iter("tripinfo"):
        ti[el.get("id")] = (float(el.get("depart")), float(el.get("arrival")))
    bad = []
    vs = vehicles(outdir)
    for v in vs:
        if v["id"] not in ti:
            bad.append("%s not in SUMO's tripinfo" % v["id"])
            continue
        dep, arr = ti[v["id"]]
        if abs(num(v["depart_s"]) - dep) > 1e-6 or abs(num(v["arrival_s"]) - arr) > 1e-6:
            bad.append("%s: depart/arrival %s/%s, SUMO's tripinfo %.2f/%.2f"
                       % (v["id"], v["depart_s"], v["arrival_s"], dep, arr))
    verdict("vehicles.csv depart_s/arrival_s are SUMO's (tripinfo of the same run, %d vehicles)"
            % len(vs), bad)

def removals(label, outdir, jsonpath, cause, want_min):
    """SUMO removed vehicles before their destination (cause: "collision" or
    "teleport", SUMO's tripinfo vaporized attribute): exactly those are
    removed=1 and completed=0 in vehicles.csv, with SUMO's removal time as
    arrival_s, and have a "removed" row without a place in strandings.csv
    (a collision a "collision" row too, at the same time); the summary
    counts them."""
    ti = {}
    for el in ET.parse(os.path.join(outdir, "tripinfo.xml")).getroot().iter("tripinfo"):
        ti[el.get("id")] = (el.get("vaporized") or "", float(el.get("arrival")))
    gone = {i for i, (why, _) in ti.items() if why == cause}
    vs = {v["id"]: v for v in vehicles(outdir)}
    ev = strandings(outdir)
    removed = {s["id"]: s for s in ev if s["event"] == "removed"}
    bad = []
    if len(gone) < int(want_min):
        bad.append("SUMO removed %d vehicles (%s), want at least %s" % (len(gone), cause, want_min))
    marked = {i for i, v in vs.items() if v["removed"] == "1"}
    if marked != gone:
        bad.append("removed=1 for %s, SUMO vaporized (%s) %s" % (sorted(marked), cause, sorted(gone)))
    if set(removed) != gone:
        bad.append("'removed' rows for %s" % sorted(removed))
    for i in sorted(gone & set(vs)):
        v, s = vs[i], removed.get(i)
        if v["completed"] != "0" or abs(num(v["arrival_s"]) - ti[i][1]) > 1e-6:
            bad.append("%s: completed %s arrival_s %s, SUMO's %g" % (i, v["completed"], v["arrival_s"], ti[i][1]))
        if s and (s["edge"] != "" or s["pos_m"] != "" or abs(num(s["time_s"]) - ti[i][1]) > 1e-6):
            bad.append("%s: removed row %s" % (i, s))
        if cause == "collision" and not any(e["id"] == i and e["event"] == "collision"
                                            and e["time_s"] == s["time_s"] for e in ev):
            bad.append("%s: no collision row at %s" % (i, s and s["time_s"]))
    # the others arrived, or (stranded) stayed on the road to the end
    others = [i for i, v in vs.items() if i not in gone and v["completed"] != "1"
              and not (v["stranded"] == "1" and v["arrival_s"] == "")]
    if others:
        bad.append("not removed but completed 0: %s" % others[:5])
    arrived = sum(v["completed"] == "1" for v in vs.values())
    with open(jsonpath) as f:
        js = json.load(f)
    if js["removed"] != len(gone) or js["vehicles_arrived"] != arrived:
        bad.append("--json removed %s arrived %s, want %d and %d"
                   % (js["removed"], js["vehicles_arrived"], len(gone), arrived))
    if cause == "teleport" and any(e["event"] == "teleported" for e in ev):
        bad.append("'teleported' rows for vehicles SUMO removed")
    verdict("%s: the vehicles SUMO removed (vaporized=\"%s\" in its tripinfo) are removed, "
            "not arrived, in vehicles.csv, strandings.csv and --json" % (label, cause), bad,
            ", ".join("%s at %s s" % (i, removed[i]["time_s"]) for i in sorted(removed)))

def collisions_kept(label, outdir, jsonpath):
    """--collision.action warn: SUMO keeps the cars; each collision of an
    equipped car is a row with its place, nobody is removed."""
    ev = [s for s in strandings(outdir) if s["event"] == "collision"]
    vs = vehicles(outdir)
    bad = []
    if not ev:
        bad.append("no collision row")
    for s in ev:
        if s["edge"] == "" or not math.isfinite(num(s["pos_m"])):
            bad.append("collision row without a place: %s" % s)
    if any(v["removed"] != "0" or v["completed"] != "1" for v in vs):
        bad.append("a vehicle removed or not completed")
    with open(jsonpath) as f:
        js = json.load(f)
    if js["collisions"] != len(ev) or js["removed"] != 0:
        bad.append("--json collisions %s removed %s, rows %d" % (js["collisions"], js["removed"], len(ev)))
    verdict("%s: %d collision rows, each with its edge and position; nobody removed"
            % (label, len(ev)), bad)

# 8. equip rules ---------------------------------------------------------------

def equip_mix(outdir, rou):
    decl = declared_types(rou)
    vs = vehicles(outdir)
    types = collections.Counter(v["type"] for v in vs)
    bad = ["%s has type %s" % (v["id"], v["type"]) for v in vs
           if v["type"] not in ("car", "car_fast")]
    if not vs:
        bad.append("nothing equipped")
    verdict("--equip-type mix: equipped vTypes are within {car, car_fast} (%s)"
            % dict(types), bad)
    not_mix = [v["id"] for v in vs if decl.get(v["id"], ("?",))[0] != "mix"]
    verdict("--equip-type mix: only vehicles declared type=\"mix\" in grid.rou.xml are "
            "equipped (%d equipped)" % len(vs),
            ["%d equipped vehicles are not from mix, e.g. %s (declared %s)"
             % (len(not_mix), not_mix[0], decl.get(not_mix[0], ("?",))[0])] if not_mix else [])
    eq = {v["id"] for v in vs}
    missing = sorted(i for i, (t, dep) in decl.items()
                     if t == "mix" and dep <= 800 and i not in eq)
    verdict("--equip-type mix: every mix vehicle departing by 800 s is equipped",
            ["not equipped: %s" % missing[:6]] if missing else [])

def equip_ids(outdir, ids):
    want = set(ids.split(","))
    got = {v["id"] for v in vehicles(outdir)}
    verdict("--equip-ids %s equips exactly those" % ids,
            [] if got == want else ["equipped %s" % sorted(got)])

def equip_prob(dir1, dir2, json1, p):
    p = float(p)
    with open(json1) as f:
        departed = json.load(f)["vehicles_departed"]
    s1 = {v["id"] for v in vehicles(dir1)}
    s2 = {v["id"] for v in vehicles(dir2)}
    share = len(s1) / departed if departed else 0.0
    verdict("--equip-prob %g --seed 7 equips about that share" % p,
            [] if abs(share - p) <= 0.15 else ["%d of %d departed (%.2f)" % (len(s1), departed, share)],
            "%d of %d departed, %.2f" % (len(s1), departed, share))
    verdict("--equip-prob --seed 7 equips the same set twice",
            [] if s1 == s2 else ["%d differ" % len(s1 ^ s2)], "%d vehicles" % len(s1))

def equip_first(outdir, rou, typefile, probfile):
    decl = declared_types(rou)
    vs = vehicles(outdir)
    by = {v["id"]: v for v in vs}
    bad = []
    cars = sorted(i for i, (t, dep) in decl.items() if t == "car" and dep <= 800)
    for i in cars:
        if i not in by:
            bad.append("%s (type car) not equipped" % i)
        elif by[i]["vehicle_file"] != typefile:
            bad.append("%s (type car) got %s" % (i, by[i]["vehicle_file"]))
    for v in vs:
        if v["type"] in ("delivery", "car_fast") and v["vehicle_file"] != probfile:
            bad.append("%s (type %s) got %s" % (v["id"], v["type"], v["vehicle_file"]))
    nprob = sum(1 for v in vs if v["vehicle_file"] == probfile)
    if nprob == 0:
        bad.append("no vehicle got the --equip-prob file")
    verdict("first match wins: --equip-type car before --equip-prob 0.5: every car "
            "has the type rule's file, others the prob rule's", bad,
            "%d cars, %d by the prob rule" % (len(cars), nprob))

def no_delivery(outdir, rou):
    decl = declared_types(rou)
    vs = vehicles(outdir)
    bad = ["%s (type %s)" % (v["id"], v["type"]) for v in vs
           if v["type"] == "delivery" or decl.get(v["id"], ("?",))[0] == "delivery"]
    if not vs:
        bad.append("nothing equipped")
    verdict("--vehicle alone equips no delivery vehicle (%d passenger cars equipped)"
            % len(vs), bad)

def speed_cap(outdir, top_kmh, motor_max_mps):
    """fast1 starts from rest on a 60 m/s road: it settles at the speed cap,
    below the analytic top speed it only approaches, and no step of it is
    flagged tracking (with the cap at the top speed itself SUMO held it at
    a speed the powertrain could not quite reach: 79 steps flagged). fast0
    is inserted at 60 m/s, past the motor's maximum speed: every such step
    is flagged motor_speed, and the motor brakes it back (regen there)."""
    by = trace_by_id(outdir)
    top = float(top_kmh) / 3.6
    f1, f0 = by.get("fast1", []), by.get("fast0", [])
    bad = []
    if not f1 or not f0:
        bad.append("fast0 or fast1 missing from soc-trace.csv")
    else:
        vmax = max(num(r["speed_mps"]) for r in f1)
        if not (top - 0.5 < vmax < top - 0.05):
            bad.append("fast1 max %.4f m/s, analytic top %.4f" % (vmax, top))
        tr = [r["time_s"] for r in f1 if "tracking" in r["limits"]]
        if tr:
            bad.append("fast1 flagged tracking at %d steps (first %s s)"
                       % (len(tr), tr[0]))
        # (its first row is the insertion, before any step)
        over = [r for r in f0[1:] if num(r["speed_mps"]) > float(motor_max_mps)]
        if not over:
            bad.append("fast0 never above the motor's maximum speed")
        unflagged = [r["time_s"] for r in over if "motor_speed" not in r["limits"]]
        if unflagged:
            bad.append("fast0 above the maximum speed without motor_speed at %s"
                       % unflagged[:3])
        braking = [r for r in over if num(r["motor_torque_nm"]) < 0.0]
        if over and not braking:
            bad.append("no regen torque above the maximum speed")
    verdict("speed cap below the top speed %.2f km/h, no tracking at it; "
            "motor_speed past %.2f m/s" % (float(top_kmh), float(motor_max_mps)), bad)

if __name__ == "__main__":
    globals()[sys.argv[1]](*sys.argv[2:])
PYEOF

# ---- 1. coupled and offline agree -------------------------------------------

D=$TMP/straight
if sumo_run "straight, paper vehicle, every step" "$D" -c "$STRAIGHT" --vehicle "$VEH" --trace-period 0; then
  pycheck "straight: coupled vs offline" offline straight "$D" "$VEH" "$TMP/cycles-straight" 5
  pycheck "straight: tracks SUMO" tracks_sumo "straight, paper vehicle" "$D" 0.005
fi
D=$TMP/hilly
if sumo_run "hilly, paper vehicle, every step" "$D" -c "$HILLY" --vehicle "$VEH" --trace-period 0; then
  pycheck "hilly: coupled vs offline" offline hilly "$D" "$VEH" "$TMP/cycles-hilly" 5
fi
# A loss-model car in the grid's stop-and-go: standing costs it energy
# wherever the motor holds a torque, so a stop left a few ulp above 0 m/s
# (which then held the rolling resistance at stall, 252 W) showed here as
# coupled and offline differing by up to 2.1 % (83 of 225 vehicles > 0.5 %).
D=$TMP/grid-loss
EPA_VEH=$SRC/vehicles/epa-generic.xml
if sumo_run "grid, loss-model vehicle, every step" "$D" -c "$GRID" --vehicle "$EPA_VEH" --trace-period 0 --end 900; then
  pycheck "grid, loss model: coupled vs offline" offline grid-loss "$D" "$EPA_VEH" "$TMP/cycles-grid-loss" 100
fi

# ---- 2. limits bite ----------------------------------------------------------

D=$TMP/weak
if sumo_run "straight, weak vehicle" "$D" -c "$STRAIGHT" --vehicle "$WEAK" --trace-period 0; then
  pycheck "weak: accel limits" accel_limits "$D"
  pycheck "weak: trips" trips_longer "$D" "$TMP/straight" 400
  pycheck "weak: time limited" time_limited "$D"
  # Not asked for by the issue's list, but it is what "coupled" means: where
  # SUMO moves the car, the powertrain must have moved it too.
  pycheck "weak: tracks SUMO" tracks_sumo "straight, weak vehicle" "$D" 0.01
fi

# A straight 8 km road at 60 m/s: fast1 from rest reaches the speed cap,
# fast0 enters at 60 m/s, above the paper car's 8000 rpm (52.87 m/s).
mkdir -p "$TMP/fast-sc"
cat >"$TMP/fast-sc/f.nod.xml" <<'XML'
<nodes><node id="A" x="0" y="0"/><node id="B" x="8000" y="0"/></nodes>
XML
cat >"$TMP/fast-sc/f.edg.xml" <<'XML'
<edges><edge id="e" from="A" to="B" numLanes="1" speed="60"/></edges>
XML
cat >"$TMP/fast-sc/f.rou.xml" <<'XML'
<routes>
  <vType id="car" vClass="passenger" sigma="0" speedFactor="1" speedDev="0" maxSpeed="70" accel="2.6" decel="4.5"/>
  <vehicle id="fast0" type="car" depart="0" departSpeed="max"><route edges="e"/></vehicle>
  <vehicle id="fast1" type="car" depart="1" departSpeed="0"><route edges="e"/></vehicle>
</routes>
XML
cat >"$TMP/fast-sc/f.sumocfg" <<'XML'
<configuration>
  <input><net-file value="f.net.xml"/><route-files value="f.rou.xml"/></input>
  <report><no-step-log value="true"/></report>
</configuration>
XML
if netconvert -n "$TMP/fast-sc/f.nod.xml" -e "$TMP/fast-sc/f.edg.xml" \
  -o "$TMP/fast-sc/f.net.xml" >"$TMP/fast-sc/netconvert.log" 2>&1; then
  D=$TMP/fast
  if sumo_run "fast road, paper vehicle" "$D" -c "$TMP/fast-sc/f.sumocfg" --vehicle "$VEH" --trace-period 0; then
    run topspeed --vehicle "$VEH" --json
    top=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["analytic_top_speed_kmh"])' "$OUT")
    pycheck "fast road: speed cap" speed_cap "$D" "$top" 52.8718
  fi
else
  fail "fast road: netconvert" "$(excerpt "$TMP/fast-sc/netconvert.log")"
fi

# ---- 3. empty battery --------------------------------------------------------

D=$TMP/tiny-stop
if sumo_run "tiny battery, --on-empty stop" "$D" -c "$STRAIGHT" --vehicle "$TINY" --trace-period 0 --end 400; then
  ok "tiny battery, stop: the run ends (exit 0, t = $(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["time_s"])' "$D.json") s)"
  pycheck "tiny stop" empty_stop "$D" 0.1
  pycheck "tiny stop stays" stays_stranded "$D"
  pycheck "tiny stop teleport arrival" teleport_arrivals "$D" "$D.json"
  # --set: the paper car with the fixture's 0.3 Ah pack drives the same as
  # the fixture file, and the override is in the summary.
  DS=$TMP/tiny-by-set
  if sumo_run "--set battery.capacity_ah=0.3" "$DS" -c "$STRAIGHT" --vehicle "$VEH" \
    --set battery.capacity_ah=0.3 --trace-period 0 --end 400; then
    pycheck "set = edited file" same_vehicles "$D" "$DS" "$DS.json" "battery.capacity_ah=0.3"
  fi
fi
# Relative paths in run.json and vehicles.csv are read against the run's
# working directory, which run.json names ("cwd", absolute).
DR=$TMP/relative
(cd "$SC" && ${RUN_PREFIX[@]+"${RUN_PREFIX[@]}"} "$AEVSIM" sumo --quiet -c straight/straight.sumocfg \
  --vehicle ../vehicles/paper-aev.xml --outdir "$DR" --end 20 >"$DR.out" 2>"$DR.err")
got=$(python3 - "$DR" "$(cd "$SC" && pwd -P)" <<'PY'
import csv, json, os, sys
d, want = sys.argv[1], sys.argv[2]
run = json.load(open(os.path.join(d, "run.json")))["run"]
files = {r["vehicle_file"] for r in csv.DictReader(open(os.path.join(d, "vehicles.csv")))}
bad = []
if run.get("cwd") != want:
    bad.append("cwd %r, want %r" % (run.get("cwd"), want))
elif run["sumocfg"] != "straight/straight.sumocfg" or files != {"../vehicles/paper-aev.xml"}:
    bad.append("paths %r, vehicles.csv %r" % (run, files))
elif not all(os.path.isfile(os.path.join(run["cwd"], p)) for p in [run["sumocfg"]] + run["vehicle_files"]):
    bad.append("paths do not resolve against cwd: %r" % (run,))
print(" ".join(bad) if bad else "ok")
PY
)
if [ "$got" = ok ]; then
  ok "run.json names the working directory (absolute) that its relative sumocfg and vehicle file, and vehicles.csv's, resolve against"
else
  fail "run.json cwd" "$got; stderr: $(excerpt "$DR.err")"
fi
# SUMO's own removals: cars that wait too long behind the stranded one with
# --time-to-teleport.remove, and collisions with --collision.action remove
# (tests/fixtures/collisions: cars that ignore their foes at junctions) are
# not arrivals; with --collision.action warn the collisions are recorded and
# the cars drive on.
D=$TMP/tiny-remove
mkdir -p "$D"
if sumo_run "tiny battery, time-to-teleport.remove" "$D" -c "$STRAIGHT" --vehicle "$TINY" \
  --trace-period 0 --end 400 --sumo-arg=--time-to-teleport --sumo-arg=60 \
  --sumo-arg=--time-to-teleport.remove --sumo-arg=true \
  --sumo-arg=--tripinfo-output --sumo-arg="$D/tripinfo.xml"; then
  pycheck "removed after waiting" removals "time-to-teleport.remove" "$D" "$D.json" teleport 1
fi
COLL=$SRC/tests/fixtures/collisions/collisions.sumocfg
D=$TMP/coll-remove
mkdir -p "$D"
if sumo_run "collisions, action remove" "$D" -c "$COLL" --vehicle "$VEH" \
  --sumo-arg=--collision.check-junctions --sumo-arg=true \
  --sumo-arg=--collision.action --sumo-arg=remove \
  --sumo-arg=--tripinfo-output --sumo-arg="$D/tripinfo.xml"; then
  pycheck "removed by collisions" removals "collision.action remove" "$D" "$D.json" collision 2
  # The run ends in the step of a removal (the first at 67 s): the vehicle is
  # not in any arrived list yet, and its row is still a removal at 67 s.
  DE=$TMP/coll-remove-end
  if sumo_run "collisions, action remove, --end 68" "$DE" -c "$COLL" --vehicle "$VEH" --end 68 \
    --sumo-arg=--collision.check-junctions --sumo-arg=true \
    --sumo-arg=--collision.action --sumo-arg=remove; then
    if python3 - "$DE" <<'PY'; then
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1] + "/vehicles.csv")) if r["removed"] == "1"]
assert rows and all(r["arrival_s"] == "67.000" and r["completed"] == "0" for r in rows), rows
PY
      ok "collisions: a vehicle removed in the last step of the run is a removal at that time"
    else
      fail "collisions: removal in the last step" "$(grep ',1$' "$DE/vehicles.csv" | head -3)"
    fi
  fi
fi
D=$TMP/coll-warn
if sumo_run "collisions, action warn" "$D" -c "$COLL" --vehicle "$VEH" \
  --sumo-arg=--collision.check-junctions --sumo-arg=true \
  --sumo-arg=--collision.action --sumo-arg=warn; then
  pycheck "collisions kept" collisions_kept "collision.action warn" "$D" "$D.json"
fi
# A stop on the way for every car (the collision fixture's trips, without the
# foe-ignoring vType, each with a 20 s <stop> on its middle edge): SUMO plans
# each stop at one deceleration, so the limit must not tighten while the car
# slows. Rated at the present speed alone it did (the drag that helps falls
# away): 9 "emergency" warnings here; rated at the least over the stop, none,
# and SUMO never brakes harder than the limit in force.
mkdir -p "$TMP/stops-sc"
python3 - "$SRC/tests/fixtures/collisions" "$TMP/stops-sc" <<'PY'
import re, sys
src, out = sys.argv[1:3]
rou = open(src + "/collisions.rou.xml").read()
rou = re.sub(r'\s*<vType id="DEFAULT_VEHTYPE"[^>]*/>', "", rou)
def stop(m):
    edges = m.group(1).split()
    return m.group(0) + '\n        <stop edge="%s" duration="20"/>' % edges[len(edges) // 2]
open(out + "/stops.rou.xml", "w").write(re.sub(r'<route edges="([^"]*)"/>', stop, rou))
open(out + "/stops.sumocfg", "w").write(
    '<configuration><input><net-file value="%s/grid4.net.xml"/>'
    '<route-files value="stops.rou.xml"/></input><time><begin value="0"/>'
    '<end value="1000"/></time><random_number><seed value="42"/></random_number>'
    '</configuration>\n' % src)
PY
D=$TMP/stops
if sumo_run "a stop for every car" "$D" -c "$TMP/stops-sc/stops.sumocfg" --vehicle "$VEH" --trace-period 0; then
  n=$(grep -ci "emergency" "$D.err")
  if [ "$n" -eq 0 ]; then
    ok "a stop for every car (300 cars): no SUMO emergency braking"
  else
    fail "a stop for every car: SUMO emergency braking" "$n warnings: $(grep -i -m 2 emergency "$D.err")"
  fi
  pycheck "stops decel" decel_limits "a stop for every car" "$D"
fi
D=$TMP/tiny-ignore
if sumo_run "tiny battery, --on-empty ignore" "$D" -c "$STRAIGHT" --vehicle "$TINY" --trace-period 0 --end 400 --on-empty ignore; then
  pycheck "tiny ignore event" event "tiny battery, ignore" "$D" floor-ignored
  pycheck "tiny ignore soc" soc_below "tiny battery, ignore" "$D" 0.1
fi
D=$TMP/tiny-limp
if sumo_run "tiny battery, --on-empty limp" "$D" -c "$STRAIGHT" --vehicle "$TINY" --trace-period 0 --end 400 --on-empty limp; then
  pycheck "tiny limp event" event "tiny battery, limp" "$D" limp
  # Entering limp mode caps the speed (setMaxSpeed): on this empty road SUMO
  # must get down to it with the brakes the powertrain has, not by emergency
  # braking (SUMO warns "performs emergency braking ... decel=9.00").
  pycheck "tiny limp decel" decel_limits "tiny battery, limp" "$D"
fi
# In traffic: cars slowing into limp mode must still brake for what is ahead.
# (With SUMO's slowDown they could not brake harder than their decel: 40
# collisions on this run before the cap was lowered step by step instead.)
D=$TMP/tiny-limp-grid
if sumo_run "tiny battery, limp, grid" "$D" -c "$SC/grid/grid.sumocfg" --vehicle "$TINY" --trace-period 0 --on-empty limp; then
  n=$(grep -c ',limp,' "$D/strandings.csv")
  c=$(grep -ci 'collision' "$D.err")
  if [ "$n" -gt 100 ] && [ "$c" -eq 0 ]; then
    ok "tiny limp on the grid: $n cars into limp mode, no collision"
  else
    fail "tiny limp on the grid" "$n limp events, $c collision warnings: $(grep -i collision "$D.err" | head -n 2)"
  fi
fi

# ---- 4. libsumo and TraCI give the same files ---------------------------------

for s in straight grid; do
  cfg=$SC/$s/$s.sumocfg
  if sumo_run "$s, libsumo" "$TMP/$s-libsumo" -c "$cfg" --vehicle "$VEH" --end 600 --backend libsumo &&
    sumo_run "$s, traci" "$TMP/$s-traci" -c "$cfg" --vehicle "$VEH" --end 600 --backend traci; then
    diffs=""
    for f in soc-trace.csv battery.xml vehicles.csv; do
      cmp -s "$TMP/$s-libsumo/$f" "$TMP/$s-traci/$f" || diffs="$diffs $f"
    done
    if [ -z "$diffs" ]; then
      ok "$s --end 600: libsumo and traci write byte-identical soc-trace.csv, battery.xml, vehicles.csv"
    else
      fail "$s: libsumo vs traci" "differ:$diffs ($(cmp "$TMP/$s-libsumo/${diffs# }" "$TMP/$s-traci/${diffs# }" 2>&1 | head -c 200))"
    fi
  fi
done

# sumo-gui through libtraci, on a virtual display (xvfb-run, installed by
# scripts/setup.sh): the same files again, and the SoC colours do not change
# the physics.
if command -v xvfb-run >/dev/null 2>&1; then
  run_gui() {
    local saved=("${RUN_PREFIX[@]}") st
    RUN_PREFIX=(xvfb-run -a "${saved[@]}")
    sumo_run "$@"
    st=$?
    RUN_PREFIX=("${saved[@]}")
    return $st
  }
  if run_gui "straight, sumo-gui" "$TMP/straight-gui" -c "$STRAIGHT" --vehicle "$VEH" \
    --end 600 --gui --color-by-soc; then
    if cmp -s "$TMP/straight-libsumo/vehicles.csv" "$TMP/straight-gui/vehicles.csv" &&
      cmp -s "$TMP/straight-libsumo/soc-trace.csv" "$TMP/straight-gui/soc-trace.csv"; then
      ok "straight: --gui --color-by-soc (sumo-gui) writes the same vehicles.csv and soc-trace.csv as libsumo"
    else
      fail "straight: sumo-gui vs libsumo" "vehicles.csv or soc-trace.csv differ"
    fi
  fi
else
  echo "# skipped: --gui (no xvfb-run for a virtual display)"
fi

# Sampling every 10 s fetches positions for the samples only: same rows.
if sumo_run "grid, trace period 1" "$TMP/grid-tp1" -c "$GRID" --vehicle "$VEH" --end 600 --trace-period 1 &&
  sumo_run "grid, trace period 10" "$TMP/grid-tp10" -c "$GRID" --vehicle "$VEH" --end 600 --trace-period 10; then
  pycheck "sparse samples" sparse_samples "$TMP/grid-tp1" "$TMP/grid-tp10"
  # A period that is not a whole number of steps is rounded to one (9.6 s
  # on the grid's 1 s steps: 10 s), with a warning: the same samples as 10.
  if ! grep -q 'warning' "$TMP/grid-tp10.err" &&
    sumo_run "grid, trace period 9.6" "$TMP/grid-tp96" -c "$GRID" --vehicle "$VEH" --end 600 --trace-period 9.6 &&
    grep -qF -- "--trace-period 9.6 s is not a whole number of SUMO steps (1 s): samples were taken every 10 s" "$TMP/grid-tp96.err" &&
    grep -q '"trace_period_s": 10' "$TMP/grid-tp96.json" &&
    cmp -s "$TMP/grid-tp10/soc-trace.csv" "$TMP/grid-tp96/soc-trace.csv"; then
    ok "--trace-period 9.6 on 1 s steps: rounded to 10 s with a warning, soc-trace.csv as with 10"
  else
    fail "--trace-period 9.6" "stderr: $(excerpt "$TMP/grid-tp96.err"); $(grep -o '"trace_period_s": [0-9.]*' "$TMP/grid-tp96.json")"
  fi
fi

# --end as plain SUMO's: the last step is the one before the end (0..99 for
# 100), whether given to aevsim or to SUMO with --sumo-arg (which replaces the
# sumocfg's end, as it does for SUMO).
last_fcd_step() {
  grep -o '<timestep time="[0-9.]*"' "$1" | tail -n 1 | grep -o '[0-9.]*'
}
if sumo -c "$GRID" --end 100 --no-step-log --fcd-output "$TMP/end-plain.fcd.xml" >/dev/null 2>&1 &&
  sumo_run "grid --end 100" "$TMP/end-aev" -c "$GRID" --vehicle "$VEH" --end 100 \
    --sumo-arg --fcd-output --sumo-arg "$TMP/end-aev.fcd.xml" &&
  sumo_run "grid --sumo-arg --end 100" "$TMP/end-arg" -c "$GRID" --vehicle "$VEH" \
    --sumo-arg --end --sumo-arg 100; then
  want=$(last_fcd_step "$TMP/end-plain.fcd.xml")
  got=$(last_fcd_step "$TMP/end-aev.fcd.xml")
  steps=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["steps"])' "$TMP/end-arg.json")
  steps_own=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["steps"])' "$TMP/end-aev.json")
  if [ "$want" = "99.00" ] && [ "$got" = "$want" ] && [ "$steps" = 100 ] && [ "$steps_own" = 100 ]; then
    ok "--end 100 and --sumo-arg --end 100: 100 steps, the last at t = 99 as plain SUMO's"
  else
    fail "--end as plain SUMO" "plain SUMO's last step $want, aevsim's $got; steps $steps_own (--end), $steps (--sumo-arg --end), want 100"
  fi
else
  fail "--end as plain SUMO" "a run failed: $(excerpt "$ERR")"
fi

# ---- 5. outputs valid --------------------------------------------------------

dirs=()
jsons=()
for d in straight hilly weak tiny-stop tiny-ignore tiny-limp straight-libsumo straight-traci grid-libsumo grid-traci; do
  [ -f "$TMP/$d/battery.xml" ] && dirs+=("$TMP/$d")
  [ -f "$TMP/$d.json" ] && jsons+=("$TMP/$d.json")
done
if [ ${#dirs[@]} -gt 0 ]; then
  pycheck "outputs valid" valid "outputs" "${dirs[@]}"
  if [ ${#jsons[@]} -gt 0 ]; then
    pycheck "json valid" json_ok "outputs" "${jsons[@]}"
  else
    fail "--json valid" "no run printed JSON"
  fi
else
  fail "outputs valid" "no run produced outputs"
fi

# ---- 6. SoC published to SUMO's battery device ---------------------------------

D=$TMP/batt
mkdir -p "$D"
if sumo_run "straight-batt with SUMO's battery output" "$D" -c "$SC/straight/straight-batt.sumocfg" \
  --vehicle "$VEH" --sumo-arg=--battery-output --sumo-arg="$D/sumo-battery.xml" \
  --sumo-arg=--tripinfo-output --sumo-arg="$D/tripinfo.xml"; then
  pycheck "sumo battery" sumo_battery "$D" 50
  pycheck "tripinfo times" tripinfo "$D"
fi

# straight_sumocfg FILE ROUTES: a configuration of nets/straight's net with
# the route file ROUTES (beside FILE), no step log.
straight_sumocfg() {
  cat >"$1" <<XML
<configuration>
  <input><net-file value="$SRC/nets/straight/straight.net.xml"/><route-files value="$2"/></input>
  <report><no-step-log value="true"/></report>
</configuration>
XML
}

# The start SoC from SUMO's battery device: two cars at different charges
# (the vehicle's own actualBatteryCapacity, and the vType's), one car of a
# vType without the device; SUMO's 40 kWh is not the paper car's 77.76 kWh.
D=$TMP/batt-start
mkdir -p "$D-sc"
cat >"$D-sc/start.rou.xml" <<'XML'
<routes>
  <vType id="batt" vClass="passenger" sigma="0" emissionClass="Energy/unknown">
    <param key="has.battery.device" value="true"/>
    <param key="maximumBatteryCapacity" value="40000"/>
    <param key="actualBatteryCapacity" value="20000"/>
  </vType>
  <vType id="plain" vClass="passenger" sigma="0"/>
  <route id="r" edges="flat"/>
  <vehicle id="half" type="batt" route="r" depart="0"/>
  <vehicle id="quarter" type="batt" route="r" depart="5">
    <param key="actualBatteryCapacity" value="10000"/>
  </vehicle>
  <vehicle id="nodevice" type="plain" route="r" depart="10"/>
</routes>
XML
straight_sumocfg "$D-sc/start.sumocfg" start.rou.xml
for backend in libsumo traci; do
  mkdir -p "$D-$backend"
  if sumo_run "start SoC from the battery device ($backend)" "$D-$backend" -c "$D-sc/start.sumocfg" \
    --vehicle "$VEH" --backend "$backend" --end 60 \
    --sumo-arg=--battery-output --sumo-arg="$D-$backend/sumo-battery.xml"; then
    if python3 - "$D-$backend" <<'PYEOF'; then
import csv, json, sys
import xml.etree.ElementTree as ET
d = sys.argv[1]
start = {r["id"]: float(r["soc_start"]) for r in csv.DictReader(open(d + "/vehicles.csv"))}
want = {"half": 0.5, "quarter": 0.25, "nodevice": 0.9}
assert all(abs(start[k] - v) < 1e-9 for k, v in want.items()), start
summary = json.load(open(d + ".json"))["start_soc"]
assert summary == {"from_battery_device": 2, "from_soc_initial": 1,
                   "battery_device_overridden": 0, "pack_mismatches": 2,
                   "below_floor": 0, "above_soc_max": 0}, summary
assert json.load(open(d + "/run.json"))["start_soc"] == summary
err = open(d + ".err").read()
assert "warning: SUMO's battery device capacity differs from the vehicle file's pack by more than 5 % for 2 equipped vehicles, e.g. 'half': maximumBatteryCapacity 40000 Wh, pack (capacity_ah x nominal_voltage_v) 77760 Wh" in err, err
# SUMO's own device starts where aevsim does: no jump to 0.9 x 40000 Wh.
first = {}
for ts in ET.parse(d + "/sumo-battery.xml").getroot():
    for v in ts:
        first.setdefault(v.get("id"), float(v.get("actualBatteryCapacity")))
assert abs(first["half"] - 20000) < 50 and abs(first["quarter"] - 10000) < 50, first
PYEOF
      ok "start SoC from the battery device ($backend): 0.5, 0.25 and soc_initial 0.9 without it; counted, pack mismatch warned; SUMO's device starts there"
    else
      fail "start SoC from the battery device ($backend)" "see above"
    fi
  fi
done

# A fleet whose charges are spread through SUMO's parameters, one car at
# SoC 0.05 under the paper car's floor soc_min 0.1 (until 2026-12-24 that
# car stopped the whole run, exit 3): the run goes on. With --on-empty stop
# the low car is empty from its departure, halted and stranded where it
# departs, at its start SoC; the normal car drives its route. With limp the
# low car drives on its reserve, at most --limp-kmh. Counted and warned
# once. The devices are of the pack's size (77760 Wh): no pack warning.
D=$TMP/batt-low
mkdir -p "$D-sc"
cat >"$D-sc/low.rou.xml" <<'XML'
<routes>
  <vType id="batt" vClass="passenger" sigma="0" emissionClass="Energy/unknown">
    <param key="has.battery.device" value="true"/>
    <param key="maximumBatteryCapacity" value="77760"/>
    <param key="actualBatteryCapacity" value="38880"/>
  </vType>
  <route id="r" edges="flat"/>
  <vehicle id="normal" type="batt" route="r" depart="0" departPos="0" departSpeed="0"/>
  <vehicle id="low" type="batt" route="r" depart="5" departPos="0" departSpeed="0">
    <param key="actualBatteryCapacity" value="3888"/>
  </vehicle>
</routes>
XML
straight_sumocfg "$D-sc/low.sumocfg" low.rou.xml
for spec in "stop libsumo" "stop traci" "limp libsumo"; do
  read -r policy backend <<<"$spec"
  mkdir -p "$D-$policy-$backend"
  if sumo_run "a device charge below the floor ($policy, $backend)" "$D-$policy-$backend" \
    -c "$D-sc/low.sumocfg" --vehicle "$VEH" --backend "$backend" --end 120 --trace-period 0 \
    --on-empty "$policy"; then
    if got=$(python3 - "$D-$policy-$backend" "$policy" 2>&1 <<'PYEOF'
import csv, json, sys
d, policy = sys.argv[1:3]
veh = {r["id"]: r for r in csv.DictReader(open(d + "/vehicles.csv"))}
low, normal = veh["low"], veh["normal"]
assert abs(float(low["soc_start"]) - 0.05) < 1e-9, low
assert abs(float(normal["soc_start"]) - 0.5) < 1e-9, normal
assert float(normal["distance_m"]) > 1000 and normal["completed"] == "1", normal
events = [r for r in csv.DictReader(open(d + "/strandings.csv")) if r["id"] == "low"]
trace = [r for r in csv.DictReader(open(d + "/soc-trace.csv")) if r["id"] == "low"]
vmax = max(float(r["speed_mps"]) for r in trace)
if policy == "stop":
    # stranded at its departure (pos 0), at its start SoC, drawing nothing
    assert [e["event"] for e in events] == ["stranded"], events
    e = events[0]
    assert float(e["pos_m"]) < 1.0 and abs(float(e["soc"]) - 0.05) < 1e-6, e
    assert float(e["time_s"]) <= 7.0, e
    assert float(low["distance_m"]) < 1.0, low
    assert float(low["energy_out_wh"]) < 1e-6, low
    assert abs(float(low["soc_end"]) - 0.05) < 1e-9, low
else:
    assert events[0]["event"] == "limp" and float(events[0]["time_s"]) == 5.0, events
    assert vmax <= 20 / 3.6 + 0.01, vmax
    assert float(low["distance_m"]) > 300, low
    assert float(low["soc_end"]) < 0.05, low
summary = json.load(open(d + ".json"))["start_soc"]
assert summary == {"from_battery_device": 2, "from_soc_initial": 0,
                   "battery_device_overridden": 0, "pack_mismatches": 0,
                   "below_floor": 1, "above_soc_max": 0}, summary
assert json.load(open(d + "/run.json"))["start_soc"] == summary
err = open(d + ".err").read()
warn = ("warning: SUMO's battery device charge is at or below the vehicle file's "
        "floor soc_min for 1 equipped vehicle, e.g. 'low' (vType 'batt'): SoC "
        "0.0500, soc_min 0.1. Such a vehicle starts at that SoC, empty, and "
        "--on-empty applies from its departure: " + policy + ":")
assert err.count("warning: SUMO's battery device charge") == 1 and warn in err, err
assert "capacity differs" not in err, err
print("low car: %s, %.1f m, SoC %s -> %s, top %.2f m/s; normal car %.0f m" % (
    events[0]["event"], float(low["distance_m"]), low["soc_start"], low["soc_end"],
    vmax, float(normal["distance_m"])))
PYEOF
    ); then
      ok "a device charge below the floor ($policy, $backend): exit 0, $got; counted, warned once"
    else
      fail "a device charge below the floor ($policy, $backend)" "$got"
    fi
  fi
done

# The summary's span is what run.json says: every step counted at its
# length, the first and last step times (run.json's last_step_s) as they
# are, not rounded (at 0.5 s steps and --end 100: 99.5 s, not "100 s"; at
# 1 s, 60 steps are 60 s, not "59 s").
# Above 1 s (the longest --dt of cycle) a warning says the step is beyond
# what cycle takes, and how to replay.
for spec in "0.5 100 100 200 99.5" "1 60 60 60 59" "2 20 20 10 18"; do
  read -r dt end span n last <<<"$spec"
  run sumo --quiet -c "$STRAIGHT" --vehicle "$VEH" --end "$end" --outdir "$TMP/span-$dt" \
    --sumo-arg=--step-length --sumo-arg="$dt"
  want="$span s simulated ($n steps of $dt s, t = 0 to $last s) in "
  if [ "$rc" -eq 0 ] && grep -qF "$want" "$OUT" &&
    python3 -c 'import json,sys; r = json.load(open(sys.argv[1])); sys.exit(not (r["last_step_s"] == float(sys.argv[2]) and r["steps"] == int(sys.argv[3])))' \
      "$TMP/span-$dt/run.json" "$last" "$n"; then
    ok "summary span at $dt s steps, --end $end: '$want' as run.json"
  else
    fail "summary span at $dt s steps, --end $end" "want '$want'; got $(head -1 "$OUT"); $(excerpt "$ERR")"
  fi
  warned=0
  grep -qF "warning: SUMO's step, $dt s, is longer than 1 s, the longest --dt that cycle, paper and validate take" "$ERR" && warned=1
  if [ "$warned" -eq "$([ "$dt" = 2 ] && echo 1 || echo 0)" ]; then
    ok "step $dt s: the long-step warning $([ "$warned" = 1 ] && echo given || echo not given)"
  else
    fail "step $dt s: long-step warning" "$(excerpt "$ERR")"
  fi
done

# ---- 7. errors ----------------------------------------------------------------

# no_partial NAME DIR: a run that failed left DIR absent, or valid.
no_partial() {
  if [ ! -e "$2" ] || [ -z "$(ls -A "$2")" ]; then
    ok "$1: nothing written"
  else
    pycheck "$1" valid "$1" "$2"
  fi
}

expect "missing sumocfg: exit 3, names the path" 3 "$TMP/missing.sumocfg" \
  -- sumo --quiet -c "$TMP/missing.sumocfg" --vehicle "$VEH" --outdir "$TMP/e-missing"
no_partial "missing sumocfg" "$TMP/e-missing"

printf 'this is not XML\n' >"$TMP/not-xml.sumocfg"
expect "sumocfg that is not XML: exit 3 with file:line" 3 "$TMP/not-xml.sumocfg:1" \
  -- sumo --quiet -c "$TMP/not-xml.sumocfg" --vehicle "$VEH" --outdir "$TMP/e-notxml"
no_partial "sumocfg that is not XML" "$TMP/e-notxml"

if expect "vehicle file failing validation: exit 3, names file, element, attribute" 3 \
  "neg-mass-aev.xml" "<body>" "mass_kg" \
  -- sumo --quiet -c "$STRAIGHT" --vehicle "$NEGMASS" --outdir "$TMP/e-negmass"; then
  if grep -qE 'neg-mass-aev\.xml:[0-9]+:' "$ERR"; then
    ok "negative mass message names the line"
  else
    fail "negative mass message names the line" "$(excerpt "$ERR")"
  fi
fi
no_partial "vehicle file failing validation" "$TMP/e-negmass"

# A SUMO that the traci backend starts and that exits at once (here on an
# option it does not know) is reported when it exits, not after libtraci's
# 60 one-second connection retries.
T_START=$(date +%s)
if expect "traci: SUMO exiting at start-up is reported at once, exit 1" 1 \
  "sumo exited with status 1 before it accepted the connection" \
  -- sumo --quiet -c "$STRAIGHT" --vehicle "$VEH" --backend traci --outdir "$TMP/e-bogus" \
  --sumo-arg=--bogus-opt; then
  took=$(($(date +%s) - T_START))
  if [ "$took" -lt 20 ]; then
    ok "traci: SUMO exiting at start-up is reported in ${took} s (< 20 s)"
  else
    fail "traci: SUMO exiting at start-up is reported at once" "took ${took} s"
  fi
fi
no_partial "traci, SUMO exiting at start-up" "$TMP/e-bogus"

expect "mesoscopic SUMO: exit 3, says why the coupling needs the microscopic model" 3 \
  "$STRAIGHT" "mesoscopic" "setAccel" \
  -- sumo --quiet -c "$STRAIGHT" --vehicle "$VEH" --outdir "$TMP/e-meso" --sumo-arg=--mesosim
no_partial "mesoscopic SUMO" "$TMP/e-meso"

expect "unknown vType in --equip-type: exit 2, names the id" 2 "nosuchtype" \
  -- sumo --quiet -c "$GRID" --equip-type "nosuchtype=$VEH" --outdir "$TMP/e-type"
no_partial "unknown vType" "$TMP/e-type"

# --connect where nobody listens.
port=$(free_port)
t1=$(date +%s)
run sumo --quiet --connect "localhost:$port" --vehicle "$VEH" --outdir "$TMP/e-connect"
t2=$(date +%s)
if [ "$rc" -ne 1 ]; then
  fail "--connect to a port nobody listens on: exit 1" "exit $rc (141 = killed by SIGPIPE); stderr: $(excerpt "$ERR")"
elif ! grep -qi "cannot connect" "$ERR" || ! grep -qF "localhost:$port" "$ERR"; then
  fail "--connect to a port nobody listens on: message" "want 'cannot connect' and 'localhost:$port': $(excerpt "$ERR")"
else
  ok "--connect to a port nobody listens on: exit 1, 'cannot connect ... localhost:$port'"
fi
if [ $((t2 - t1)) -le 15 ]; then
  ok "--connect to a port nobody listens on gives up within 15 s ($((t2 - t1)) s)"
else
  fail "--connect gives up within 15 s" "took $((t2 - t1)) s"
fi
no_partial "--connect nobody" "$TMP/e-connect"

# SUMO dies in the middle of a TraCI run.
port=$(free_port)
D=$TMP/e-killed
sumo -c "$GRID" --remote-port "$port" --no-step-log >"$TMP/killed-sumo.log" 2>&1 &
spid=$!
${RUN_PREFIX[@]+"${RUN_PREFIX[@]}"} "$AEVSIM" sumo --quiet --connect "localhost:$port" --vehicle "$VEH" \
  --outdir "$D" >"$TMP/killed.out" 2>"$TMP/killed.err" &
apid=$!
# Kill SUMO after ~1.5 s, once the run is under way (500 trace rows), or
# earlier if it has already gone far (10000 rows, ~t = 500 s of the 2400 s,
# which take ~3 s over TraCI here), so that a faster machine still kills it
# mid-run.
for i in $(seq 1 150); do
  n=$(cat "$D/soc-trace.csv" 2>/dev/null | wc -l)
  [ "$n" -ge 10000 ] && break
  [ "$i" -ge 15 ] && [ "$n" -ge 500 ] && break
  kill -0 "$apid" 2>/dev/null || break
  sleep 0.1
done
killed=0
# (bash's "Killed" notice for the sumo job is not wanted in the log)
{
  if kill -0 "$spid" && kill -0 "$apid"; then
    kill -9 "$spid" && killed=1
  fi
  wait "$apid"
  krc=$?
  kill -9 "$spid" # still waiting for a client if the run ended first
  wait "$spid"
} 2>/dev/null
if [ "$killed" -ne 1 ]; then
  fail "SUMO dying mid-run" "the run ended (exit $krc) before SUMO could be killed"
else
  if [ "$krc" -eq 1 ] && grep -qiE "SUMO.*(fail|connection)" "$TMP/killed.err"; then
    ok "SUMO killed mid-run: exit 1, says SUMO failed ($(head -c 120 "$TMP/killed.err"))"
  else
    fail "SUMO killed mid-run: exit 1, says SUMO failed" "exit $krc (141 = killed by SIGPIPE); stderr: $(excerpt "$TMP/killed.err")"
  fi
  if grep -qF INCOMPLETE "$TMP/killed.out"; then
    ok "SUMO killed mid-run: the summary says INCOMPLETE"
  else
    fail "SUMO killed mid-run: the summary says INCOMPLETE" "stdout: '$(excerpt "$TMP/killed.out")'"
  fi
  if [ -f "$D/battery.xml" ]; then
    pycheck "killed outputs" valid "SUMO killed mid-run" "$D"
  else
    fail "SUMO killed mid-run: outputs" "no $D/battery.xml"
  fi
fi

# SUMO not installed: no shim to load (the variable is set for this run only).
AEVSIM_SUMO_SHIM=/nonexistent/libaev_sumo.so run sumo --quiet -c "$STRAIGHT" --vehicle "$VEH" --outdir "$TMP/e-noshim"
if [ "$rc" -eq 1 ] && grep -qF "SUMO is not available" "$ERR" && grep -qi "install" "$ERR"; then
  ok "SUMO not installed (AEVSIM_SUMO_SHIM=/nonexistent): exit 1, 'SUMO is not available', how to install"
else
  fail "SUMO not installed (AEVSIM_SUMO_SHIM=/nonexistent)" "exit $rc, want 1 and 'SUMO is not available' + install hint: $(excerpt "$ERR")"
fi
no_partial "SUMO not installed" "$TMP/e-noshim"

mkdir -p "$TMP/emptybin"
PATH=$TMP/emptybin run sumo --quiet -c "$STRAIGHT" --vehicle "$VEH" --gui --outdir "$TMP/e-gui"
if [ "$rc" -eq 1 ] && grep -qF "sumo-gui not found" "$ERR"; then
  ok "--gui without sumo-gui on PATH: exit 1, 'sumo-gui not found'"
else
  fail "--gui without sumo-gui on PATH" "exit $rc, want 1 and 'sumo-gui not found': $(excerpt "$ERR")"
fi

# ---- 7b. a second TraCI client removes an equipped vehicle --------------------
# SUMO with two clients: aevsim (--connect, order 1) and a python client
# (order 2) that removes flat0 at t = 30 s. libtraci's step then cannot
# read the subscription of the vanished vehicle; the shim reads what was lost
# by getters, and the run goes on: flat0 is removed (not arrived), and hill0,
# on another road, gets the same row as when nothing is removed. Every
# process is waited for with a bound and none is left behind.
REMOVER=$TMP/remover.py
cat >"$REMOVER" <<'PY'
import os, sys
sys.path.insert(0, os.path.join(os.environ.get("SUMO_HOME", "/usr/share/sumo"), "tools"))
import traci  # noqa: E402
port, victim, at = int(sys.argv[1]), sys.argv[2], float(sys.argv[3])
traci.init(port)
traci.setOrder(2)
while traci.simulation.getMinExpectedNumber() > 0:
    traci.simulationStep()
    if victim and traci.simulation.getTime() >= at and victim in traci.vehicle.getIDList():
        traci.vehicle.remove(victim)
        print("removed", victim, "at", traci.simulation.getTime(), flush=True)
        victim = ""
traci.close()
PY

# wait_bounded PID SECONDS: waits for PID, killing it (SIGKILL) after SECONDS;
# its exit status in $wrc (137 when it had to be killed).
wait_bounded() {
  local i
  for ((i = 0; i < $2 * 10; i++)); do
    kill -0 "$1" 2>/dev/null || break
    sleep 0.1
  done
  kill -0 "$1" 2>/dev/null && kill -9 "$1" 2>/dev/null
  wait "$1" 2>/dev/null
  wrc=$?
}

# listening PORT: something listens on the TCP port PORT.
listening() {
  python3 - "$1" <<'PY'
import sys
want = "%04X" % int(sys.argv[1])
for name in ("/proc/net/tcp", "/proc/net/tcp6"):
    try:
        lines = open(name).read().splitlines()[1:]
    except OSError:
        continue
    for line in lines:
        f = line.split()
        if f[1].rsplit(":", 1)[1] == want and f[3] == "0A":
            sys.exit(0)
sys.exit(1)
PY
}

# sumo_server LOG ARGS...: `sumo ARGS...` serving TraCI on a free port, its
# output in LOG; returns once it listens, with the port in $port and its
# pid in $spid. (aevsim gives up on a port after 3 s: it connects once SUMO
# listens, seen in /proc/net/tcp*, as a test connection would take a
# client's place.)
sumo_server() {
  local log=$1 i
  shift
  port=$(free_port)
  sumo "$@" --remote-port "$port" --no-step-log >"$log" 2>&1 &
  spid=$!
  for ((i = 0; i < 100; i++)); do
    listening "$port" && break
    kill -0 "$spid" 2>/dev/null || break
    sleep 0.1
  done
}

# two_clients NAME VICTIM [EQUIP...]: SUMO, aevsim (equipping by EQUIP, by
# default --vehicle) and the remover; outputs in $TMP/NAME, aevsim's exit
# status in $arc, the remover's in $prc, SUMO's in $src.
two_clients() {
  local name=$1 victim=$2 port spid apid ppid
  shift 2
  [ $# -gt 0 ] || set -- --vehicle "$VEH"
  sumo_server "$TMP/$name.sumo.log" -c "$STRAIGHT" --num-clients 2
  "$AEVSIM" sumo --quiet --json --connect "localhost:$port" --client-order 1 \
    "$@" --outdir "$TMP/$name" >"$TMP/$name.json" 2>"$TMP/$name.err" &
  apid=$!
  python3 "$REMOVER" "$port" "$victim" 30 >"$TMP/$name.py.log" 2>&1 &
  ppid=$!
  wait_bounded "$apid" 120
  arc=$wrc
  wait_bounded "$ppid" 20
  prc=$wrc
  wait_bounded "$spid" 20
  src=$wrc
}

if ! python3 -c "import sys; sys.path.insert(0, '${SUMO_HOME:-/usr/share/sumo}/tools'); import traci" 2>/dev/null; then
  echo "# skipped: SUMO's python traci is not in \$SUMO_HOME/tools: a second TraCI client removes an equipped vehicle"
else
  two_clients two-none ""
  if [ "$arc" -ne 0 ] || [ "$prc" -ne 0 ] || [ "$src" -ne 0 ]; then
    fail "two TraCI clients, nothing removed" "aevsim exit $arc, the other client $prc, SUMO $src; stderr: $(excerpt "$TMP/two-none.err")"
  fi
  two_clients two-flat0 flat0
  if [ "$arc" -eq 0 ] && [ "$prc" -eq 0 ] && [ "$src" -eq 0 ] &&
    grep -q "^removed flat0 at 30" "$TMP/two-flat0.py.log"; then
    ok "second TraCI client removes flat0 at 30 s: aevsim exit 0 (the remover and SUMO too)"
  else
    fail "second TraCI client removes flat0" "aevsim exit $arc, remover $prc ($(excerpt "$TMP/two-flat0.py.log")), SUMO $src; stderr: $(excerpt "$TMP/two-flat0.err")"
  fi
  got=$(python3 - "$TMP/two-flat0" "$TMP/two-none" <<'PY'
import csv, os, sys
def rows(d):
    with open(os.path.join(d, "vehicles.csv"), newline="") as f:
        return {r["id"]: r for r in csv.DictReader(f)}
cut, ref = rows(sys.argv[1]), rows(sys.argv[2])
bad = []
f0 = cut.get("flat0")
if not f0 or (f0["removed"], f0["completed"], f0["arrival_s"]) != ("1", "0", "30.000"):
    bad.append("flat0 %s" % ({k: f0[k] for k in ("removed", "completed", "arrival_s")} if f0 else "missing"))
if ref.get("flat0", {}).get("completed") != "1":
    bad.append("flat0 did not complete when nothing is removed")
if "hill0" not in cut or cut.get("hill0") != ref.get("hill0"):
    bad.append("hill0 differs: %s / %s" % (cut.get("hill0"), ref.get("hill0")))
with open(os.path.join(sys.argv[1], "strandings.csv")) as f:
    if not any(l.startswith("30.000,flat0,removed,") for l in f):
        bad.append("no removed event for flat0 in strandings.csv")
print(" ".join(bad) if bad else "ok")
PY
)
  if [ "$got" = ok ]; then
    ok "second TraCI client removes flat0: flat0 removed 1, completed 0, arrival 30 s, a removed event; hill0's row as without the removal"
  else
    fail "second TraCI client removes flat0: vehicles.csv" "$got"
  fi
  if python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); sys.exit(not (d["removed"] == 1 and d["vehicles_arrived"] == d["vehicles_equipped"] - 1))' \
    "$TMP/two-flat0.json"; then
    ok "second TraCI client removes flat0: --json removed 1, one equipped vehicle fewer arrived"
  else
    fail "second TraCI client removes flat0: --json" "$(excerpt "$TMP/two-flat0.json")"
  fi
fi

# The same with a vehicle aevsim did not equip (hill0; flat0, flat1 and flat2
# are): SUMO's simulation subscription lists it in no arrived list, but its
# departure was counted, so the vehicles running must drop when it goes.
# Four run at once from 60 s (flat0 and hill0 are still on the road) when
# nothing is removed, three when hill0 is removed at 30 s. (Before: 4 both
# times, the removal unseen.)
if python3 -c "import sys; sys.path.insert(0, '${SUMO_HOME:-/usr/share/sumo}/tools'); import traci" 2>/dev/null; then
  two_clients two-hill0 hill0 --equip-ids "flat0,flat1,flat2=$VEH"
  got=$(python3 - "$TMP/two-hill0.json" "$TMP/two-none.json" "$TMP/two-hill0" <<'PY'
import csv, json, os, sys
cut, ref = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
with open(os.path.join(sys.argv[3], "vehicles.csv"), newline="") as f:
    rows = {r["id"]: r for r in csv.DictReader(f)}
bad = []
if (ref["max_running"], cut["max_running"]) != (4, 3):
    bad.append("max_running %s, and %s with nothing removed; want 3 and 4" % (cut["max_running"], ref["max_running"]))
if cut["removed"] != 0 or cut["vehicles_equipped"] != 3 or cut["vehicles_arrived"] != 3:
    bad.append("removed %s, equipped %s, arrived %s; want 0, 3, 3" % (cut["removed"], cut["vehicles_equipped"], cut["vehicles_arrived"]))
if sorted(rows) != ["flat0", "flat1", "flat2"] or any(r["completed"] != "1" for r in rows.values()):
    bad.append("vehicles.csv %s" % {i: r["completed"] for i, r in rows.items()})
print(" ".join(bad) if bad else "ok")
PY
)
  if [ "$arc" -eq 0 ] && [ "$prc" -eq 0 ] && [ "$src" -eq 0 ] && [ "$got" = ok ] &&
    grep -q "^removed hill0 at 30" "$TMP/two-hill0.py.log"; then
    ok "second TraCI client removes hill0, not equipped, at 30 s: exit 0, --json max_running 3 (4 without the removal), the equipped flat* complete"
  else
    fail "second TraCI client removes hill0, not equipped" "aevsim exit $arc, remover $prc, SUMO $src; $got; stderr: $(excerpt "$TMP/two-hill0.err")"
  fi
fi

# ---- 7c. --connect ends where the running SUMO would ---------------------------
# SUMO 1.15 under TraCI runs past its --end (a plain python traci loop does
# too): aevsim asks the SUMO it connects to for its end (getEndTime) and
# stops there as -c does, at the last step that starts before it. A SUMO
# without an end (-1) runs until its traffic is done; aevsim's --end wins.

# connect_end NAME SUMO_END [AEVSIM_ARGS...]: SUMO on straight with --end
# SUMO_END, and aevsim connected to it; outputs in $TMP/NAME, --json in
# $TMP/NAME.json, aevsim's exit status in $arc, SUMO's in $src.
connect_end() {
  local name=$1 end=$2 port spid apid
  shift 2
  sumo_server "$TMP/$name.sumo.log" -c "$STRAIGHT" --end "$end"
  "$AEVSIM" sumo --quiet --json --connect "localhost:$port" --vehicle "$VEH" \
    --outdir "$TMP/$name" "$@" >"$TMP/$name.json" 2>"$TMP/$name.err" &
  apid=$!
  wait_bounded "$apid" 120
  arc=$wrc
  wait_bounded "$spid" 20
  src=$wrc
}

# json_time FILE: the summary's last step time, or "-".
json_time() {
  python3 -c 'import json, sys; print("%g" % json.load(open(sys.argv[1]))["time_s"])' "$1" 2>/dev/null || echo -
}

connect_end conn-end100 100
t=$(json_time "$TMP/conn-end100.json")
if [ "$arc" -eq 0 ] && [ "$src" -eq 0 ] && [ "$t" = 99 ] &&
  grep -q '"last_step_s": 99.000' "$TMP/conn-end100/run.json"; then
  ok "--connect to a SUMO started with --end 100: the run ends at its last step, 99 s (exit 0, SUMO too)"
else
  fail "--connect to a SUMO started with --end 100" "aevsim exit $arc, SUMO $src, last step $t s (want 99); stderr: $(excerpt "$TMP/conn-end100.err")"
fi
connect_end conn-end100-own 100 --end 50
t=$(json_time "$TMP/conn-end100-own.json")
if [ "$arc" -eq 0 ] && [ "$src" -eq 0 ] && [ "$t" = 49 ]; then
  ok "--connect with --end 50 to a SUMO started with --end 100: aevsim's end wins, 49 s"
else
  fail "--connect with --end 50 to a SUMO with --end 100" "aevsim exit $arc, SUMO $src, last step $t s (want 49); stderr: $(excerpt "$TMP/conn-end100-own.err")"
fi
connect_end conn-noend -1
t=$(json_time "$TMP/conn-noend.json")
if [ "$arc" -eq 0 ] && [ "$src" -eq 0 ] && [ "$t" != - ] &&
  python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); sys.exit(not (d["time_s"] > 150 and d["vehicles_equipped"] > 0 and d["vehicles_arrived"] == d["vehicles_equipped"]))' \
    "$TMP/conn-noend.json"; then
  ok "--connect to a SUMO with no end (--end -1): the run goes on until every vehicle arrived ($t s)"
else
  fail "--connect to a SUMO with no end" "aevsim exit $arc, SUMO $src, last step $t s; stderr: $(excerpt "$TMP/conn-noend.err")"
fi

# ---- 8. equip rules (grid, --end 900) -------------------------------------------

ROU=$SC/grid/grid.rou.xml
if sumo_run "grid --equip-type mix" "$TMP/eq-mix" -c "$GRID" --end 900 --equip-type "mix=$VEH"; then
  pycheck "equip mix" equip_mix "$TMP/eq-mix" "$ROU"
fi
IDS=car0,car7,mix2,delivery1
if sumo_run "grid --equip-ids" "$TMP/eq-ids" -c "$GRID" --end 900 --equip-ids "$IDS=$VEH"; then
  pycheck "equip ids" equip_ids "$TMP/eq-ids" "$IDS"
  if grep -q "warning: --equip-ids" "$TMP/eq-ids.err"; then
    fail "--equip-ids of declared vehicles: no warning" "$(excerpt "$TMP/eq-ids.err")"
  else
    ok "--equip-ids of declared vehicles: no warning"
  fi
fi
# An id no file declares (a typo) equips nothing: the run says so.
if sumo_run "grid --equip-ids with a typo" "$TMP/eq-typo" -c "$GRID" --end 60 \
  --equip-ids "car0,nosuch=$VEH"; then
  if grep -qF "warning: --equip-ids: 1 id is no vehicle, trip or flow member of the scenario's files, e.g. 'nosuch'" \
    "$TMP/eq-typo.err" && python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); sys.exit(d["undeclared_ids"] != 1)' "$TMP/eq-typo.json"; then
    ok "--equip-ids with an id no file declares: a warning naming it, undeclared_ids 1 in --json"
  else
    fail "--equip-ids with a typo" "$(excerpt "$TMP/eq-typo.err")"
  fi
fi
if sumo_run "grid --equip-prob (1)" "$TMP/eq-p1" -c "$GRID" --end 900 --equip-prob "0.5=$VEH" --seed 7 &&
  sumo_run "grid --equip-prob (2)" "$TMP/eq-p2" -c "$GRID" --end 900 --equip-prob "0.5=$VEH" --seed 7; then
  pycheck "equip prob" equip_prob "$TMP/eq-p1" "$TMP/eq-p2" "$TMP/eq-p1.json" 0.5
fi
if sumo_run "grid --equip-type car --equip-prob" "$TMP/eq-first" -c "$GRID" --end 900 \
  --equip-type "car=$WEAK" --equip-prob "0.5=$VEH" --seed 7; then
  pycheck "equip first match" equip_first "$TMP/eq-first" "$ROU" "$WEAK" "$VEH"
fi
if sumo_run "grid --vehicle" "$TMP/eq-veh" -c "$GRID" --end 900 --vehicle "$VEH"; then
  pycheck "equip vehicle" no_delivery "$TMP/eq-veh" "$ROU"
fi
eqdirs=()
for d in eq-mix eq-ids eq-p1 eq-p2 eq-first eq-veh; do
  [ -f "$TMP/$d/battery.xml" ] && eqdirs+=("$TMP/$d")
done
[ ${#eqdirs[@]} -gt 0 ] && pycheck "equip outputs" valid "equip runs" "${eqdirs[@]}"

# The vType parameter aev.vehicle equips a mixed fleet from the scenario's own
# files (paths relative to the sumocfg), loading five definitions during the
# run (more than the first allocation holds: the vehicles already on the road
# keep theirs).
D=$TMP/vtype-param
if sumo_run "vType parameter aev.vehicle" "$D" -c "$SRC/tests/fixtures/vtype-param/vtype-param.sumocfg"; then
  got=$(python3 - "$D/vehicles.csv" <<'PY'
import csv, sys
rows = {r["id"]: r for r in csv.DictReader(open(sys.argv[1]))}
want = {"a": "vehicles/paper-aev.xml", "b": "../weak-aev.xml", "c": "../tiny-battery-aev.xml",
        "d": "./../weak-aev.xml", "e": "../../fixtures/weak-aev.xml"}
bad = [k for k, f in want.items()
       if k not in rows or not rows[k]["vehicle_file"].endswith(f)]
if rows.get("c", {}).get("stranded") != "1":
    bad.append("c not stranded")
a, b = rows.get("a"), rows.get("b")
if not (a and b and float(a["arrival_s"]) - float(a["depart_s"]) < float(b["arrival_s"]) - float(b["depart_s"])):
    bad.append("the weak car b is not slower than the paper car a")
print(" ".join(bad) if bad else "ok")
PY
)
  if [ "$got" = ok ]; then
    ok "vType parameter aev.vehicle: 5 vehicles equipped with their own files, the tiny battery strands, the weak car is slower"
  else
    fail "vType parameter aev.vehicle" "$got"
  fi
fi

# ---- 9. memory does not grow with simulated time ------------------------------
# The corridor to 300 s and to its end (2253 s, ~100 vehicles on the road all
# along, 1 s traces): the peak RSS may differ by SUMO's own growth, not by
# anything per step or per vehicle of ours (a leak of 100 bytes per
# vehicle-step would add ~20 MB).
peak_kb() {
  python3 - "$AEVSIM" "$@" <<'PY'
import resource, subprocess, sys
subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
PY
}
CORRIDOR=$SC/corridor/corridor.sumocfg
if [ -n "${AEV_SANITIZED:-}" ]; then
  # ASan keeps freed memory in quarantine and adds shadow memory: its peak
  # RSS says nothing about our allocations (the plain build checks this).
  echo "# skipped under the sanitizers: memory does not grow with simulated time"
elif short_kb=$(peak_kb sumo -c "$CORRIDOR" --vehicle "$VEH" --outdir "$TMP/mem-short" --quiet --end 300) &&
  long_kb=$(peak_kb sumo -c "$CORRIDOR" --vehicle "$VEH" --outdir "$TMP/mem-long" --quiet); then
  if [ $((long_kb - short_kb)) -lt 8192 ]; then
    ok "memory: corridor to 300 s ${short_kb} kB, to the end ${long_kb} kB peak RSS (< 8 MB apart)"
  else
    fail "memory grows with simulated time" "300 s: ${short_kb} kB, end: ${long_kb} kB"
  fi
else
  fail "memory" "the corridor runs failed"
fi

echo "# runtime $(($(date +%s) - T0)) s"
finish
