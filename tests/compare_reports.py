#!/usr/bin/env python3
"""Compares two report directories of ibdem (a local verify or tune, and a collected plan).

    compare_reports.py DIR_A DIR_B

Both must hold the same files (hidden ones aside), each byte-identical except what measures the
machine rather than the results:

- JSON (results.json, tune.json, every run's summary.json): equal as documents once every
  "performance" object is removed, and in results.json meta.wall_seconds, meta.date and each
  benchmark's run_seconds and mean_mlups (sums of the runs' wall times and MLUPS);
- VALIDATION.md: the date and total wall time lines left out, the run time and MLUPS of each
  benchmark's line and the wall s and MLUPS columns of its lattice table blanked;
- TUNE.md: its Performance section left out;
- everything else (figures, time series, field files) byte for byte.

Prints one line per difference and exits 1 if there is any, 0 if none. It says only whether two
directories are the same; what moved between two results.json (verdicts, metrics, check values,
by how much) is `ibdem compare A/results.json B/results.json`, the one implementation of that.
"""
import json
import os
import re
import sys

WALL_KEYS = {"meta": ("wall_seconds", "date"), "benchmark": ("run_seconds", "mean_mlups")}


def files_under(root):
    out = set()
    for d, dirs, names in os.walk(root):
        dirs[:] = [x for x in dirs if not x.startswith(".")]
        for n in names:
            if not n.startswith("."):
                out.add(os.path.relpath(os.path.join(d, n), root))
    return out


def without_performance(doc):
    if isinstance(doc, dict):
        return {k: without_performance(v) for k, v in doc.items() if k != "performance"}
    if isinstance(doc, list):
        return [without_performance(v) for v in doc]
    return doc


def normal_json(path):
    with open(path) as f:
        doc = without_performance(json.load(f))
    if os.path.basename(path) == "results.json" and isinstance(doc, dict):
        for k in WALL_KEYS["meta"]:
            doc.get("meta", {}).pop(k, None)
        for b in doc.get("benchmarks", []):
            for k in WALL_KEYS["benchmark"]:
                b.pop(k, None)
    return doc


LATTICE_HEADER = "| run | nx × ny | dx | dt | tau | steps | wall s | MLUPS |"


def normal_validation(text):
    out, in_lattice = [], False
    for line in text.split("\n"):
        if line.startswith("| date |") or line.startswith("| total wall time |"):
            continue
        if "s of run time (sum over its runs)" in line:
            line = re.sub(r"[^ ]+ s of run time", "X s of run time", line)
            line = re.sub(r"mean [^ ]+ MLUPS", "mean X MLUPS", line)
        if line == LATTICE_HEADER:
            in_lattice = True
        elif in_lattice and line.startswith("| ") and not line.startswith("|---"):
            cells = line.split(" | ")
            line = " | ".join(cells[:-2] + ["X", "X |"])
        elif not line.startswith("|"):
            in_lattice = False
        out.append(line)
    return "\n".join(out)


def normal_tune(text):
    return text.split("\n## Performance\n")[0]


def same(a, b, rel):
    name = os.path.basename(rel)
    if name.endswith(".json") and name != "tune_figures.json":
        return normal_json(a) == normal_json(b)
    with open(a, "rb") as f:
        da = f.read()
    with open(b, "rb") as f:
        db = f.read()
    if name == "VALIDATION.md":
        return normal_validation(da.decode()) == normal_validation(db.decode())
    if name == "TUNE.md":
        return normal_tune(da.decode()) == normal_tune(db.decode())
    return da == db


def main():
    if len(sys.argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    a, b = sys.argv[1], sys.argv[2]
    fa, fb = files_under(a), files_under(b)
    problems = [f"only in {a}: {f}" for f in sorted(fa - fb)] + [f"only in {b}: {f}" for f in sorted(fb - fa)]
    for rel in sorted(fa & fb):
        if not same(os.path.join(a, rel), os.path.join(b, rel), rel):
            problems.append(f"differs: {rel}")
    for p in problems:
        print(p)
    print(f"compare_reports: {len(fa & fb)} file(s) compared, {len(problems)} difference(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
