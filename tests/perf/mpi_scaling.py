#!/usr/bin/env python3
"""Strong scaling of one run on several processes, measured, and a weak-scaling projection.

    tests/perf/mpi_scaling.py IBDEM WORKDIR [--quick]

Runs, on this machine, 1 and 2 ranks x 1 and 2 threads of
  2D: a 4000 x 4000 box with 1000 disks (D = 20 spacings, a 40 x 25 array) settling, and
  3D: a 200^3 duct (S1's case at 200 cells across and as deep),
each for 60 steps, and takes a step's time as rank 0 measured it: the steps alone, without the
set-up, the observers and the gathers of the blocks into rank 0's whole lattice (summary.json's
performance: timing.per_step_seconds of a coupled run, step_seconds of a fluid run).
Prints the table, the halo bytes and messages per step per rank (summary.json's performance),
and the projection to 64 and 1024 ranks (see project() below). --quick: 400^2 and 40^3 (a test
of the script, not figures).
"""
import json
import os
import subprocess
import sys


def disk_case(n, steps):
    """n x n nodes of a 4 cm box, 1000 disks of 20 spacings when n = 4000 (scaled with n)."""
    width = 4.0
    dx = width / n
    dt = (0.8 - 0.5) / 3.0 * dx * dx / 0.01  # tau 0.8, nu 0.01 cm^2/s
    pitch = width / 40
    d = min(20 * dx, pitch / 2)  # 20 spacings at 4000^2
    particles = []
    for j in range(25):
        for i in range(40):
            particles.append({"diameter": d, "density": 1.01,
                              "position": [pitch * (i + 0.5), 0.3 * width + pitch * j]})
    return {
        "name": "scaling_disks",
        "description": "Strong-scaling case of tests/perf/mpi_scaling.py: 1000 disks in a closed box.",
        "domain": {"width": width, "height": width, "cells_across_width": n},
        "fluid": {"density": 1.0, "kinematic_viscosity": 0.01, "tau": 0.8},
        "gravity": [0.0, -981.0],
        "ib": {"kernel": "peskin4", "iterations": 1, "walls": "renormalise"},
        "contact": {"delta_max_over_radius": 0.005, "restitution": 0.5, "friction": 0.3, "impact_velocity": 1.0},
        "particles": particles,
        "run": {"end_time": steps * dt, "output_interval": steps * dt},
    }


def duct_case(n, steps):
    dx = 1.0 / n
    dt = (0.8 - 0.5) / 3.0 * dx * dx / 0.1
    return {
        "name": "scaling_duct",
        "description": "Strong-scaling case of tests/perf/mpi_scaling.py: S1's duct, as deep as wide.",
        "domain": {"dimension": 3, "width": 1.0, "height": 1.0, "depth": 1.0, "cells_across_width": n,
                   "periodic": ["z"]},
        "fluid": {"density": 1.0, "kinematic_viscosity": 0.1, "tau": 0.8, "body_force": [0.0, 0.0, 0.1]},
        "run": {"end_time": steps * dt, "output_interval": steps * dt, "analysis": "duct_poiseuille"},
    }


def run(ibdem, case, out, ranks, threads):
    cmd = [ibdem, "run", case, "--out", out, "--quiet", "--threads", str(threads)]
    if ranks > 1:
        cmd = ["mpiexec", "--bind-to", "none", "-n", str(ranks)] + cmd
    env = dict(os.environ, OMP_WAIT_POLICY="passive" if ranks * threads > os.cpu_count() else "active")
    subprocess.run(cmd, check=True, env=env)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def step_seconds(s):
    """A step's time as the run measured it on rank 0, without set-up, observers and gathers:
    the coupled step's parts (lattice, immersed boundary, DEM), or a fluid run's step_seconds."""
    timing = s["performance"].get("timing")
    if timing:
        t = timing["per_step_seconds"]
        return t["lattice"] + t["ib"] + t["dem"]
    return s["performance"]["step_seconds"]


# The network of the projection: 100 Gb/s InfiniBand (EDR), 12.5 GB/s a link, 1.5 us a message.
BANDWIDTH = 12.5e9
LATENCY = 1.5e-6


def project(title, compute, ib, per_face_bytes, faces, ranks_list, replicated_ib):
    """One step of a weak-scaled run, every rank a block of the measured size with neighbours on
    all `faces` sides: the measured compute time of one such block (lattice; `ib`: the immersed
    boundary and DEM of its bodies, times the rank count while every rank steps every body), the
    halo (faces x the measured bytes of one face, at BANDWIDTH; a message a face every second step
    at LATENCY) and the step's broadcast of the root's verdict (log2 P latencies)."""
    import math
    print(f"{title}: projected step at weak scaling ({BANDWIDTH / 1e9:g} GB/s, {LATENCY * 1e6:g} us a message)")
    for p in ranks_list:
        halo = faces * per_face_bytes / BANDWIDTH + 0.5 * faces * LATENCY
        bcast = math.log2(p) * LATENCY
        bodies = ib * (p if replicated_ib else 1)
        total = compute + bodies + halo + bcast
        print(f"  {p} ranks: {total:.4f} s a step, halo {halo * 1e3:.2f} ms ({100 * halo / total:.1f} %), "
              f"broadcast {bcast * 1e6:.0f} us" + (f", bodies {bodies:.4f} s ({100 * bodies / total:.0f} %)" if ib else ""))


def main():
    ibdem, work = sys.argv[1], sys.argv[2]
    quick = "--quick" in sys.argv
    os.makedirs(work, exist_ok=True)
    results = {}
    cases = [("2D 4000^2, 1000 disks", disk_case, 400 if quick else 4000, (4, 12) if quick else (20, 60)),
             ("3D 200^3 duct", duct_case, 40 if quick else 200, (4, 12) if quick else (20, 60))]
    for title, make, n, (s1, s2) in cases:
        paths = [None]
        for steps in (s2,):
            p = os.path.join(work, f"{make.__name__}_{steps}.json")
            with open(p, "w") as f:
                json.dump(make(n, steps), f)
            paths.append(p)
        print(f"{title}: seconds a step ({s2} steps, rank 0's own measure), speed-up over 1 x 1")
        base = None
        for ranks, threads in ((1, 1), (1, 2), (2, 1), (2, 2)):
            b = run(ibdem, paths[1], os.path.join(work, "b"), ranks, threads)
            per_step = step_seconds(b)
            base = base or per_step
            perf = b["performance"]
            line = f"  {ranks} rank(s) x {threads} thread(s): {per_step:.4f} s, speed-up {base / per_step:.2f}"
            if ranks > 1:
                line += (f"; rank 0: halo {perf['halo_bytes_per_step'] / 1e3:.0f} kB and "
                         f"{perf['halo_messages_per_step']:.1f} messages a step, blocks {perf['decomposition']}")
            timing = perf.get("timing")
            if timing:
                t = timing["per_step_seconds"]
                line += f"; lattice {t['lattice']:.4f} s, IB {t['ib']:.4f} s, DEM {t['dem']:.4f} s (rank 0, last run)"
            print(line)
            results[(title, ranks, threads)] = (per_step, perf)
        one, two = results[(title, 1, 1)], results[(title, 2, 1)]
        faces_measured = 2 * two[1]["halo_messages_per_step"]
        per_face = two[1]["halo_bytes_per_step"] / faces_measured
        timing = one[1].get("timing")
        compute = timing["per_step_seconds"]["lattice"] if timing else one[0]
        ib = timing["per_step_seconds"]["ib"] + timing["per_step_seconds"]["dem"] if timing else 0.0
        faces = 4 if timing else 6
        for replicated in ((True, False) if timing else (False,)):
            name = title + (" (every rank steps every body, as now)" if replicated and timing else
                            " (bodies owned by the rank of their centre)" if timing else "")
            project(name, compute, ib, per_face, faces, (64, 1024), replicated)
    return 0


if __name__ == "__main__":
    sys.exit(main())
