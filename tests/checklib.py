"""tests/checklib.py - the verdict helpers of the Python checks inside the
shell tests (test_sumo.sh, test_compare.sh): each check prints "ok - NAME"
or "FAIL - NAME: WHY" lines, which tests/lib.sh's pycheck counts."""
import csv
import math


def ok(name):
    print("ok - " + name)

def fail(name, why):
    print("FAIL - %s: %s" % (name, why))

def verdict(name, bad, detail=""):
    """bad: list of problems; reports the first few."""
    if bad:
        fail(name, "%d problem(s): %s" % (len(bad), "; ".join(bad[:4])))
    else:
        ok(name + (" (%s)" % detail if detail else ""))

def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(s):
    return float(s) if s not in ("", None) else math.nan
