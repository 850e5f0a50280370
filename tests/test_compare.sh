#!/usr/bin/env bash
# test_compare.sh - `aevsim compare` end to end against the real SUMO 1.15:
# every output is written and valid (PNG sizes, SVG and HTML parse, the
# report embeds the figures), the --json figures hang together and can be
# recomputed by hand from the CSVs, the exported cycles re-run offline give
# the coupled energy (grid through compare, hilly through `aevsim sumo
# --export-cycles`), the representative vehicle is the one closest to the
# median, two runs are byte-identical, and errors give the documented exit
# codes and messages.
#
# Usage: AEVSIM=/path/to/aevsim SUMO_HOME=/usr/share/sumo \
#          bash tests/test_compare.sh SOURCE_DIR SCRATCH_DIR
# Prints "ok - NAME" or "FAIL - NAME: WHY" per check, then "N passed, M failed";
# exits 1 if any check failed. Needs sumo (Debian's package) and python3.
# Runs in ~18 s.
#
# Offline vs coupled net battery energy (energy_out_kwh - regen_in_kwh of
# `aevsim cycle --driver exact --dt 1` on the exported cycle, against net_wh
# of sumo/vehicles.csv), worst relative error seen when this was written:
# grid, all 270 counted vehicles: 0.00022 % (mix36); representative-cycle.csv
# (car25): 0.00016 %; hilly, all 175 vehicles, grade non-zero in every cycle:
# 0.0043 % (W_north_E.23). (Re-run 2026-12-21, after the grid's trips were made
# to start and end at rest.) The limit checked is 0.5 %.
set -u

SRC=${1:?usage: test_compare.sh SOURCE_DIR SCRATCH_DIR}
TMP=${2:?usage: test_compare.sh SOURCE_DIR SCRATCH_DIR}
AEVSIM=${AEVSIM:?set AEVSIM to the aevsim binary}
. "$SRC/tests/lib.sh"
prepare_sumo_run

VEH=$SRC/vehicles/paper-aev.xml
NEGMASS=$SRC/tests/fixtures/neg-mass-aev.xml
GRID=$SRC/scenarios/grid/grid.sumocfg
HILLY=$SRC/scenarios/hilly/hilly.sumocfg
OUT=$TMP/out
ERR=$TMP/err
PY=$TMP/compare_checks.py
T0=$(date +%s)


if command -v timeout >/dev/null 2>&1; then
  RUN_PREFIX=("$(command -v timeout)" -k 5 120)
else
  RUN_PREFIX=()
fi

if ! command -v sumo >/dev/null 2>&1; then
  echo "sumo is not on PATH: these tests need Debian's sumo package"
  echo "0 passed, 1 failed"
  exit 1
fi

# compare_run NAME OUTDIR ARGS...: `aevsim compare --quiet --json --outdir
# OUTDIR ARGS...`; stdout to OUTDIR.json, stderr to OUTDIR.err. Counts a
# failure of NAME and returns 1 unless it exits 0.
compare_run() {
  local name=$1 dir=$2
  shift 2
  run compare --quiet --json --outdir "$dir" "$@"
  cp "$OUT" "$dir.json"
  cp "$ERR" "$dir.err"
  if [ "$rc" -ne 0 ]; then
    fail "$name" "aevsim compare $* exited $rc; stderr: $(excerpt "$ERR")"
    return 1
  fi
  ok "$name: exit 0"
  return 0
}

# ---- the checks that need parsing -------------------------------------------

cat >"$PY" <<'PYEOF'
import base64, csv, glob, html.parser, json, math, os, re, struct, subprocess, sys
import xml.etree.ElementTree as ET

AEVSIM = os.environ["AEVSIM"]

sys.path.insert(0, os.environ["AEV_TESTS_DIR"])
from checklib import ok, fail, verdict, rows, num  # noqa: E402

def load_json(path):
    with open(path) as f:
        return json.load(f)

def rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)

def quantile7(sorted_vals, p):
    """Hyndman-Fan type 7 (numpy's default): linear between order stats."""
    n = len(sorted_vals)
    h = p * (n - 1)
    i = int(math.floor(h))
    if i + 1 >= n:
        return sorted_vals[-1]
    return sorted_vals[i] + (h - i) * (sorted_vals[i + 1] - sorted_vals[i])

# The six figures and the PNG size compare_report.c asks PLplot for
# (fig_tracking 1000x700, PNG_W x PNG_H = 1000x600, fig_density 1000x900,
# fig_full_throttle 1000x700).
FIGS = [("1-speed-tracking", 1000, 700), ("2-soc-distance", 1000, 600),
        ("3-soc-time", 1000, 600), ("4-wh-per-km-histogram", 1000, 600),
        ("5-speed-accel-density", 1000, 900), ("6-full-throttle", 1000, 700)]
PNG_SIG = b"\x89PNG\r\n\x1a\n"

def png_size(data):
    """(width, height) from the IHDR chunk, or a string saying what is wrong."""
    if data[:8] != PNG_SIG:
        return "no PNG signature (%r)" % data[:8]
    if len(data) < 33 or data[12:16] != b"IHDR":
        return "first chunk is not IHDR"
    return struct.unpack(">II", data[16:24])

# 1. the files -----------------------------------------------------------------

def files(outdir):
    want = ["report.md", "report.html", "compare.csv", "vehicles-counted.csv",
            "representative-cycle.csv", "sumo/soc-trace.csv", "sumo/battery.xml",
            "sumo/vehicles.csv"]
    want += ["plots/%s.%s" % (s, e) for s, _, _ in FIGS for e in ("png", "svg")]
    bad = [f for f in want if not (os.path.isfile(os.path.join(outdir, f))
                                   and os.path.getsize(os.path.join(outdir, f)) > 0)]
    ncyc = len(glob.glob(os.path.join(outdir, "cycles", "*.csv")))
    nveh = len(rows(os.path.join(outdir, "sumo", "vehicles.csv")))
    if ncyc == 0 or ncyc != nveh:
        bad.append("cycles/ has %d CSVs, sumo/vehicles.csv %d rows" % (ncyc, nveh))
    left = [os.path.relpath(p, outdir) for p in
            glob.glob(os.path.join(outdir, "**", "*.tmp"), recursive=True)]
    bad += ["temporary file left: %s" % p for p in left]
    verdict("outputs: report.md, report.html, compare.csv, vehicles-counted.csv, "
            "representative-cycle.csv, sumo/{soc-trace.csv,battery.xml,vehicles.csv}, "
            "the 12 plots and one cycles/*.csv per equipped vehicle, no *.tmp left",
            bad, "%d cycle files" % ncyc)

    bad, got = [], []
    for stem, w, h in FIGS:
        with open(os.path.join(outdir, "plots", stem + ".png"), "rb") as f:
            s = png_size(f.read())
        if isinstance(s, str):
            bad.append("%s.png: %s" % (stem, s))
        elif s != (w, h):
            bad.append("%s.png: IHDR %dx%d, want %dx%d" % (stem, s[0], s[1], w, h))
        else:
            got.append("%dx%d" % s)
    verdict("plots: every PNG has the PNG signature and the IHDR size asked for "
            "(1000x700, 1000x600 x3, 1000x900, 1000x700)", bad, " ".join(got))

    bad = []
    for stem, w, h in FIGS:
        p = os.path.join(outdir, "plots", stem + ".svg")
        try:
            root = ET.parse(p).getroot()
        except ET.ParseError as e:
            bad.append("%s.svg: %s" % (stem, e))
            continue
        if root.tag not in ("svg", "{http://www.w3.org/2000/svg}svg"):
            bad.append("%s.svg: root <%s>" % (stem, root.tag))
        dims = []
        for a in ("width", "height"):
            v = root.get(a)
            m = re.match(r"^\s*([0-9.]+)", v or "")
            if not m:
                bad.append("%s.svg: %s=%r" % (stem, a, v))
            else:
                dims.append(float(m.group(1)))
        if len(dims) == 2 and dims != [w, h]:
            bad.append("%s.svg: width/height %s, want %dx%d" % (stem, dims, w, h))
    verdict("plots: every SVG parses as XML, root <svg> with width/height "
            "attributes of the figure's size", bad)

    class Checker(html.parser.HTMLParser):
        VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link",
                "meta", "source", "track", "wbr"}

        def __init__(self):
            super().__init__(convert_charrefs=True)
            self.stack, self.problems, self.imgs = [], [], []

        def handle_starttag(self, tag, attrs):
            if tag == "img":
                self.imgs.append(dict(attrs))
            if tag not in self.VOID:
                self.stack.append(tag)

        def handle_endtag(self, tag):
            if tag in self.VOID:
                return
            if not self.stack or self.stack[-1] != tag:
                self.problems.append("</%s> closes <%s>" % (tag, self.stack[-1] if
                                                           self.stack else "nothing"))
            else:
                self.stack.pop()

    with open(os.path.join(outdir, "report.html"), encoding="utf-8") as f:
        text = f.read()
    ch = Checker()
    bad = []
    try:
        ch.feed(text)
        ch.close()
    except Exception as e:  # html.parser raises on very broken input only
        bad.append("html.parser: %s" % e)
    bad += ch.problems
    if ch.stack:
        bad.append("unclosed: %s" % ch.stack)
    if not text.lstrip().lower().startswith("<!doctype html>"):
        bad.append("no <!DOCTYPE html>")
    verdict("report.html parses with html.parser, every element closed in order", bad)

    bad, sizes = [], []
    uris = [i.get("src", "") for i in ch.imgs if i.get("src", "").startswith(
        "data:image/png;base64,")]
    if len(uris) != 6 or text.count("data:image/png;base64,") != 6:
        bad.append("%d <img> with a data:image/png;base64, src (%d in the text), "
                   "want 6" % (len(uris), text.count("data:image/png;base64,")))
    by_alt = {i.get("alt"): i.get("src", "") for i in ch.imgs}
    for stem, w, h in FIGS:
        src = by_alt.get(stem, "")
        if not src.startswith("data:image/png;base64,"):
            bad.append("no embedded image with alt=%s" % stem)
            continue
        try:
            data = base64.b64decode(src[len("data:image/png;base64,"):], validate=True)
        except ValueError as e:
            bad.append("%s: base64: %s" % (stem, e))
            continue
        s = png_size(data)
        if isinstance(s, str):
            bad.append("%s: %s" % (stem, s))
            continue
        if s != (w, h):
            bad.append("%s: embedded PNG %dx%d, want %dx%d" % (stem, s[0], s[1], w, h))
        with open(os.path.join(outdir, "plots", stem + ".png"), "rb") as f:
            if f.read() != data:
                bad.append("%s: embedded PNG differs from plots/%s.png" % (stem, stem))
        sizes.append(str(len(data)))
    verdict("report.html embeds six data:image/png;base64 images that decode to "
            "valid PNGs, each byte-identical to its plots/*.png", bad,
            "bytes " + " ".join(sizes))

    with open(os.path.join(outdir, "report.md"), encoding="utf-8") as f:
        md = f.read()
    bad = ["no ](plots/%s.png)" % s for s, _, _ in FIGS if "](plots/%s.png)" % s not in md]
    verdict("report.md references the six PNGs as images", bad)

# 2. the JSON figures ----------------------------------------------------------

ENERGY = ("wh_per_km", "regen_share", "soc_drop_per_100km", "range_km")
PATTERN = ("mean_speed_mps", "max_speed_mps", "idle_share", "stops_per_km",
           "pke_mps2", "rpa_mps2", "limited_share")
EXCLUDED = ("short_trip", "running_at_end", "teleported", "stranded",
            "removed", "other_vehicle_file")
REASONS = {"trip shorter than the minimum (or of no distance)": "short_trip",
           "still driving at the end of the run": "running_at_end",
           "teleported by SUMO": "teleported",
           "stranded at the SoC floor": "stranded",
           "removed before its destination (by SUMO: a collision, "
           "time-to-teleport.remove; or by another TraCI client)": "removed",
           "equipped with another vehicle file": "other_vehicle_file"}

def counted_rows(outdir):
    return [r for r in rows(os.path.join(outdir, "vehicles-counted.csv"))
            if r["counted"] == "1"]

def json_figures(label, outdir, jsonpath, min_km, want="some"):
    """want: "some" vehicles counted, or "none" (every trip shorter than
    min_km): then the traffic figures must be null."""
    min_m = 1000.0 * float(min_km)
    try:
        d = load_json(jsonpath)
    except (OSError, ValueError) as e:
        fail("%s: --json parses" % label, str(e))
        return
    ok("%s: --json parses" % label)
    if d.get("completed") is not True:
        fail("%s: --json completed" % label, repr(d.get("completed")))
    t = d["traffic"]
    vc = rows(os.path.join(outdir, "vehicles-counted.csv"))
    sv = rows(os.path.join(outdir, "sumo", "vehicles.csv"))
    ex = t["excluded"]
    bad = []
    if sorted(ex) != sorted(EXCLUDED):
        bad.append("excluded keys %s" % sorted(ex))
    total = t["counted"] + sum(ex.values())
    if total != t["equipped"]:
        bad.append("counted %d + excluded %d != equipped %d"
                   % (t["counted"], sum(ex.values()), t["equipped"]))
    if t["equipped"] != len(vc) or t["equipped"] != len(sv):
        bad.append("equipped %d, vehicles-counted.csv %d rows, sumo/vehicles.csv %d"
                   % (t["equipped"], len(vc), len(sv)))
    if sorted(r["id"] for r in vc) != sorted(r["id"] for r in sv):
        bad.append("vehicles-counted.csv and sumo/vehicles.csv list other ids")
    if abs(t["min_trip_km"] - float(min_km)) > 1e-12:
        bad.append("min_trip_km %r, want %s" % (t["min_trip_km"], min_km))
    if want == "some" and t["counted"] <= 0:
        bad.append("nothing counted")
    if want == "none" and t["counted"] != 0:
        bad.append("%d counted, want none" % t["counted"])
    verdict("%s: counted + excluded == equipped == rows of vehicles-counted.csv and "
            "of sumo/vehicles.csv" % label, bad, "%d counted + %s = %d"
            % (t["counted"], ", ".join("%d %s" % (v, k) for k, v in ex.items() if v),
               t["equipped"]))

    bad = []
    n1 = sum(r["counted"] == "1" for r in vc)
    if n1 != t["counted"]:
        bad.append("%d rows with counted=1, JSON counted %d" % (n1, t["counted"]))
    by_reason = dict.fromkeys(EXCLUDED, 0)
    for r in vc:
        if r["counted"] == "1":
            if r["reason"] != "counted":
                bad.append("%s counted=1 with reason %r" % (r["id"], r["reason"]))
        elif r["counted"] != "0":
            bad.append("%s counted=%r" % (r["id"], r["counted"]))
        elif r["reason"] not in REASONS:
            bad.append("%s not counted, reason %r" % (r["id"], r["reason"]))
        else:
            by_reason[REASONS[r["reason"]]] += 1
    if by_reason != ex:
        bad.append("reasons in the CSV %s, JSON excluded %s" % (by_reason, ex))
    verdict("%s: counted == rows with counted=1; every other row has a known reason, "
            "and the reasons add up to the JSON's excluded counts" % label, bad)

    # The distance: vehicles.csv's (3 decimals) and vehicles-counted.csv's
    # (6 significant digits) both round, so a counted trip can print as the
    # minimum exactly, never below it.
    svd = {r["id"]: r for r in sv}
    bad = []
    low = math.inf
    for r in vc:
        dm = num(svd[r["id"]]["distance_m"]) if r["id"] in svd else math.nan
        if r["counted"] == "1":
            low = min(low, dm)
            if not (dm >= min_m and num(r["distance_m"]) >= min_m):
                bad.append("%s counted with %s m (vehicles.csv %s m)"
                           % (r["id"], r["distance_m"], dm))
        elif r["reason"].startswith("trip shorter than the minimum") and not dm <= min_m:
            bad.append("%s short trip with %s m" % (r["id"], dm))
    verdict("%s: every counted vehicle drove >= %g m, every short trip <= it"
            % (label, min_m), bad, "shortest counted %.1f m" % low)
    if want == "none":
        bad = ["traffic %s %s = %r" % (k, f, v) for k in ENERGY + PATTERN
               for f, v in t[k].items() if v is not None]
        bad += ["%s traffic_over_cycle %s %s = %r" % (c["name"], k, f, v)
                for c in d["cycles"] for k in ENERGY
                for f, v in c["traffic_over_cycle"][k].items() if v is not None]
        if t["representative_id"] is not None:
            bad.append("representative_id %r" % t["representative_id"])
        if os.path.exists(os.path.join(outdir, "representative-cycle.csv")):
            bad.append("representative-cycle.csv written")
        for f in ("report.md", "report.html", "compare.csv"):
            if not os.path.isfile(os.path.join(outdir, f)):
                bad.append("no %s" % f)
        verdict("%s: nothing counted: every traffic figure and ratio is null, no "
                "representative, the report is still written" % label, bad)
        return

    names = [c["name"] for c in d["cycles"]]
    verdict("%s: cycles udds and hwfet in the JSON" % label,
            [] if "udds" in names and "hwfet" in names else ["cycles %s" % names],
            ", ".join(names))

    bad = []
    for k in ENERGY + PATTERN:
        q = t[k]
        if not (q["p10"] <= q["p50"] <= q["p90"]):
            bad.append("%s p10 %r p50 %r p90 %r" % (k, q["p10"], q["p50"], q["p90"]))
    w = t["wh_per_km"]
    verdict("%s: traffic p10 <= p50 <= p90 for every figure" % label, bad,
            "Wh/km %.2f / %.2f / %.2f" % (w["p10"], w["p50"], w["p90"]))

    bad = []
    for k in ENERGY:
        q = t[k]
        if not (q["ci95_lo"] <= q["value"] <= q["ci95_hi"]):
            bad.append("traffic %s: %r not in [%r, %r]" % (k, q["value"], q["ci95_lo"],
                                                          q["ci95_hi"]))
        for c in d["cycles"]:
            r = c["traffic_over_cycle"][k]
            if not (r["ci95_lo"] <= r["value"] <= r["ci95_hi"]):
                bad.append("%s/%s %s: %r not in [%r, %r]" % ("traffic", c["name"], k,
                                                            r["value"], r["ci95_lo"],
                                                            r["ci95_hi"]))
    verdict("%s: ci95_lo <= value <= ci95_hi for every traffic figure and every ratio"
            % label, bad, "Wh/km %.2f in [%.2f, %.2f]" % (w["value"], w["ci95_lo"],
                                                       w["ci95_hi"]))

    # The JSON prints reals with 10 significant digits (JSON_REAL_PRECISION),
    # i.e. up to 5e-10 relative each: the 1e-9 asked for plus that rounding
    # of the three numbers compared.
    tol = 1e-9 + 3 * 5e-10
    bad, worst = [], 0.0
    for c in d["cycles"]:
        for k in ENERGY:
            ref = c[k]
            if ref is None or ref <= 0:
                continue
            r = c["traffic_over_cycle"][k]
            for f in ("value", "p10", "p50", "p90", "ci95_lo", "ci95_hi"):
                want = t[k][f] / ref
                e = rel(r[f], want)
                worst = max(worst, e)
                if not e <= tol:
                    bad.append("%s %s %s: %r, traffic/cycle %r" % (c["name"], k, f, r[f],
                                                                  want))
    verdict("%s: every traffic_over_cycle figure (value, p10..p90, ci) == traffic's / "
            "the cycle's within 1e-9 relative + JSON rounding" % label, bad,
            "worst %.2g" % worst)

def short_grows(j1, j2, outdir2):
    a, b = load_json(j1)["traffic"], load_json(j2)["traffic"]
    km = b["min_trip_km"]
    sa, sb = a["excluded"]["short_trip"], b["excluded"]["short_trip"]
    bad = []
    if not sb > sa:
        bad.append("short trips %d at 1 km, %d at 2 km" % (sa, sb))
    if b["equipped"] != a["equipped"]:
        bad.append("equipped %d vs %d" % (a["equipped"], b["equipped"]))
    if not b["counted"] < a["counted"]:
        bad.append("counted %d at 1 km, %d at 2 km" % (a["counted"], b["counted"]))
    verdict("--min-trip-km %g: more short trips, fewer counted than at the default 1 km"
            % km,
            bad, "short %d -> %d, counted %d -> %d" % (sa, sb, a["counted"], b["counted"]))

# 3. the aggregate by hand -----------------------------------------------------

def by_hand(label, outdir, jsonpath):
    t = load_json(jsonpath)["traffic"]
    ids = [r["id"] for r in counted_rows(outdir)]
    sv = {r["id"]: r for r in rows(os.path.join(outdir, "sumo", "vehicles.csv"))}
    missing = [i for i in ids if i not in sv]
    if missing or not ids:
        fail("%s: hand-computed aggregate" % label,
             "%d counted ids, missing in sumo/vehicles.csv: %s" % (len(ids), missing[:4]))
        return
    net = sum(num(sv[i]["net_wh"]) for i in ids)
    km = sum(num(sv[i]["distance_m"]) for i in ids) / 1000.0
    agg = net / km
    e = rel(t["wh_per_km"]["value"], agg)
    verdict("%s: traffic wh_per_km == sum net_wh / sum km over the %d counted vehicles "
            "(sumo/vehicles.csv) within 1e-6" % (label, len(ids)),
            [] if e <= 1e-6 else ["JSON %r, by hand %r (%.2g)" % (t["wh_per_km"]["value"],
                                                                  agg, e)],
            "%.4f Wh/km, rel %.2g" % (agg, e))

    # Per-vehicle Wh/km from net_wh and distance_m (3 decimals each: ~5e-6
    # relative at worst for a 1 km trip).
    w = sorted(1000.0 * num(sv[i]["net_wh"]) / num(sv[i]["distance_m"]) for i in ids)
    bad, det = [], []
    for p, k in ((0.10, "p10"), (0.50, "p50"), (0.90, "p90")):
        mine = quantile7(w, p)
        e = rel(t["wh_per_km"][k], mine)
        det.append("%s %.3f" % (k, mine))
        if not e <= 1e-5:
            bad.append("%s: JSON %r, by hand %r" % (k, t["wh_per_km"][k], mine))
    verdict("%s: traffic wh_per_km p10/p50/p90 == type-7 quantiles of the per-vehicle "
            "net_wh/km within 1e-5" % label, bad, ", ".join(det))

    # The new vehicles.csv columns agree with vehicles-counted.csv.
    keys = ("mean_speed_mps", "max_speed_mps", "idle_share", "stops_per_km",
            "pke_mps2", "rpa_mps2")
    vc = {r["id"]: r for r in rows(os.path.join(outdir, "vehicles-counted.csv"))}
    bad = []
    for i in ids:
        for k in keys:
            a, b = num(sv[i][k]), num(vc[i][k])
            if not abs(a - b) <= 1e-4 + 1e-5 * abs(b):
                bad.append("%s %s: vehicles.csv %s, vehicles-counted.csv %s"
                           % (i, k, sv[i][k], vc[i][k]))
        if sv[i].get("teleports") != "0":
            bad.append("%s counted with teleports=%r" % (i, sv[i].get("teleports")))
    verdict("%s: sumo/vehicles.csv's driving-pattern columns match vehicles-counted.csv "
            "for the counted vehicles, none of them teleported" % label, bad)

# 4. exported cycles re-run offline ---------------------------------------------

SAFE = re.compile(r"^[A-Za-z0-9_-][A-Za-z0-9._-]*$")

def cycle_file(cdir, vid):
    if SAFE.match(vid):
        return os.path.join(cdir, vid + ".csv")
    # couple.c: other bytes become '_', plus a hash of the id
    g = glob.glob(os.path.join(cdir, glob.escape(re.sub(r"[^A-Za-z0-9._-]", "_", vid))
                               + "-????????.csv"))
    return g[0] if len(g) == 1 else None

def same_traffic(a_json, b_json):
    """Two compare runs of the same traffic: every traffic figure equal."""
    a, b = load_json(a_json)["traffic"], load_json(b_json)["traffic"]
    keys = ("counted", "wh_per_km", "regen_share", "range_km", "pke_mps2",
            "idle_share", "trip_ends", "representative_id")
    bad = ["%s: %r against %r" % (k, a[k], b[k]) for k in keys if a[k] != b[k]]
    verdict("rest-to-rest copy gives the shipped grid's traffic", bad,
            "%.1f Wh/km, %d counted" % (a["wh_per_km"]["value"], a["counted"]))


def trip_ends(label, outdir, jsonpath, mass_kg, want_start, want_end):
    """The trip-end figures from the exported cycles (first and last speed of
    each counted vehicle) and sumo/vehicles.csv's net_wh, by hand; want_*:
    "none" (no trip starts/ends above the threshold), "all", or "any"."""
    d = load_json(jsonpath)["traffic"]
    te = d["trip_ends"]
    v_mov = te["moving_above_mps"]
    sv = {r["id"]: r for r in rows(os.path.join(outdir, "sumo", "vehicles.csv"))}
    ids = [r["id"] for r in counted_rows(outdir)]
    n_s = n_e = 0
    ke_s = ke_e = net = 0.0
    bad = []
    for i in ids:
        path = cycle_file(os.path.join(outdir, "cycles"), i)
        sp = [num(r["speed_mps"]) for r in rows(path)]
        for k, v in (("speed_first_mps", sp[0]), ("speed_last_mps", sp[-1])):
            if not abs(num(sv[i][k]) - v) <= 1e-4:
                bad.append("%s: vehicles.csv %s %s, cycle %r" % (i, k, sv[i][k], v))
        n_s += sp[0] > v_mov
        n_e += sp[-1] > v_mov
        ke_s += 0.5 * float(mass_kg) * sp[0] ** 2 / 3600.0
        ke_e += 0.5 * float(mass_kg) * sp[-1] ** 2 / 3600.0
        net += num(sv[i]["net_wh"])
    if (te["start_moving"], te["end_moving"]) != (n_s, n_e):
        bad.append("JSON %d start / %d end moving, by hand %d / %d"
                   % (te["start_moving"], te["end_moving"], n_s, n_e))
    for k, mine in (("start_kinetic_share", ke_s / net), ("end_kinetic_share", ke_e / net)):
        # the cycles' speeds have 6 decimals, net_wh 3
        if not abs(te[k] - mine) <= 1e-6 + 1e-4 * mine:
            bad.append("%s: JSON %r, by hand %r" % (k, te[k], mine))
    for k, n, want in (("start", n_s, want_start), ("end", n_e, want_end)):
        if (want == "none" and n != 0) or (want == "all" and n != len(ids)) or \
           (want == "any" and n == 0):
            bad.append("%d of %d trips %s moving, want %s" % (n, len(ids), k, want))
    verdict("%s: trip_ends (moving at the first/last sample, kinetic energy share of "
            "the net energy) == by hand from cycles/ and sumo/vehicles.csv, whose "
            "speed_first_mps/speed_last_mps are the cycles' first and last speeds" % label, bad,
            "%d/%d of %d moving, kinetic %.2f %% in, %.2f %% out"
            % (n_s, n_e, len(ids), 100 * ke_s / net, 100 * ke_e / net))

def offline_wh(vehfile, path):
    p = subprocess.run([AEVSIM, "cycle", "--vehicle", vehfile, "--cycle", path,
                        "--driver", "exact", "--dt", "1", "--json"],
                       capture_output=True, text=True)
    try:
        d = json.loads(p.stdout)
    except ValueError:
        d = None
    if p.returncode != 0 or d is None:
        return None, "exit %d: %s" % (p.returncode, p.stderr.strip()[:200])
    return 1000.0 * (d["energy_out_kwh"] - d["regen_in_kwh"]), None

def offline(label, sumodir, cdir, vehfile, min_n, which, need_grade):
    """which: a vehicles-counted.csv (its counted ids) or 'all'."""
    min_n = int(min_n)
    sv = {r["id"]: r for r in rows(os.path.join(sumodir, "vehicles.csv"))}
    ids = ([r["id"] for r in rows(which) if r["counted"] == "1"] if which != "all"
           else list(sv))
    bad, errs = [], []
    worst = (0.0, "-")
    n = graded = 0
    for vid in ids:
        path = cycle_file(cdir, vid)
        if not path or not os.path.isfile(path):
            errs.append("%s: no cycle file" % vid)
            continue
        with open(path, newline="") as f:
            cyc = list(csv.DictReader(f))
        if list(cyc[0].keys()) != ["time_s", "speed_mps", "grade"]:
            errs.append("%s: header %s" % (vid, list(cyc[0].keys())))
            continue
        if any(float(r["grade"]) != 0.0 for r in cyc):
            graded += 1
        off, why = offline_wh(vehfile, path)
        if why:
            errs.append("%s: %s" % (vid, why))
            continue
        n += 1
        cpl = num(sv[vid]["net_wh"])
        e = abs(off - cpl) / max(abs(cpl), 1e-3)
        if e > worst[0]:
            worst = (e, vid)
        if not e <= 0.005:
            bad.append("%s coupled %.3f Wh, offline %.3f Wh (%.3f %%)"
                       % (vid, cpl, off, 100 * e))
    if errs:
        fail("%s: exported cycles run offline" % label, "; ".join(errs[:3]))
    if n < min_n:
        fail("%s: offline vs coupled" % label, "only %d vehicles run, want >= %d"
             % (n, min_n))
        return
    if need_grade == "1":
        verdict("%s: the exported cycles carry the grade (non-zero in %d of %d)"
                % (label, graded, n), [] if graded >= min_n else
                ["only %d cycles with a non-zero grade" % graded])
    verdict("%s: cycles/<id>.csv re-run offline (--driver exact --dt 1) gives the "
            "coupled net_wh within 0.5 %% for %d vehicles" % (label, n), bad,
            "worst %.2g %% %s" % (100 * worst[0], worst[1]))

# 5. the representative ---------------------------------------------------------

def representative(outdir, jsonpath, vehfile):
    t = load_json(jsonpath)["traffic"]
    rep = t["representative_id"]
    vc = {r["id"]: r for r in counted_rows(outdir)}
    sv = {r["id"]: r for r in rows(os.path.join(outdir, "sumo", "vehicles.csv"))}
    if rep not in vc:
        fail("representative is a counted vehicle", "representative_id %r" % rep)
        return
    p50 = t["wh_per_km"]["p50"]
    w = {i: 1000.0 * num(sv[i]["net_wh"]) / num(sv[i]["distance_m"]) for i in vc}
    best = min(vc, key=lambda i: abs(w[i] - p50))
    # An even count puts p50 between two vehicles, equally close: a tie within
    # the CSV's rounding is either of them.
    d_rep, d_best = abs(w[rep] - p50), abs(w[best] - p50)
    verdict("representative %s: its Wh/km is the counted one closest to p50 %.3f"
            % (rep, p50), [] if d_rep <= d_best + 1e-3 else
            ["%s %.4f Wh/km (%.4f off), but %s %.4f (%.4f off)" % (rep, w[rep], d_rep,
                                                                 best, w[best], d_best)],
            "%.3f Wh/km, %.4f off" % (w[rep], d_rep))
    with open(os.path.join(outdir, "representative-cycle.csv"), "rb") as f:
        a = f.read()
    path = cycle_file(os.path.join(outdir, "cycles"), rep)
    b = open(path, "rb").read() if path and os.path.isfile(path) else None
    verdict("representative-cycle.csv is cycles/%s.csv byte for byte" % rep,
            [] if a == b else ["differs (%d vs %s bytes)" % (len(a), b and len(b))])
    off, why = offline_wh(vehfile, os.path.join(outdir, "representative-cycle.csv"))
    cpl = num(sv[rep]["net_wh"])
    if why:
        fail("representative-cycle.csv offline", why)
        return
    e = abs(off - cpl) / abs(cpl)
    verdict("representative-cycle.csv re-run offline gives %s's coupled net_wh within "
            "0.5 %%" % rep, [] if e <= 0.005 else
            ["coupled %.3f Wh, offline %.3f Wh" % (cpl, off)],
            "%.3f vs %.3f Wh, %.2g %%" % (cpl, off, 100 * e))

if __name__ == "__main__":
    globals()[sys.argv[1]](*sys.argv[2:])
PYEOF

# ---- 1-5. a full run on the grid ---------------------------------------------

D=$TMP/grid
if compare_run "grid: full aevsim compare" "$D" --vehicle "$VEH" -c "$GRID"; then
  pycheck "grid files" files "$D"
  pycheck "grid json" json_figures "grid" "$D" "$D.json" 1
  pycheck "grid by hand" by_hand "grid" "$D" "$D.json"
  pycheck "grid offline" offline "grid" "$D/sumo" "$D/cycles" "$VEH" 10 "$D/vehicles-counted.csv" 0
  pycheck "grid representative" representative "$D" "$D.json" "$VEH"
  # The town's trips start and end at rest (nets/grid/build.sh); the last
  # sample before arrival may still be braking. Paper car: 1549 kg, no
  # rotating share.
  pycheck "grid trip ends" trip_ends "grid" "$D" "$D.json" 1549 none any
  if grep -qF "counted trips start above" "$D.err"; then
    fail "grid: no trip-start warning" "$(excerpt "$D.err")"
  else
    ok "grid: no trip-start warning for trips that start at rest"
  fi
  if grep -qE "warning: (cycle '|the last|'udds' is a built-in|the vehicle drove)" "$D.err"; then
    fail "grid: no cycle warning for udds and hwfet" "$(excerpt "$D.err")"
  else
    ok "grid: no cycle warning for udds and hwfet with the paper car"
  fi
fi

# The same town with its vehicles inserted at speed and leaving the net
# moving (the recipe before 2026-12-21): both ends are warned about.
mkdir -p "$TMP/grid-at-speed"
cp "$SRC"/scenarios/grid/grid.sumocfg "$SRC"/scenarios/grid/grid.vtypes.add.xml "$TMP/grid-at-speed/"
sed -i "s|../../nets|$SRC/nets|" "$TMP/grid-at-speed/grid.sumocfg"
sed 's/departSpeed="0.00" arrivalSpeed="0.00"/departSpeed="max"/' \
  "$SRC/scenarios/grid/grid.rou.xml" >"$TMP/grid-at-speed/grid.rou.xml"
DS=$TMP/grid-speed
if compare_run "grid inserted at speed" "$DS" --vehicle "$VEH" -c "$TMP/grid-at-speed/grid.sumocfg" --no-plots; then
  pycheck "grid at speed trip ends" trip_ends "grid at speed" "$DS" "$DS.json" 1549 any all
  if grep -qF 'counted trips start above 5 m/s (SUMO inserted them moving, e.g. departSpeed="max")' "$DS.err" &&
    grep -qF 'counted trips end above 5 m/s (they left the net moving; arrivalSpeed="0" stops them)' "$DS.err" &&
    [ "$(grep -cF "scripts/rest-to-rest.py in aevsim's source writes a copy of the scenario whose trips start and end at rest" "$DS.err")" -eq 2 ]; then
    ok "grid inserted at speed: both trip-end warnings, each naming scripts/rest-to-rest.py"
  else
    fail "grid inserted at speed: warnings" "$(excerpt "$DS.err")"
  fi
fi

# scripts/rest-to-rest.py turns that copy back into the shipped town: its
# vehicles depart and arrive at rest (departSpeed="0" arrivalSpeed="0", as
# nets/grid/build.sh writes them), so compare's traffic figures must be the
# shipped grid's, and no trip-end warning is given. The source folder is not
# written to.
R2R=$SRC/scripts/rest-to-rest.py
before=$(cd "$TMP/grid-at-speed" && ls | sort | tr '\n' ' ')
if python3 "$R2R" "$TMP/grid-at-speed/grid.sumocfg" "$TMP/grid-rest" >"$TMP/r2r.out" 2>"$TMP/r2r.err" &&
  grep -qF "grid.rou.xml: 470 vehicles, trips and flows set to depart and arrive at rest" "$TMP/r2r.out" &&
  [ "$(cd "$TMP/grid-at-speed" && ls | sort | tr '\n' ' ')" = "$before" ]; then
  ok "rest-to-rest.py: 470 vehicles converted, the source folder unchanged"
  DR=$TMP/grid-rest-cmp
  if compare_run "grid converted to rest-to-rest" "$DR" --vehicle "$VEH" -c "$TMP/grid-rest/grid.sumocfg" --no-plots; then
    if grep -qF "counted trips start above" "$DR.err" || grep -qF "counted trips end above" "$DR.err"; then
      fail "rest-to-rest grid: no trip-end warning" "$(excerpt "$DR.err")"
    else
      ok "rest-to-rest grid: no trip-end warning"
    fi
    [ -f "$D.json" ] && pycheck "rest-to-rest grid = shipped grid" same_traffic "$D.json" "$DR.json"
  fi
else
  fail "rest-to-rest.py on the at-speed grid" "exit $?; $(cat "$TMP/r2r.err") $(head -3 "$TMP/r2r.out")"
fi
# Its errors: the scenario's own folder as OUTDIR, a missing file, a file
# that is not XML, no arguments.
r2r_expect() { # NAME STATUS TEXT -- ARGS
  local name=$1 want=$2 text=$3
  shift 4
  python3 "$R2R" "$@" >"$TMP/r2r.out" 2>"$TMP/r2r.err"
  local got=$?
  if [ "$got" -eq "$want" ] && grep -qF -- "$text" "$TMP/r2r.err"; then
    ok "rest-to-rest.py $name: exit $want, says '$text'"
  else
    fail "rest-to-rest.py $name" "exit $got (want $want); stderr: $(cat "$TMP/r2r.err")"
  fi
}
r2r_expect "into its own folder" 1 "OUTDIR is the scenario's own folder" -- \
  "$TMP/grid-at-speed/grid.sumocfg" "$TMP/grid-at-speed"
r2r_expect "missing sumocfg" 1 "$TMP/nosuch.sumocfg: no such file" -- "$TMP/nosuch.sumocfg" "$TMP/r2r-x"
printf '<configuration><input>\n<net-file value="x"\n' >"$TMP/broken.sumocfg"
r2r_expect "not XML" 1 "$TMP/broken.sumocfg:2: not well-formed XML (unclosed token at column 0)" -- "$TMP/broken.sumocfg" "$TMP/r2r-y"
r2r_expect "no arguments" 2 "usage: scripts/rest-to-rest.py SUMOCFG OUTDIR" --

# The grid's longest trip is ~1.99 km: at 2 km every trip is short and
# nothing is counted (a warning, exit 0); 1.5 km counts some of them, so that
# "every counted trip is >= the minimum" is checked on a non-empty set too.
D2=$TMP/grid-2km
if compare_run "grid --min-trip-km 2" "$D2" --vehicle "$VEH" -c "$GRID" --min-trip-km 2 --no-plots; then
  if grep -qF "no SUMO vehicle was counted" "$D2.err"; then
    ok "grid --min-trip-km 2: warns that no vehicle was counted"
  else
    fail "grid --min-trip-km 2: warning" "stderr: $(excerpt "$D2.err")"
  fi
  pycheck "grid 2 km json" json_figures "grid --min-trip-km 2" "$D2" "$D2.json" 2 none
  [ -f "$D.json" ] && pycheck "short trips grow" short_grows "$D.json" "$D2.json" "$D2"
fi
D15=$TMP/grid-1.5km
if compare_run "grid --min-trip-km 1.5" "$D15" --vehicle "$VEH" -c "$GRID" --min-trip-km 1.5 --no-plots; then
  pycheck "grid 1.5 km json" json_figures "grid --min-trip-km 1.5" "$D15" "$D15.json" 1.5
  [ -f "$D.json" ] && pycheck "short trips grow" short_grows "$D.json" "$D15.json" "$D15"
fi

# A trip of no distance (z0 arrives where it departs) is never counted, even
# with --min-trip-km 0: it has no Wh/km (before, its NaN reached the
# histogram and the run failed). --bootstrap 0 prints no interval, not NaN.
ZT=$SRC/tests/fixtures/zero-trip/zero-trip.sumocfg
DZ=$TMP/zero-trip
run compare --quiet --outdir "$DZ" --vehicle "$VEH" -c "$ZT" --min-trip-km 0 --cycles udds --bootstrap 0
if [ "$rc" -eq 0 ] && grep -q '^"z0",0,trip shorter than the minimum (or of no distance),0,' "$DZ/vehicles-counted.csv" &&
  grep -q '^"z1",1,counted,' "$DZ/vehicles-counted.csv" &&
  grep -q 'traffic/udds *[0-9.]* (vehicles p10-p90' "$OUT" &&
  ! grep -qiw 'nan' "$OUT" "$DZ/report.md" "$DZ/compare.csv"; then
  ok "a 0 m trip is not counted with --min-trip-km 0; --bootstrap 0 prints no NaN interval"
else
  fail "0 m trip / --bootstrap 0" "exit $rc: $(excerpt "$ERR") $(excerpt "$OUT")"
fi
# --set reaches the cycles' car too: its range run is aevsim range's with the
# same override (half the paper car's pack: about half its range).
run compare --quiet --json --outdir "$TMP/zero-trip-set" --vehicle "$VEH" -c "$ZT" --min-trip-km 0 \
  --cycles udds --no-plots --set battery.capacity_ah=108
cp "$OUT" "$TMP/zero-trip-set.json"
run range --vehicle "$VEH" --set battery.capacity_ah=108 --json
if python3 - "$TMP/zero-trip-set.json" "$OUT" <<'PYEOF'; then
import json, sys
c, r = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
ok = (c["sets"] == ["battery.capacity_ah=108"] and
      abs(c["range_regen_km"] - r["range_km"]) <= 1e-6 * r["range_km"] and
      150 < r["range_km"] < 200)
sys.exit(0 if ok else 1)
PYEOF
  ok "compare --set: the cycles' car has the override too (range = aevsim range's)"
else
  fail "compare --set reaches the cycles" "$(cat "$TMP/zero-trip-set.json" | head -c 300)"
fi
# --cycles may be repeated (each adds to the list), and a value that names an
# existing file is one cycle even with a comma in its path.
mkdir -p "$TMP/comma,dir"
python3 -c '
import sys
with open(sys.argv[1], "w") as f:
    f.write("time_s,speed_mps\n")
    for t in range(61):
        f.write("%d,%.3f\n" % (t, 10.0 * min(t, 60 - t) / 30.0))
' "$TMP/comma,dir/a,b.csv"
run compare --quiet --json --outdir "$TMP/zero-trip-comma" --vehicle "$VEH" -c "$ZT" --min-trip-km 0 \
  --no-plots --cycles udds --cycles "$TMP/comma,dir/a,b.csv" --cycles hwfet,us06
if [ "$rc" -eq 0 ] && python3 - "$OUT" "$TMP/comma,dir/a,b.csv" <<'PYEOF'; then
import json, sys
d = json.load(open(sys.argv[1]))
names = [c["name"] for c in d["cycles"]]
sys.exit(0 if names == ["udds", sys.argv[2], "hwfet", "us06"] else 1)
PYEOF
  ok "compare: --cycles repeated adds to the list; an existing file's path with commas is one cycle"
else
  fail "compare --cycles repeated / comma path" "exit $rc: $(excerpt "$ERR") $(head -c 300 "$OUT")"
fi
# The cycles' PI driver above its stability limit: a warning.
run compare --quiet --outdir "$TMP/zero-trip-dt" --vehicle "$VEH" -c "$ZT" --cycles udds --cycle-dt 0.5 --no-plots
if [ "$rc" -eq 0 ] && grep -q "warning: dt 0.5 s is above the PI driver's stability limit" "$ERR"; then
  ok "--cycle-dt 0.5: warns that the PI driver is past its stability limit"
else
  fail "--cycle-dt 0.5 warning" "exit $rc: $(excerpt "$ERR")"
fi

# A second run into an outdir that holds a first run's outputs leaves none of
# them behind: a run that counts nobody has no representative cycle, no
# histogram, and only its own exported cycles.
if [ -f "$D/representative-cycle.csv" ]; then
  DR=$TMP/grid-reused
  rm -rf "$DR" && cp -r "$D" "$DR"
  printf 'keep me\n' >"$DR/cycles/notes.csv"
  run compare --quiet --outdir "$DR" --vehicle "$VEH" -c "$GRID" --end 5 --no-plots
  left=""
  for f in representative-cycle.csv plots/3-soc-time.png plots/4-wh-per-km-histogram.svg; do
    [ -e "$DR/$f" ] && left="$left $f"
  done
  n_old=$(ls "$D/cycles" | wc -l)
  n_new=$(ls "$DR/cycles" | grep -vc '^notes.csv$')
  if [ "$rc" -eq 0 ] && [ -z "$left" ] && [ "$n_new" -lt 10 ] && [ "$n_old" -gt 100 ] &&
    [ -f "$DR/cycles/notes.csv" ] && [ -f "$DR/report.md" ]; then
    ok "a run into a used outdir removes the old run's outputs ($n_old exported cycles -> $n_new), keeps other files"
  else
    fail "reused outdir" "exit $rc, left:$left, cycles $n_old -> $n_new: $(excerpt "$ERR")"
  fi
fi

# A battery too small for one cycle (the paper car with a 0.3 Ah pack on the
# straight road): the cycle run reaches the SoC floor and says that its
# figures are not the cycle's; in traffic, a car stranded at the floor is
# excluded as stranded, also when SUMO keeps it on the road to the end (it
# never arrives), and the excluded counts add up.
DT=$TMP/tiny
if compare_run "tiny battery" "$DT" --vehicle "$VEH" -c "$SRC/scenarios/straight/straight.sumocfg" \
  --set battery.capacity_ah=0.3 --cycles udds --end 400 --no-plots --bootstrap 0; then
  if grep -q "warning: the udds run reached the SoC floor" "$DT.err" && python3 - "$DT" <<'PY'; then
import csv, json, sys
d = sys.argv[1]
js = json.load(open(d + ".json"))
veh = {r["id"]: r for r in csv.DictReader(open(d + "/sumo/vehicles.csv"))}
why = {r["id"]: r["reason"] for r in csv.DictReader(open(d + "/vehicles-counted.csv"))}
stranded = {i for i, r in veh.items() if r["stranded"] == "1"}
assert stranded, "no stranded car"
assert any(veh[i]["arrival_s"] == "" for i in stranded), "every stranded car arrived"
bad = {i: why[i] for i in stranded if why[i] != "stranded at the SoC floor"}
assert not bad, bad
ex = js["traffic"]["excluded"]
assert ex["stranded"] == len(stranded), (ex, len(stranded))
assert js["traffic"]["counted"] + sum(ex.values()) == len(veh), (js["traffic"], len(veh))
PY
    ok "tiny battery: the cycle run warns that it reached the SoC floor; stranded cars (also those never arriving) are excluded as stranded"
  else
    fail "tiny battery compare" "$(excerpt "$DT.err")"
  fi
fi

# A CSV cycle in mph numbers under a plain 'speed' header: read as m/s it
# peaks at 216 km/h, and compare says so, as aevsim cycle does; the
# built-in UDDS beside it is not named.
python3 -c "
import sys
open(sys.argv[1], 'w').write('time_s,speed\n' + ''.join('%d,%g\n' % (t, min(t, 30, 120 - t) * 2.0) for t in range(121)))
" "$TMP/run-mph.csv"
DT=$TMP/fastcyc
if compare_run "fast CSV cycle" "$DT" --vehicle "$VEH" -c "$SRC/scenarios/straight/straight.sumocfg" \
  --cycles "udds,$TMP/run-mph.csv" --end 200 --no-plots --bootstrap 0; then
  if grep -qF "reaches 216 km/h (60.0 m/s), faster than road cycles go" "$DT.err" &&
    ! grep -q "cycle 'udds' reaches" "$DT.err"; then
    ok "fast CSV cycle: compare warns that it is faster than road cycles go, not about UDDS"
  else
    fail "fast CSV cycle compare" "$(excerpt "$DT.err")"
  fi
fi

# The other warnings aevsim cycle gives about a cycle come in compare too
# (the same code, cli_warn_cycle), each naming the cycle whole however long
# its path: run in a folder with a file named udds, the built-in is used and
# said so; a CSV that starts at 25 m/s is not from rest to rest; one whose
# last 0.05 s is shorter than --cycle-dt loses it. The CSVs' folder makes
# their paths over 200 bytes (compare once cut a name at 63), and the path
# is whole in the text, compare.csv, --json and the report. UDDS gets none
# of the CSV warnings.
LONGDIR=$TMP/$(printf 'a%.0s' $(seq 1 100))/$(printf 'b%.0s' $(seq 1 100))
mkdir -p "$LONGDIR" "$TMP/named"
python3 -c "
import sys
open(sys.argv[1], 'w').write('time_s,speed_mps\n' + ''.join('%d,%g\n' % (t, max(0, 25 - t)) for t in range(40)))
open(sys.argv[2], 'w').write('time_s,speed_mps\n' + ''.join('%g,%g\n' % (t, min(t, 10, 40 - t)) for t in list(range(40)) + [39.95]))
" "$LONGDIR/starts-moving.csv" "$LONGDIR/tail.csv"
cp "$LONGDIR/starts-moving.csv" "$TMP/named/udds"
DW=$TMP/cycle-warnings
(cd "$TMP/named" && ${RUN_PREFIX[@]+"${RUN_PREFIX[@]}"} "$AEVSIM" compare --quiet --outdir "$DW" --vehicle "$VEH" \
  -c "$SRC/scenarios/straight/straight.sumocfg" --cycles "udds,$LONGDIR/starts-moving.csv,$LONGDIR/tail.csv" \
  --end 200 --no-plots --bootstrap 0 >"$DW.txt" 2>"$DW.err")
rc=$?
if [ "$rc" -eq 0 ] &&
  grep -qF "warning: 'udds' is a built-in cycle name, and it is used, not the file of that name here: give ./udds for the file" "$DW.err" &&
  grep -qF "warning: cycle '$LONGDIR/starts-moving.csv' does not run from rest to rest (it starts at 25.00 m/s and ends at 0.00 m/s)" "$DW.err" &&
  grep -qF "warning: the last 0.05 s of cycle '$LONGDIR/tail.csv' (from 39.9 to 39.95 s) are shorter than --cycle-dt 0.1 and are not driven" "$DW.err" &&
  ! grep -qF "cycle 'udds'" "$DW.err" && ! grep -qF "tail.csv' does not run from rest" "$DW.err"; then
  ok "compare warns about a cycle as aevsim cycle does: a built-in name that is a file here, not rest to rest, a tail shorter than --cycle-dt"
else
  fail "compare: cycle warnings" "exit $rc: $(excerpt "$DW.err")"
fi
if [ "$rc" -eq 0 ] && grep -qE "^  $LONGDIR/starts-moving.csv +-?[0-9.]+ Wh/km" "$DW.txt" &&
  grep -qF "Wh/km traffic/$LONGDIR/tail.csv" "$DW.txt" &&
  grep -qF "<th>$LONGDIR/starts-moving.csv</th>" "$DW/report.html" &&
  grep -qF "| $LONGDIR/tail.csv |" "$DW/report.md"; then
  ok "compare: a ${#LONGDIR}+ byte cycle path is whole in the text output and both reports"
else
  fail "compare: long cycle path in text and reports" "exit $rc: $(excerpt "$DW.txt")"
fi
run compare --quiet --json --outdir "$DW-json" --vehicle "$VEH" -c "$SRC/scenarios/straight/straight.sumocfg" \
  --cycles "$LONGDIR/starts-moving.csv,udds" --end 200 --no-plots --bootstrap 0
if [ "$rc" -eq 0 ] && python3 - "$OUT" "$DW-json/compare.csv" "$LONGDIR/starts-moving.csv" <<'PY'; then
import csv, json, sys
j, path = json.load(open(sys.argv[1])), sys.argv[3]
assert [c["name"] for c in j["cycles"]] == [path, "udds"], [c["name"] for c in j["cycles"]]
src = [r["source"] for r in csv.DictReader(open(sys.argv[2]))]
assert src.count(path) == 11 and src.count("traffic/" + path) == 4, sorted(set(src))
PY
  ok "compare: a ${#LONGDIR}+ byte cycle path is whole in --json and compare.csv"
else
  fail "compare: long cycle path in --json and compare.csv" "exit $rc: $(excerpt "$ERR") $(excerpt "$OUT")"
fi

# A car that cannot follow the cycles (a wheel radius of 284 m, mm typed as
# m): compare warns for each, as aevsim cycle does, and the cycle's line
# shows '-' for the figures a car that drove nowhere has not (never "nan").
run compare --quiet --outdir "$TMP/cannot-follow" --vehicle "$VEH" -c "$SRC/scenarios/straight/straight.sumocfg" \
  --cycles hwfet --set body.wheel_radius_m=284 --end 100 --no-plots --bootstrap 0
if [ "$rc" -eq 0 ] &&
  grep -qF "warning: the vehicle drove 0.00 of the cycle's 16.51 km (0 %)" "$ERR" &&
  grep -qF "it cannot follow cycle 'hwfet'; check its values and their units" "$ERR" &&
  grep -qE "^  hwfet +- Wh/km, regen share - %, range - km, mean speed 0.0 km/h$" "$OUT" &&
  ! grep -qiw "nan" "$OUT"; then
  ok "compare: a car that drives under half a cycle is warned about"
else
  fail "compare: a car that cannot follow the cycle" "exit $rc: $(excerpt "$ERR")"
fi

# ---- 4. hilly through aevsim sumo --export-cycles ------------------------------

H=$TMP/hilly
run sumo --quiet --json -c "$HILLY" --vehicle "$VEH" --outdir "$H" --export-cycles "$H/cycles"
if [ "$rc" -ne 0 ]; then
  fail "hilly: aevsim sumo --export-cycles" "exit $rc; stderr: $(excerpt "$ERR")"
else
  ok "hilly: aevsim sumo --export-cycles exits 0"
  pycheck "hilly offline" offline "hilly" "$H" "$H/cycles" "$VEH" 10 all 1
fi

# A second export into the same folder leaves no cycle of the first behind:
# only this run's vehicles have one. Files of other names, and CSVs without
# the cycle header, stay.
HR=$TMP/hilly-reexport
if [ -d "$H/cycles" ]; then
  rm -rf "$HR" && mkdir -p "$HR" && cp -r "$H/cycles" "$HR/cycles"
  printf 'keep me\n' >"$HR/cycles/notes.csv"
  printf 'time_s,speed_mps,grade\n0,0,0\n' >"$HR/cycles/my cycle.csv"
  printf 'time_s,speed_mps,grade\n0,0,0\n' >"$HR/cycles/.hidden.csv"
  printf 'time_s,speed_mps,grade\n0,0,0\n' >"$HR/cycles/keep.txt"
  n_old=$(ls "$H/cycles" | wc -l)
  run sumo --quiet -c "$HILLY" --vehicle "$VEH" --outdir "$HR/out" --export-cycles "$HR/cycles" --end 200
  n_veh=$(($(wc -l <"$HR/out/vehicles.csv") - 1))
  n_new=$(ls -A "$HR/cycles" | grep -vxF -e notes.csv -e 'my cycle.csv' -e .hidden.csv -e keep.txt | wc -l)
  kept=$(ls -A "$HR/cycles" | grep -cxF -e notes.csv -e 'my cycle.csv' -e .hidden.csv -e keep.txt)
  if [ "$rc" -eq 0 ] && [ "$n_new" -eq "$n_veh" ] && [ "$n_veh" -lt "$n_old" ] && [ "$kept" -eq 4 ]; then
    ok "sumo --export-cycles into a used folder: the earlier run's $n_old cycles are removed, this run's $n_veh remain, other files kept"
  else
    fail "sumo --export-cycles into a used folder" "exit $rc, cycles $n_old -> $n_new for $n_veh vehicles, $kept of 4 other files kept: $(excerpt "$ERR")"
  fi
fi

# ---- 6. determinism ----------------------------------------------------------

D3=$TMP/grid-again
if [ -f "$D/compare.csv" ] && compare_run "grid again, same inputs" "$D3" --vehicle "$VEH" -c "$GRID"; then
  for f in compare.csv vehicles-counted.csv; do
    if cmp -s "$D/$f" "$D3/$f"; then
      ok "determinism: two runs write byte-identical $f"
    else
      fail "determinism: $f" "differs: $(cmp "$D/$f" "$D3/$f" 2>&1 | head -c 200)"
    fi
  done
fi

# ---- 7. errors ----------------------------------------------------------------

E=$TMP/e
mkdir -p "$E"
expect "no --vehicle: exit 2, names --vehicle" 2 "--vehicle" \
  -- compare --quiet -c "$GRID" --outdir "$E/novehicle"
expect "no --outdir: exit 2, names --outdir" 2 "--outdir" \
  -- compare --quiet --vehicle "$VEH" -c "$GRID"
if expect "--cycles udds,nosuch: exit 3, names 'nosuch'" 3 "nosuch" \
  -- compare --quiet --vehicle "$VEH" -c "$GRID" --outdir "$E/nosuch" --cycles udds,nosuch; then
  # load_cycle joins the CSV loader's reason and the built-in one with "; ":
  # neither may be lost.
  if grep -qF ": ; " "$ERR" || ! grep -qF "cannot open" "$ERR"; then
    fail "--cycles udds,nosuch: the message keeps why the file could not be read" \
      "$(excerpt "$ERR")"
  else
    ok "--cycles udds,nosuch: the message keeps why the file could not be read"
  fi
fi
printf 'time_s,speed_mps\n0,0\n1,abc\n2,1\n' >"$E/bad-cycle.csv"
expect "malformed cycle CSV: exit 3, names the file" 3 "$E/bad-cycle.csv" \
  -- compare --quiet --vehicle "$VEH" -c "$GRID" --outdir "$E/badcsv" --cycles "udds,$E/bad-cycle.csv"
expect "9 cycles: exit 2, 'at most 8'" 2 "at most 8" \
  -- compare --quiet --vehicle "$VEH" -c "$GRID" --outdir "$E/nine" \
  --cycles udds,hwfet,us06,nedc,wltc3b,udds,hwfet,us06,nedc
expect "--min-trip-km -1: exit 2, names the option" 2 "--min-trip-km" \
  -- compare --quiet --vehicle "$VEH" -c "$GRID" --outdir "$E/mintrip" --min-trip-km -1
expect "--soc-sample 99: exit 2, names the option" 2 "--soc-sample" \
  -- compare --quiet --vehicle "$VEH" -c "$GRID" --outdir "$E/socsample" --soc-sample 99
expect "invalid vehicle file (negative mass): exit 3, names file and attribute" 3 \
  "neg-mass-aev.xml" "mass_kg" \
  -- compare --quiet --vehicle "$NEGMASS" -c "$GRID" --outdir "$E/negmass"
run compare --quiet --vehicle "$VEH" -c "$E/missing.sumocfg" --outdir "$E/missing"
if [ "$rc" -ne 0 ] && grep -qF "$E/missing.sumocfg" "$ERR"; then
  ok "missing sumocfg: exit $rc (non-zero), names the file"
else
  fail "missing sumocfg: non-zero exit, names the file" "exit $rc; stderr: $(excerpt "$ERR")"
fi
printf 'time_s,speed_kmh\n0,0\n10,0\n' >"$E/standstill.csv"
expect "a cycle that drives no distance: exit 3, says so" 3 \
  "$E/standstill.csv: the cycle drives no distance" \
  -- compare --quiet --vehicle "$VEH" -c "$GRID" --outdir "$E/standstill" --cycles "udds,$E/standstill.csv"
if grep -qi "nan" "$OUT"; then
  fail "a cycle that drives no distance: no NaN printed" "$(excerpt "$OUT")"
else
  ok "a cycle that drives no distance: no NaN printed"
fi
# SUMO rejects the scenario after the cycles ran: what was computed (the
# cycles) is printed, marked INCOMPLETE, text and JSON; exit 1.
printf '<routes>\n<vType id="car" vClass="passenger"/>\n<route id="r" edges="flat"/>\n<vehicle id="x" type="car" route="r" depart="0"/>\n<vehicle id="broken" type="car" depart="30"><route edges="flat nosuch"/></vehicle>\n</routes>\n' >"$E/broken.rou.xml"
sed "s#../../nets/straight/straight.net.xml#$SRC/nets/straight/straight.net.xml#; s#\"straight.rou.xml\"#\"broken.rou.xml\"#" \
  "$SRC/scenarios/straight/straight.sumocfg" >"$E/broken.sumocfg"
if expect "SUMO rejects the scenario: exit 1, SUMO's message" 1 "nosuch" \
  -- compare --quiet --vehicle "$VEH" -c "$E/broken.sumocfg" --outdir "$E/broken" --cycles udds --no-plots; then
  if grep -qF "INCOMPLETE" "$OUT" && grep -qE "^  udds +177\.[0-9] Wh/km" "$OUT"; then
    ok "SUMO rejects the scenario: the cycle's figures printed, marked INCOMPLETE"
  else
    fail "SUMO rejects the scenario: the cycle's figures printed, marked INCOMPLETE" "$(excerpt "$OUT")"
  fi
fi
run compare --quiet --vehicle "$VEH" -c "$E/broken.sumocfg" --outdir "$E/broken" --cycles udds --no-plots --json
if [ "$rc" -eq 1 ] && python3 -c '
import json, sys
j = json.load(open(sys.argv[1]))
assert j["completed"] is False, j
assert [c["name"] for c in j["cycles"]] == ["udds"], j
assert 170 < j["cycles"][0]["wh_per_km"] < 185, j
assert j["sumo"]["steps"] == 0 and j["sumo"]["last_step_s"] is None, j
' "$OUT" 2>"$E/broken.py.err"; then
  ok "SUMO rejects the scenario, --json: completed false, the cycle's figures, no SUMO step"
else
  fail "SUMO rejects the scenario, --json" "exit $rc; $(excerpt "$E/broken.py.err") $(excerpt "$OUT")"
fi
# A failed run writes no report.
bad=""
for d in nosuch badcsv negmass missing standstill broken; do
  [ -e "$E/$d/report.md" ] || [ -e "$E/$d/compare.csv" ] && bad="$bad $d"
done
if [ -z "$bad" ]; then
  ok "failed runs write no report.md or compare.csv"
else
  fail "failed runs write no report" "written in:$bad"
fi

# ---- help ------------------------------------------------------------------------

run compare --help
if [ "$rc" -ne 0 ]; then
  fail "compare --help" "exit $rc"
else
  missing=""
  for o in cycles config vehicle equip-type equip-prob equip-ids seed backend gui connect \
    client-order trace-period end on-empty limp-kmh color-by-soc set sumo-arg quiet outdir \
    cycle-dt min-trip-km soc-sample bootstrap no-plots json help; do
    grep -qE -- "(^|[ ,])--$o( |$)" "$OUT" || missing="$missing --$o"
  done
  if [ -z "$missing" ]; then
    ok "compare --help lists every option (27)"
  else
    fail "compare --help lists every option" "missing:$missing"
  fi
fi
run sumo --help
if [ "$rc" -eq 0 ] && grep -qE -- "--export-cycles DIR" "$OUT" && grep -qE -- "--set KEY=VALUE" "$OUT"; then
  ok "sumo --help mentions --export-cycles DIR and --set KEY=VALUE"
else
  fail "sumo --help mentions --export-cycles" "exit $rc"
fi

echo "# runtime $(($(date +%s) - T0)) s"
finish
