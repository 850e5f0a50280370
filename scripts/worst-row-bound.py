#!/usr/bin/env python3
"""worst-row-bound.py - how far the worst rows of an EPA list lie outside
what the other makes' cars teach a model, measured without aevsim's model.

Usage: scripts/worst-row-bound.py VALIDATION_CSV EPA_CSV [--tol PCT]

VALIDATION_CSV is the validation.csv that `aevsim validate --outdir DIR`
writes; EPA_CSV is the list it read (for rated_hp, test weight, A/B/C and
drive). Only the clean rows (data_error 0) are used.

Part 0 prints the ratio below for every clean row. Part 1 takes, per row
and cycle, the measured AC wall energy over the
positive wheel work of the cycle (both per mile; the wheel work is the one
validate computes from the row's test weight and road load, column
*_wheel_pos_wh_per_mi). Every model of these inputs, ours and the
constant-efficiency baseline included, predicts a wall energy of this order
times the wheel work. For each make left out it prints the range of this
ratio over the other makes' rows and, for each of its rows, the ratio a
prediction within --tol % (default 12) would need. A row whose needed
ratio lies above the other makes' largest is one a model can reach only by
predicting a drive less efficient than any car it was fitted on.

Part 2 fits log(wall / wheel work) by least squares on the other makes'
rows, with increasing sets of the row's inputs (cycle; log test weight, log
rated power, AWD; road load per test weight), and prints the
leave-one-make-out medians and worst rows: what a purely statistical model,
free to use every input, reaches on the same split.

Pure Python 3 (no numpy), deterministic.
"""
import argparse
import csv
import math
import statistics
import sys

CYCLES = ("udds", "hwfet")


def make_key(make):
    """Makes grouped as validate groups them (make_key in src/app/validate.c):
    the first word up to a space, hyphen or ASCII punctuation, lower case,
    without trailing digits ("Polestar2 Dual Motor" -> "polestar")."""
    key = ""
    for ch in make.lstrip():
        if ord(ch) < 0x80 and not ch.isalnum():
            break
        key += ch.lower() if ord(ch) < 0x80 else ch
    return key.rstrip("0123456789")


def load(validation_csv, epa_csv):
    with open(epa_csv, newline="", encoding="utf-8", errors="replace") as f:
        epa = list(csv.DictReader(f))
    with open(validation_csv, newline="", encoding="utf-8") as f:
        val = list(csv.DictReader(f))
    rows = []
    for r in val:
        if r["data_error"] != "0" or r["input_error"] != "0":
            continue
        key = (r["model"], r["config"], r["test_id"])
        match = [e for e in epa
                 if (e["model"], e["config"], e["test_vehicle_id"]) == key]
        if len(match) != 1:
            sys.exit("worst-row-bound: line %s of %s (%s) is %s in %s" %
                     (r["line"], validation_csv, r["model"],
                      "not" if not match else "more than once", epa_csv))
        src = match[0]
        etw = float(src["etw_lb"])
        feats = {
            "etw": math.log(etw),
            "hp": math.log(float(src["rated_hp"])),
            "awd": 1.0 if "all" in src["drive"].lower() else 0.0,
            "a": float(src["target_a_lbf"]) / etw * 1e3,
            "b": float(src["target_b_lbf_per_mph"]) / etw * 1e3,
            "c": float(src["target_c_lbf_per_mph2"]) / etw * 1e4,
        }
        for cyc in CYCLES:
            rows.append({
                "make": make_key(r["make"]),
                "model": r["model"],
                "line": int(r["line"]),
                "cycle": cyc,
                "ratio": float(r[cyc + "_measured_wh_per_mi"]) /
                float(r[cyc + "_wheel_pos_wh_per_mi"]),
                "feats": feats,
            })
    return rows


def solve(x, y):
    """Least squares by the normal equations (a few columns, well scaled)."""
    n = len(x[0])
    m = [[sum(row[i] * row[j] for row in x) for j in range(n)] for i in range(n)]
    b = [sum(row[i] * yi for row, yi in zip(x, y)) for i in range(n)]
    for i in range(n):
        p = max(range(i, n), key=lambda k: abs(m[k][i]))
        m[i], m[p] = m[p], m[i]
        b[i], b[p] = b[p], b[i]
        for k in range(n):
            if k != i and m[i][i] != 0.0:
                f = m[k][i] / m[i][i]
                m[k] = [a - f * c for a, c in zip(m[k], m[i])]
                b[k] -= f * b[i]
    return [b[i] / m[i][i] if m[i][i] != 0.0 else 0.0 for i in range(n)]


def design(row, names):
    u = 1.0 if row["cycle"] == "udds" else 0.0
    return [1.0, u] + [row["feats"][k] for k in names]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("validation_csv")
    ap.add_argument("epa_csv")
    ap.add_argument("--tol", type=float, default=12.0,
                    help="the worst-row target in %% (default 12)")
    args = ap.parse_args()
    rows = load(args.validation_csv, args.epa_csv)
    if not rows:
        sys.exit("worst-row-bound: no clean rows in " + args.validation_csv)
    makes = sorted({r["make"] for r in rows})
    tol = args.tol / 100.0

    for cyc in CYCLES:
        print("clean rows, %s: %d, of %d makes" %
              (cyc.upper(), sum(1 for r in rows if r["cycle"] == cyc), len(makes)))
    print("Part 0: every clean row's wall energy / positive wheel work")
    for r in rows:
        if r["cycle"] == "udds":
            hw = [h["ratio"] for h in rows
                  if h["line"] == r["line"] and h["cycle"] == "hwfet"]
            print("  line %2d %-10s %-40s UDDS %.3f  HWFET %.3f" %
                  (r["line"], r["make"], r["model"][:40], r["ratio"], hw[0]))
    print("Part 1: wall energy / positive wheel work; rows a prediction within "
          "%.0f %% reaches only by exceeding every other make's ratio" % args.tol)
    for make in makes:
        for cyc in CYCLES:
            train = [r["ratio"] for r in rows if r["make"] != make and r["cycle"] == cyc]
            lo, hi = min(train), max(train)
            for r in rows:
                if r["make"] != make or r["cycle"] != cyc:
                    continue
                need_lo = r["ratio"] * (1.0 - tol)
                need_hi = r["ratio"] * (1.0 + tol)
                if need_lo > hi or need_hi < lo:
                    side = "above" if need_lo > hi else "below"
                    print("  %-8s %-5s line %2d %-34s ratio %.3f needs %s %.3f; "
                          "other makes %.3f-%.3f" %
                          (make, cyc.upper(), r["line"], r["model"][:34], r["ratio"],
                           "≥" if side == "above" else "≤",
                           need_lo if side == "above" else need_hi, lo, hi))

    print("Part 2: log(wall / wheel work) fitted by least squares, leaving one make out")
    sets = [
        ("cycle only", []),
        ("+ test weight, rated power, AWD", ["etw", "hp", "awd"]),
        ("+ A, B, C per test weight", ["etw", "hp", "awd", "a", "b", "c"]),
    ]
    for label, names in sets:
        errs = {c: [] for c in CYCLES}
        worst = []
        for make in makes:
            train = [r for r in rows if r["make"] != make]
            beta = solve([design(r, names) for r in train],
                         [math.log(r["ratio"]) for r in train])
            for r in rows:
                if r["make"] != make:
                    continue
                pred = math.exp(sum(a * b for a, b in zip(design(r, names), beta)))
                e = 100.0 * (pred - r["ratio"]) / r["ratio"]
                errs[r["cycle"]].append(abs(e))
                worst.append((abs(e), r["cycle"].upper(), r["line"], r["model"][:24]))
        worst.sort(reverse=True)
        print("  %-32s UDDS median %5.2f %%, HWFET median %5.2f %%, worst %5.1f %% "
              "(%s line %d, %s)" % (label, statistics.median(errs["udds"]),
                                    statistics.median(errs["hwfet"]), worst[0][0],
                                    worst[0][1], worst[0][2], worst[0][3]))


if __name__ == "__main__":
    main()
