#!/usr/bin/env python3
"""rest-to-rest.py - a copy of a SUMO scenario whose trips start and end at rest.

Usage: scripts/rest-to-rest.py SUMOCFG OUTDIR

A drive cycle runs from rest to rest. A SUMO trip need not: a vehicle inserted
with departSpeed="max" gets its launch for free, and one arriving with SUMO's
default arrivalSpeed="current" leaves the net without braking its last stop
(aevsim compare reports both as "trip ends"). This script writes OUTDIR/NAME
(NAME = the sumocfg's file name) and a copy of every route or additional file
of it that defines vehicles, trips or flows, with departSpeed="0" and
arrivalSpeed="0" on each of them. Everything else is the user's scenario as
it is: the net and the other input files are referenced where they are (by a
path relative to OUTDIR), and the other options are copied unchanged (an
output file named there is then written into OUTDIR). The source folder is
never written to, so a read-only scenario can be converted.

It prints, for each rewritten file, how many elements it changed. Exit 0 on
success, 1 on a missing or unreadable file or XML that does not parse, 2 on a
bad command line."""
import os
import sys
import xml.etree.ElementTree as ET

DEMAND = ("vehicle", "trip", "flow")
REST = (("departSpeed", "0"), ("arrivalSpeed", "0"))


class Failure(Exception):
    pass


def parse(path):
    try:
        return ET.parse(path)
    except FileNotFoundError:
        raise Failure("%s: no such file" % path)
    except PermissionError:
        raise Failure("%s: cannot be read" % path)
    except ET.ParseError as e:
        line, col = e.position
        why = str(e).split(": line ")[0]  # expat's reason, without its place
        raise Failure("%s:%d: not well-formed XML (%s at column %d)"
                      % (path, line, why, col))


def file_list(value, base):
    """A SUMO list of files (comma or space separated) as absolute paths."""
    names = [n for n in value.replace(",", " ").split() if n]
    return [n if os.path.isabs(n) else os.path.normpath(os.path.join(base, n))
            for n in names]


def to_rest(path):
    """The file's tree with every demand element at rest, and how many of
    them there were; None when the file defines none."""
    tree = parse(path)
    n = 0
    for el in tree.iter():
        if el.tag in DEMAND:
            for attr, value in REST:
                el.set(attr, value)
            n += 1
    return (tree, n) if n else None


def write(tree, path):
    try:
        tree.write(path, encoding="UTF-8", xml_declaration=True)
    except OSError as e:
        raise Failure("%s: cannot be written: %s" % (path, e.strerror))


def convert(cfg_path, outdir):
    cfg = parse(cfg_path)
    base = os.path.dirname(os.path.abspath(cfg_path))
    out_abs = os.path.abspath(outdir)
    if out_abs == base:
        raise Failure("%s: OUTDIR is the scenario's own folder; give another "
                      "one (the source files are never overwritten)" % outdir)
    os.makedirs(out_abs, exist_ok=True)
    inputs = [s for s in cfg.getroot() if s.tag == "input"]
    if not inputs:
        raise Failure("%s: no <input> section: not a SUMO configuration"
                      % cfg_path)
    used, changed = set(), 0
    for section in inputs:
        for opt in section:
            if not opt.tag.endswith(("-file", "-files")) or "value" not in opt.attrib:
                continue
            paths = []
            for src in file_list(opt.get("value"), base):
                rest = (to_rest(src)
                        if opt.tag in ("route-files", "additional-files") else None)
                if rest is None:
                    paths.append(os.path.relpath(src, out_abs))
                    continue
                name, k = os.path.basename(src), 1
                while name in used:  # two inputs of one name
                    k += 1
                    name = "%d-%s" % (k, os.path.basename(src))
                used.add(name)
                write(rest[0], os.path.join(out_abs, name))
                print("%s: %d vehicles, trips and flows set to depart and "
                      "arrive at rest -> %s" % (src, rest[1],
                                                os.path.join(outdir, name)))
                changed += rest[1]
                paths.append(name)
            opt.set("value", ",".join(paths))
    if changed == 0:
        raise Failure("%s: no vehicle, trip or flow in its route or additional "
                      "files: nothing to convert" % cfg_path)
    dest = os.path.join(out_abs, os.path.basename(cfg_path))
    write(cfg, dest)
    print("wrote %s" % os.path.join(outdir, os.path.basename(cfg_path)))


def main(argv):
    if len(argv) == 2 and argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0
    if len(argv) != 3:
        print("usage: scripts/rest-to-rest.py SUMOCFG OUTDIR (--help for more)",
              file=sys.stderr)
        return 2
    try:
        convert(argv[1], argv[2])
    except Failure as e:
        print("rest-to-rest.py: %s" % e, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
