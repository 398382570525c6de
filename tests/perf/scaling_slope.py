#!/usr/bin/env python3
"""Table and log-log slope of the IB + DEM time per coupled step against the marker count.

Reads the JSON output of `ibdem_perf --benchmark_filter=CoupledStep --benchmark_format=json`
(tests/perf/coupled_step_bench.cpp), with or without repetitions (the medians are used when
present), and prints per thread count one row per disk count and the least-squares slope of
log(ib_dem_ms) against log(markers), and the same for IB and DEM alone.
"""
import json
import math
import sys
from collections import defaultdict


def slope(xs, ys):
    lx = [math.log(x) for x in xs]
    ly = [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    sxx = sum((a - mx) ** 2 for a in lx)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sxx if sxx > 0 else float("nan")


def rows(doc):
    runs = [b for b in doc["benchmarks"] if b["name"].startswith("BM_CoupledStep")]
    medians = [b for b in runs if b.get("aggregate_name") == "median"]
    return medians if medians else [b for b in runs if b.get("run_type", "iteration") == "iteration"]


def main(path):
    with open(path) as f:
        doc = json.load(f)
    by_threads = defaultdict(list)
    for b in rows(doc):
        threads = int(b["name"].split("threads:")[1].split("/")[0])
        by_threads[threads].append(b)
    for threads, bs in sorted(by_threads.items()):
        bs.sort(key=lambda b: b["disks"])
        print(f"threads {threads}")
        print("| disks | markers | lattice | substeps | IB ms | DEM ms | IB+DEM ms | lattice ms | step ms | IB+DEM share |")
        print("|---|---|---|---|---|---|---|---|---|---|")
        for b in bs:
            side = int(round(math.sqrt(b["nodes"])))
            print(f"| {b['disks']:.0f} | {b['markers']:.0f} | {side} x {side} | {b['substeps']:.0f} | "
                  f"{b['ib_ms']:.3f} | {b['dem_ms']:.3f} | {b['ib_dem_ms']:.3f} | {b['lattice_ms']:.2f} | "
                  f"{b['real_time']:.2f} | {100 * b['ib_dem_share']:.1f} % |")
        if len(bs) > 1:
            m = [b["markers"] for b in bs]
            print(f"log-log slope against markers: IB+DEM {slope(m, [b['ib_dem_ms'] for b in bs]):.3f}, "
                  f"IB {slope(m, [b['ib_ms'] for b in bs]):.3f}, DEM {slope(m, [b['dem_ms'] for b in bs]):.3f}")
        print()


if __name__ == "__main__":
    main(sys.argv[1])
