#!/usr/bin/env python3
"""How precise a leave-one-make-out median is: resample the makes.

Usage: scripts/lomo-bootstrap.py DIR/validation.csv [DRAWS] [SEED]

Reads the validation.csv of `aevsim validate --cross-validate --outdir DIR`,
groups its clean rows by make (the first word, lower case, without trailing
digits or commas, as validate groups them), and draws as many makes as there
are, with replacement, DRAWS times (20000 by default, seed 1). Each draw brings
its rows with their leave-one-make-out errors (the refits are not repeated);
prints the 5th, 50th and 95th percentile of the UDDS and HWFET medians of
|error| over the draws, and the share of draws at most 4 %.
"""
import csv
import random
import statistics
import sys


def make_key(make):
    return make.split()[0].lower().rstrip("0123456789,")


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    draws = int(sys.argv[2]) if len(sys.argv) > 2 else 20000
    rng = random.Random(int(sys.argv[3]) if len(sys.argv) > 3 else 1)
    groups = {}
    with open(sys.argv[1], newline="") as f:
        for row in csv.DictReader(f):
            if row["data_error"] != "0":
                continue
            groups.setdefault(make_key(row["make"]), []).append(
                (abs(float(row["udds_cv_error_pct"])),
                 abs(float(row["hwfet_cv_error_pct"]))))
    makes = sorted(groups)
    medians = ([], [])
    for _ in range(draws):
        rows = [e for m in (rng.choice(makes) for _ in makes) for e in groups[m]]
        for k in (0, 1):
            medians[k].append(statistics.median(e[k] for e in rows))
    print(f"{len(makes)} makes, {sum(map(len, groups.values()))} clean rows, "
          f"{draws} draws")
    for k, name in enumerate(("UDDS", "HWFET")):
        m = sorted(medians[k])
        q = [m[int(p * (len(m) - 1))] for p in (0.05, 0.5, 0.95)]
        share = sum(x <= 4.0 for x in m) / len(m)
        print(f"{name:5s} median |error|: 5 % {q[0]:.2f}, 50 % {q[1]:.2f}, "
              f"95 % {q[2]:.2f}; at most 4 % in {100 * share:.0f} % of draws")


if __name__ == "__main__":
    main()
