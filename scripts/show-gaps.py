#!/usr/bin/env python3
"""show-gaps.py - what SUMO 1.15's own battery device leaves out, measured
side by side with aevsim on the same road, cars and parameters.

Usage: scripts/show-gaps.py [--aevsim PATH] [--outdir DIR] [--check]

The scenario is scenarios/straight: five cars, each driving 2 km from rest,
flat0/flat1/flat2 on a flat road, hill0/hill1 up a 6 % climb and down again.
It is run four times:

  A  plain `sumo` on scenarios/straight/straight-batt.sumocfg: vType car with
     SUMO's battery device set to the paper car (1549 kg, Cd 0.42, 1.87 m2,
     75 kW maximumPower, 77.76 kWh, SoC 0.9);
  B  `aevsim sumo` on scenarios/straight/straight.sumocfg with
     vehicles/paper-aev.xml;
  C  as A, but with 150 Wh left in the battery (actualBatteryCapacity);
  D  as B, but with a pack that holds 150 Wh between the car's SoC 0.9 and
     its floor 0.1 (--set battery.capacity_ah=0.5208333: 150 / (0.8 x 360 V)).

It prints, per car: the time to reach 25 m/s, the largest battery power
drawn (SUMO: energyConsumed per 1 s step; aevsim: battery_power_w) and, for
aevsim, the largest motor output (torque x speed); then, with 150 Wh, when
the battery is empty, where the car is, and whether and when it arrived.

--check turns the figures into assertions (exit 1 if one fails), so that the
claims docs/gaps.md makes about SUMO 1.15 and about aevsim are tested:
SUMO alone draws more than maximumPower and reaches 25 m/s as fast uphill as
on the flat; with its battery empty every car still arrives when it does
with a full one; aevsim keeps the motor at or below 75 kW, is slower uphill,
and strands the cars whose battery reaches the floor.

Needs sumo on PATH (SUMO_HOME, default /usr/share/sumo) and a built aevsim (default: build/aevsim).
Writes into --outdir (default: a temporary folder, removed at the end)."""
import argparse
import csv
import os
import re
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CARS = ("flat0", "hill0", "flat1", "hill1", "flat2")
MAX_POWER_W = 75000.0  # the paper car's motor, and maximumPower in straight-batt
BUDGET_WH = 150.0


class Failure(Exception):
    pass


def run(cmd, cwd):
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True,
                       stdin=subprocess.DEVNULL)
    if p.returncode != 0:
        raise Failure("%s exited %d: %s" % (" ".join(cmd), p.returncode,
                                            p.stderr.strip()[-400:]))
    return p


def rewrite(src, dst, pattern, repl):
    with open(src, encoding="utf-8") as f:
        text = f.read()
    new, n = re.subn(pattern, repl, text)
    if n != 1:
        raise Failure("%s: expected one match of %r, found %d" % (src, pattern, n))
    with open(dst, "w", encoding="utf-8") as f:
        f.write(new)


def sumo_alone(work, name, routes):
    """Plain SUMO with its battery device: per car, its samples and arrival."""
    d = os.path.join(work, name)
    os.makedirs(d)
    cfg = os.path.join(d, "straight-batt.sumocfg")
    rewrite(os.path.join(HERE, "scenarios/straight/straight-batt.sumocfg"), cfg,
            r'"\.\./\.\./nets/', '"%s/nets/' % HERE)
    shutil.copy(routes, os.path.join(d, "straight-batt.rou.xml"))
    run(["sumo", "-c", cfg, "--battery-output", "battery.xml",
         "--tripinfo-output", "tripinfo.xml", "--no-step-log"], d)
    cars = {c: {"samples": [], "arrival_s": None} for c in CARS}
    for ts in ET.parse(os.path.join(d, "battery.xml")).getroot():
        t = float(ts.get("time"))
        for v in ts:
            cars[v.get("id")]["samples"].append({
                "t": t, "v": float(v.get("speed")),
                "p_w": float(v.get("energyConsumed")) * 3600.0,  # Wh in 1 s
                "left_wh": float(v.get("actualBatteryCapacity")),
                "pos": "%s %.0f m" % (v.get("lane"), float(v.get("posOnLane")))})
    for ti in ET.parse(os.path.join(d, "tripinfo.xml")).getroot():
        cars[ti.get("id")]["arrival_s"] = float(ti.get("arrival"))
    return cars


def aevsim_run(aevsim, work, name, sets=()):
    d = os.path.join(work, name)
    cmd = [aevsim, "sumo", "-c",
           os.path.join(HERE, "scenarios/straight/straight.sumocfg"),
           "--vehicle", os.path.join(HERE, "vehicles/paper-aev.xml"),
           "--outdir", d, "--quiet"]
    for kv in sets:
        cmd += ["--set", kv]
    run(cmd, HERE)
    cars = {c: {"samples": [], "arrival_s": None, "stranded": None} for c in CARS}
    with open(os.path.join(d, "soc-trace.csv"), newline="") as f:
        for r in csv.DictReader(f):
            cars[r["id"]]["samples"].append({
                "t": float(r["time_s"]), "v": float(r["speed_mps"]),
                "p_w": float(r["battery_power_w"]),
                "motor_w": float(r["motor_torque_nm"]) * float(r["motor_speed_radps"]),
                "soc": float(r["soc"])})
    with open(os.path.join(d, "vehicles.csv"), newline="") as f:
        for r in csv.DictReader(f):
            if r["completed"] == "1" and r["arrival_s"]:
                cars[r["id"]]["arrival_s"] = float(r["arrival_s"])
    with open(os.path.join(d, "strandings.csv"), newline="") as f:
        for r in csv.DictReader(f):
            if r["event"] == "stranded":
                cars[r["id"]]["stranded"] = "%.0f s, %s %.0f m" % (
                    float(r["time_s"]), r["edge"], float(r["pos_m"]))
    with open(os.path.join(d, "vehicles.csv"), newline="") as f:
        for r in csv.DictReader(f):
            cars[r["id"]]["teleports"] = int(r["teleports"])
    return cars


def first(samples, pred):
    for s in samples:
        if pred(s):
            return s
    return None


def fmt(x, unit, digits=1):
    return "-" if x is None else ("%.*f %s" % (digits, x, unit)).strip()


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--aevsim", default=os.path.join(HERE, "build", "aevsim"))
    ap.add_argument("--outdir")
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args(argv[1:])
    # SUMO validates its XML against the schemas under SUMO_HOME.
    os.environ.setdefault("SUMO_HOME", "/usr/share/sumo")
    if not os.access(a.aevsim, os.X_OK):
        print("show-gaps.py: %s: no aevsim there (build first, or --aevsim)"
              % a.aevsim, file=sys.stderr)
        return 2
    if shutil.which("sumo") is None:
        print("show-gaps.py: sumo is not on PATH", file=sys.stderr)
        return 2
    work = a.outdir or tempfile.mkdtemp(prefix="aev-gaps-")
    try:
        if a.outdir:
            if os.path.exists(work):
                shutil.rmtree(work)
            os.makedirs(work)
        return report(a, work)
    except Failure as e:
        print("show-gaps.py: %s" % e, file=sys.stderr)
        return 1
    finally:
        if not a.outdir:
            shutil.rmtree(work, ignore_errors=True)


def report(a, work):
    routes = os.path.join(HERE, "scenarios/straight/straight-batt.rou.xml")
    low_routes = os.path.join(work, "straight-batt-150wh.rou.xml")
    rewrite(routes, low_routes,
            r'(key="actualBatteryCapacity"\s+value=")[0-9.]+"',
            r'\g<1>%g"' % BUDGET_WH)
    # The paper car's window is SoC 0.9 to 0.1 of a 360 V pack.
    low_pack = "battery.capacity_ah=%.7f" % (BUDGET_WH / (0.8 * 360.0))

    A = sumo_alone(work, "A-sumo", routes)
    B = aevsim_run(a.aevsim, work, "B-aevsim")
    C = sumo_alone(work, "C-sumo-150wh", low_routes)
    D = aevsim_run(a.aevsim, work, "D-aevsim-150wh", [low_pack])

    bad, claims = [], [0]

    def claim(ok, what):
        claims[0] += 1
        if not ok:
            bad.append(what)

    print("Full battery: SUMO's battery device (A) and aevsim (B), the paper car\n")
    print("| car | time to 25 m/s, A | time to 25 m/s, B | max battery power, A | "
          "max battery power, B | max motor output, B | arrival, A | arrival, B |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for c in CARS:
        ta = first(A[c]["samples"], lambda s: s["v"] >= 25.0)
        tb = first(B[c]["samples"], lambda s: s["v"] >= 25.0)
        pa = max(s["p_w"] for s in A[c]["samples"])
        pb = max(s["p_w"] for s in B[c]["samples"])
        mb = max(s["motor_w"] for s in B[c]["samples"])
        print("| %s | %s | %s | %s | %s | %s | %s | %s |" % (
            c, fmt(ta and ta["t"] - A[c]["samples"][0]["t"], "s", 0),
            fmt(tb and tb["t"] - B[c]["samples"][0]["t"], "s", 0),
            fmt(pa / 1000, "kW"), fmt(pb / 1000, "kW"), fmt(mb / 1000, "kW"),
            fmt(A[c]["arrival_s"], "s", 0), fmt(B[c]["arrival_s"], "s", 0)))
        claim(pa > MAX_POWER_W * 1.2,
              "%s: SUMO alone drew %.1f kW, not above 1.2 x maximumPower" % (c, pa / 1e3))
        claim(mb <= MAX_POWER_W * (1 + 1e-6),
              "%s: aevsim's motor gave %.1f kW, above its 75 kW" % (c, mb / 1e3))
    ta = {c: first(A[c]["samples"], lambda s: s["v"] >= 25.0) for c in ("flat0", "hill0")}
    tb = {c: first(B[c]["samples"], lambda s: s["v"] >= 25.0) for c in ("flat0", "hill0")}
    claim(ta["flat0"] and ta["hill0"] and ta["hill0"]["t"] <= ta["flat0"]["t"] + 1.0,
          "SUMO alone: hill0 is not as fast to 25 m/s as flat0")
    claim(tb["flat0"] and tb["hill0"] and tb["hill0"]["t"] >= tb["flat0"]["t"] + 5.0,
          "aevsim: hill0 is not at least 5 s slower to 25 m/s than flat0")

    print("\nWith %g Wh in the battery: SUMO's battery device (C) and aevsim (D)\n"
          % BUDGET_WH)
    print("| car | C: empty at | C: energy used on the trip | C: arrival (full battery: A) "
          "| D: floor reached at | D: stranded at | D: arrival |")
    print("|---|---|---:|---|---|---|---|")
    for c in CARS:
        s = C[c]["samples"]
        empty = first(s, lambda x: x["left_wh"] <= 0.0)
        used = sum(x["p_w"] for x in s if x["p_w"] > 0) / 3600.0
        floor = first(D[c]["samples"], lambda x: x["soc"] <= 0.1 + 1e-9)
        arr_d = D[c]["arrival_s"]
        tele = D[c]["teleports"]
        print("| %s | %s | %s | %s (%s) | %s | %s | %s |" % (
            c, "%.0f s, %s" % (empty["t"], empty["pos"]) if empty else "not empty",
            fmt(used, "Wh", 0), fmt(C[c]["arrival_s"], "s", 0),
            fmt(A[c]["arrival_s"], "s", 0),
            fmt(floor and floor["t"], "s", 0), D[c]["stranded"] or "-",
            (fmt(arr_d, "s", 0) if arr_d is not None else "did not arrive")
            + (" (teleported by SUMO)" if tele else "")))
        claim(C[c]["arrival_s"] == A[c]["arrival_s"],
              "%s: with %g Wh SUMO alone arrives at %s, with a full battery at %s"
              % (c, BUDGET_WH, C[c]["arrival_s"], A[c]["arrival_s"]))
        claim(used > 2 * BUDGET_WH,
              "%s: SUMO alone used only %.0f Wh of its %g" % (c, used, BUDGET_WH))
    claim(any(s["left_wh"] <= 0.0 for c in CARS for s in C[c]["samples"]),
          "SUMO alone: no battery ran empty")
    claim(all(D[c]["stranded"] for c in ("flat0", "hill0")),
          "aevsim: flat0 and hill0 are not both stranded")
    claim(all(D[c]["arrival_s"] is None for c in ("flat0", "hill0")),
          "aevsim: a stranded car arrived")

    if a.check:
        for b in bad:
            print("FAIL - %s" % b)
        print("%s - show-gaps: %d claims checked, %d failed"
              % ("ok" if not bad else "FAIL", claims[0], len(bad)))
        return 1 if bad else 0
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
