#!/usr/bin/env python3
"""tests/test_docs_examples.py - the examples in the user's documents are
real output of this build.

Usage: test_docs_examples.py AEVSIM SOURCE_DIR WORK_DIR [DOC.md ...]

Every fenced code block of README.md, docs/reproduction.md and docs/gaps.md
(or the documents named) whose first line is a command, `$ build/aevsim ...`,
`$ aevsim ...` or `$ scripts/NAME.py ...`, is run in document order in one
scratch folder laid out like the source tree (vehicles/, scenarios/, nets/,
scripts/ and build/aevsim linked in, ../shared/validation/ holding the
training file from tests/fixtures/, so a clean clone needs nothing outside
itself). Its output is compared with the lines the document shows under the
command (stdout then stderr, or stderr then stdout: what a terminal
interleaves, a pipe does not keep):

- a block that shows the command's first line ("aevsim CMD: ...") is the
  whole output: every line, in order; a line "..." stands for any number of
  lines (so "..." at the end shows the head of the output);
- a block that starts elsewhere is an excerpt: its lines appear in the
  output in that order, others may come between ("..." lines say so and
  are skipped).

Two lines match when their words are equal and their numbers agree within
one unit of the last digit the document prints (173.2 matches 173.1 to
173.3; an integer must be equal). Wall-clock figures are not compared: the
"in X s (Y steps/s)" part of the sumo header. A trailing shell
comment ("   # ...") on a command line is not part of the command.

A command that exits non-zero fails its example. Each example prints
"ok - DOC:LINE: COMMAND" or "FAIL - ..." with the first line that differs;
the exit status is 1 if any failed."""
import os
import re
import shlex
import shutil
import subprocess
import sys

NUM = re.compile(r"[-+]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")
# Wall time and its rate: not a property of the model.
WALL = [re.compile(r"\) in [0-9.]+ s \([0-9.]+ steps/s\)")]


def split_tokens(line):
    """The line as alternating text and numbers: (texts, numbers)."""
    texts, nums, pos = [], [], 0
    for m in NUM.finditer(line):
        texts.append(line[pos:m.start()])
        nums.append(m.group(0))
        pos = m.end()
    texts.append(line[pos:])
    return texts, nums


def unit_of_last_digit(s):
    mant = s.split("e")[0].split("E")[0]
    if "." in mant:
        return 10.0 ** -len(mant.split(".")[1])
    return 0.0  # an integer: exact


def mask(line):
    for w in WALL:
        line = w.sub(") in (wall time)", line)
    return line.rstrip()


def line_matches(shown, got):
    shown, got = mask(shown), mask(got)
    if shown == got:
        return True
    ts, ns = split_tokens(shown)
    tg, ng = split_tokens(got)
    # Alignment may differ when a number's width changes: compare the text
    # around the numbers with runs of spaces folded.
    fold = lambda t: re.sub(r" +", " ", t)
    if len(ns) != len(ng) or [fold(t) for t in ts] != [fold(t) for t in tg]:
        return False
    for a, b in zip(ns, ng):
        u = unit_of_last_digit(a)
        if abs(float(a) - float(b)) > u * 1.0000001 + 1e-12:
            return False
    return True


def match_whole(shown, got):
    """shown: lines with "..." wildcards, anchored at both ends.
    Returns None on a match, else (index in shown, why)."""
    # Dynamic programming over (i in shown, j in got).
    n, m = len(shown), len(got)
    reach = [[False] * (m + 1) for _ in range(n + 1)]
    reach[0][0] = True
    best = (0, 0)
    for i in range(n + 1):
        for j in range(m + 1):
            if not reach[i][j]:
                continue
            if i > best[0]:
                best = (i, j)
            if i == n:
                continue
            if shown[i].strip() == "...":
                reach[i + 1][j] = True
                if j < m:
                    reach[i][j + 1] = True
            elif j < m and line_matches(shown[i], got[j]):
                reach[i + 1][j + 1] = True
    if reach[n][m]:
        return None
    i, j = best
    if i < n:
        near = got[j] if j < m else "(end of output)"
        return i, "shown %r, got %r" % (shown[i], near)
    return n, "output goes on: %r" % (got[best[1]] if best[1] < m else "")


def match_excerpt(shown, got):
    j = 0
    for i, s in enumerate(shown):
        if s.strip() == "...":
            continue
        while j < len(got) and not line_matches(s, got[j]):
            j += 1
        if j == len(got):
            return i, "line not in the output (in order): %r" % s
        j += 1
    return None


def blocks(path):
    """(line number of the command, command, shown lines) per example."""
    out, fence, cur = [], False, None
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    for no, line in enumerate(lines, 1):
        if line.startswith("```"):
            if fence and cur:
                out.append(cur)
            fence, cur = not fence, None
            continue
        if not fence:
            continue
        m = re.match(r"^\$ ((?:build/)?aevsim\b.*|scripts/[\w-]+\.py\b.*)$", line)
        if m:
            if cur:
                out.append(cur)
            cmd = re.sub(r"\s{2,}#.*$", "", m.group(1)).strip()
            cur = (no, cmd, [])
        elif cur:
            cur[2].append(line)
    return out


def layout(src, work, aevsim):
    if os.path.exists(work):
        shutil.rmtree(work)
    wd = os.path.join(work, "tree")
    os.makedirs(os.path.join(wd, "build"))
    for d in ("vehicles", "scenarios", "nets", "scripts"):
        os.symlink(os.path.join(src, d), os.path.join(wd, d))
    os.symlink(os.path.abspath(aevsim), os.path.join(wd, "build", "aevsim"))
    val = os.path.join(work, "shared", "validation")
    os.makedirs(val)
    shutil.copy(os.path.join(src, "tests", "fixtures", "epa-2022-bev-train.csv"),
                os.path.join(val, "epa-2022-bev-train.csv"))
    return wd


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    aevsim, src, work = sys.argv[1:4]
    docs = sys.argv[4:] or ["README.md", "docs/reproduction.md", "docs/gaps.md"]
    wd = layout(os.path.abspath(src), os.path.abspath(work), aevsim)
    failed = examples = 0
    for doc in docs:
        for no, cmd, shown in blocks(os.path.join(src, doc)):
            examples += 1
            argv = shlex.split(cmd)
            if argv[0].startswith("scripts/"):
                argv = [sys.executable, os.path.join(wd, argv[0])] + argv[1:]
            else:
                argv[0] = os.path.join(wd, "build", "aevsim")
            p = subprocess.run(argv, cwd=wd, capture_output=True, text=True,
                               stdin=subprocess.DEVNULL)
            # The two streams' order in one pipe depends on buffering, not
            # on what a terminal shows: either order may be the shown one.
            outs = [(a + b).rstrip("\n").split("\n")
                    for a, b in ((p.stdout, p.stderr), (p.stderr, p.stdout))]
            while shown and not shown[-1].strip():
                shown = shown[:-1]
            whole = bool(shown) and shown[0].startswith("aevsim ")
            why = None
            if p.returncode != 0:
                why = (0, "exit %d: %s" % (p.returncode, p.stderr.strip()[:300]))
            else:
                match = match_whole if whole else match_excerpt
                why = match(shown, outs[0])
                if why is not None and match(shown, outs[1]) is None:
                    why = None
            name = "%s:%d: %s" % (doc, no, cmd)
            if why is None:
                print("ok - %s (%d lines%s)" % (name, len(shown),
                                               "" if whole else ", excerpt"))
            else:
                failed += 1
                print("FAIL - %s: line %d of the example: %s"
                      % (name, no + 1 + why[0], why[1]))
    if examples == 0:
        print("FAIL - no examples found in %s" % ", ".join(docs))
        return 1
    print("%d of %d examples match" % (examples - failed, examples))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
