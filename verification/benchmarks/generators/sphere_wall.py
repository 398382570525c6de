#!/usr/bin/env python3
# Writes verification/benchmarks/sphere_wall.json (S3): its runs and checks are regular over the
# gaps h/a and the two variants (with and without the lubrication correction), so they are
# generated rather than typed.
# Run from anywhere: python3 verification/benchmarks/generators/sphere_wall.py
import json
import os

here = os.path.dirname(os.path.abspath(__file__))
out = os.path.normpath(os.path.join(here, "..", "sphere_wall.json"))

A = 0.5  # sphere radius of verification/cases/sphere_wall.json (diameter 1)


def fmt(r):
    return f"{r:g}"


def label(r, lub):
    return f"h/a={fmt(r)} " + ("lubrication" if lub else "without lubrication")


def run(r, lub, coarse):
    s = {"particles.0.position": [2.0, 2.0, A * r] if coarse else [3.0, 3.0, A * r], "contact.lubrication": lub}
    if coarse:
        s.update({"domain.width": 4.0, "domain.height": 4.0, "domain.depth": 4.0, "domain.cells_across_width": 32,
                  "run.end_time": 5.0})
    elif r <= 1.25:
        s["run.end_time"] = 4.0  # the film's flow is steady to 1e-4 by t = 4; the wider gaps need longer
    elif r >= 3.0:
        # The far wall: at h/a = 3 the sphere is 2.5 diameters below the box's top wall z = 4, which adds
        # about 3 % to the drag of Brenner's single wall (measured: lambda +7.3 % in the 4-diameter box,
        # +4.5 % in one of 8); the taller box decays more slowly (its slowest mode as its depth squared).
        s.update({"domain.depth": 8.0, "run.end_time": 24.0})
    elif r >= 2.0:
        s["run.end_time"] = 8.0  # the wider gaps settle more slowly (at h/a = 3 the drag swung by 0.14 % over the last tenth to t = 6)
    return {"label": label(r, lub), "set": s}


# The plane: a disk at gaps of 0.25, 0.5 and 0.75 spacings of its 16 cells per diameter (below h_c),
# with and without the correction, and the same case at four times the resolution without it
# (verification/cases/disk_wall.json).
DISK_GAPS = [0.25, 0.5, 0.75]  # coarse spacings
DISK_CELLS = 16


def disk_h_over_a(g):
    return 1.0 + g / (DISK_CELLS / 2)


def disk_label(g, lub, fine=False):
    return f"disk h/a={disk_h_over_a(g):g} " + ("lubrication" if lub else "without lubrication") + (" 4x" if fine else "")


def disk_run(g, lub, fine=False):
    n = 4 * DISK_CELLS * (4 if fine else 1)  # cells across the channel's width of 4 diameters
    return {"label": disk_label(g, lub, fine), "case": "disk_wall.json",
            "set": {"particles.0.position": [2.0, 0.5 * disk_h_over_a(g)], "domain.cells_across_width": n,
                    "contact.lubrication": lub}}


disk_runs = [disk_run(g, lub, fine) for g in DISK_GAPS for (lub, fine) in ((False, True), (True, False), (False, False))]


# Acceptance: 16 cells per diameter, the gaps from two radii (h/a = 3) to a tenth (1.1).  The
# correction acts below h_c = 1 spacing only, i.e. at h/a = 1.1 (gap 0.8 spacings); at every wider gap
# the lubricated drag is the resolved one, so one run serves both there.
acc_gaps = [3.0, 2.0, 1.5, 1.25, 1.1]
acc_runs = [run(r, False, False) for r in acc_gaps] + [run(1.1, True, False)] + disk_runs
# Verification: 8 cells per diameter in a smaller box, the three gaps nearest the wall.
ver_gaps = [1.5, 1.25, 1.1]
ver_runs = [run(r, False, True) for r in ver_gaps] + [run(1.1, True, True)]

BAR = 0.05


def error_check(r, lub, labels, gated, coarse):
    where = "8 cells per diameter, box 4 x 4 x 4 diameters" if coarse else "16 cells per diameter"
    if lub:
        what = f"with the lubrication correction (h_c = 1, h_min = 0.01 spacings), {where}"
    elif r > 1.1:
        what = (f"{where}; the correction is zero at this gap (h - a = {fmt((4 if coarse else 8) * (r - 1))} "
                "spacings > h_c), so this is also the corrected drag")
    else:
        what = f"without the correction (the resolved immersed-boundary drag alone), {where}"
    c = {
        "id": ("coarse_" if coarse else "") + f"drag_h{fmt(r).replace('.', '_')}" + ("_lubrication" if lub else ""),
        "runs": [label(r, lub)],
        "labels": labels,
        "description": f"drag lambda = F / (6 pi mu a U) at h/a = {fmt(r)} against Brenner (1961); {what}",
        "type": "scalar",
        "metric": "metrics.drag",
        "reference": {"analytic": "brenner_wall_correction"},
        "tolerance": {"rel": BAR},
    }
    if gated:
        c["reason"] = ("the acceptance bar of S3 (issue: lubrication and ten Cate): with the correction within 5 % of "
                       "Brenner from a gap of two radii down to a tenth of a radius at 16 cells per diameter.")
    else:
        c["informative"] = True
        c["reason"] = ("informative: " + ("the shortfall without the correction, reported (issue: S3)." if not lub and r == 1.1
                                          else "the coarse variant of the acceptance bar, to follow its trend in the "
                                               "verification label."))
    return c


checks = []
for g in DISK_GAPS:
    checks.append({
        "id": f"disk_corrected_closer_g{g:g}".replace(".", "_"),
        "type": "relation",
        "relation": "closer",
        "metric": "metrics.drag",
        "runs": [disk_label(g, False, True), disk_label(g, True), disk_label(g, False)],
        "labels": ["acceptance"],
        "description": f"disk at a gap of {g:g} spacings (16 cells per diameter): its drag F / (mu U) with the correction "
                       "against the same case at four times the resolution without it, beside the coarse drag without it",
        "reason": "the issue's bar for the plane (S3): the coarse corrected run comes closer to the finer run than the "
                  "coarse uncorrected one at every gap below h_c.",
    })
for r in acc_gaps:
    checks.append(error_check(r, False, ["acceptance"], r > 1.1, False))
checks.append(error_check(1.1, True, ["acceptance"], True, False))
for r in ver_gaps:
    checks.append(error_check(r, False, ["verification"], False, True))
checks.append(error_check(1.1, True, ["verification"], False, True))
for labels, gaps in ((["acceptance"], acc_gaps), (["verification"], ver_gaps)):
    checks.append({
        "id": "drag_grows_as_the_gap_closes",
        "type": "relation",
        "relation": "increasing",
        "metric": "metrics.drag",
        "runs": [label(r, False) for r in gaps],
        "labels": labels,
        "description": "resolved drag at h/a = " + ", ".join(fmt(r) for r in gaps) + " (in that order)",
        "reason": "Brenner's lambda grows monotonically as the sphere nears the wall (the film's resistance); the "
                  "immersed boundary must follow it however coarse the lattice.",
    })
    checks.append({
        "id": "correction_only_adds_resistance",
        "type": "relation",
        "relation": "increasing",
        "metric": "metrics.drag",
        "runs": [label(1.1, False), label(1.1, True)],
        "labels": labels,
        "description": "drag at h/a = 1.1 without, then with the correction",
        "reason": "the correction opposes the approach (it only dissipates, METHOD.md section 7), so it adds to the drag "
                  "below h_c.",
    })
    checks.append({
        "id": "steady",
        "type": "bound",
        "metric": "metrics.drag_change_last_tenth",
        "max": 0.001,
        "runs": [x["label"] for x in (acc_runs if labels == ["acceptance"] else ver_runs)],
        "labels": labels,
        "description": "relative change of the resolved drag over the last tenth of each run",
        "reason": "the drag is that of the steady Stokes flow; the slowest mode of the box decays about eight times "
                  "over each run.",
    })

figures = [{
    "type": "metric_vs_parameter",
    "title": "S3: a sphere approaching a wall, drag against Brenner (1961)",
    "xlabel": "centre-to-wall distance h / D (h/a = 2 h/D)",
    "ylabel": "lambda = F / (6 pi mu a U)",
    "yscale": "log",
    "parameter": "particles.0.position.2",
    "series": [
        {"reference": {"analytic": "brenner_wall_correction"}, "samples": {"from": 0.52, "to": 1.6, "count": 60,
                                                                            "run": label(3.0, False)},
         "label": "Brenner (1961)", "style": "line"},
        {"metric": "metrics.drag", "runs": [label(r, False) for r in acc_gaps], "label": "ibdem, without the correction",
         "style": "linepoints"},
        {"metric": "metrics.drag", "runs": [label(1.1, True)], "label": "ibdem, with the correction (h_c = 1 spacing)",
         "style": "points"},
    ],
}]

doc = {
    "name": "sphere_wall",
    "id": "S3",
    "order": 84,
    "title": "A sphere approaching a wall: its drag against Brenner's (1961) exact series as the gap closes, with and "
             "without the lubrication correction",
    "requirement": "A sphere moved slowly towards a plane wall at low Re: its drag lambda = F / (6 pi mu a U) against "
                   "Brenner's (1961) exact series as the gap closes; with the lubrication correction within 5 % of "
                   "Brenner from a gap of two radii (h/a = 3) down to a tenth of a radius (h/a = 1.1) at 16 cells per "
                   "diameter; without it, the shortfall reported. In the plane, a disk approaching a wall: the coarse "
                   "run with the correction closer to the same case at four times the resolution (without it) than the "
                   "coarse run without it, at every gap below h_c.",
    "setup": "verification/cases/sphere_wall.json: a sphere of diameter 1 (16 cells) held with its centre at h above "
             "the wall z = 0 while its surface moves towards the wall at U = 0.01 (Re = 0.01), in a box 6 x 6 x 4 "
             "diameters periodic across (x, y), walls at z = 0 and z = 4; nu = 1, tau = 0.8, to t = 6 (the drag steady "
             "to 1e-4). Recommended scheme (calibrated retraction), peskin4, one forcing pass, kernels truncated at the "
             "walls (t = 4 at h/a <= 1.25, 8 at h/a = 2; at h/a = 3 the box is 8 diameters deep, to t = 24, so that its "
             "far wall stays 6.5 diameters away). In the plane, verification/cases/disk_wall.json: a disk of diameter 1 (16 "
             "cells) at gaps of 0.25, 0.5 and 0.75 spacings from the wall y = 0 of a channel 4 wide (periodic) and 2 "
             "high, its surface moving towards the wall at U = 0.01, nu = 1, tau = 0.8, to t = 2.5; the same at 64 cells "
             "per diameter without the correction as the reference. Verification: 8 cells per diameter in a 4 x 4 x 4 "
             "box to t = 5 (spheres only).",
    "notes": "The quasi-static view of slow motion: in Stokes flow the force on the sphere depends on the geometry and "
             "the boundary velocities at the instant only, so each gap is its own steady run with the markers moving at "
             "U and the sphere held (verification/run/held_spheres_run.cpp). The correction's force is the DEM's "
             "(solver/dem/lubrication.hpp: 6 pi mu a^2 (1/h - 1/h_c) U below h_c, h the gap), added to the resolved "
             "drag as the DEM adds it to a moving sphere's load. Brenner's lambda is computed from his series "
             "(verification/analytic/brenner.hpp, checked against his table, reference_data/brenner_1961.json). The "
             "box's lateral periodic images raise the drag: at 8 cells per diameter and h/a = 3, widening the box "
             "from 6 to 9 diameters lowered lambda by 1.4 %, deepening it from 6 to 9 by 0.04 %. Measured at 16 cells per diameter (box 6 x 6 x 4, 6 x 6 x 8 at h/a = 3): "
             "the resolved drag is 4.5 % above Brenner at h/a = 3 (7.3 % in the box 4 diameters deep, whose top wall "
             "is 2.5 diameters above the sphere), 4.5 % at 2, 5.1 % at 1.5 and 6.1 % at 1.25 (not the box's: a box 9 "
             "diameters wide changes lambda by -0.27 % at h/a = 3 and -0.02 % at 1.5), and 10.1 % below at 1.1 (a gap of 0.8 spacings: the "
             "shortfall); with the correction 7.4 % above at 1.1. The resolved drag keeps growing below h_c (5.63 at a "
             "gap of 2 spacings, 10.31 at 0.8), so R(h) - R(h_c) adds more (2.00) than the lattice misses (1.15): the "
             "form of METHOD.md section 7 assumes a resolved force that stops growing at h_c, as a bounce-back wall's "
             "does, and a diffuse interface's does not. At 8 cells per diameter: +16.9 % (h/a = 1.5), +13.5 % (1.25), "
             "-22.0 % (1.1), +30.3 % with the correction. In the plane the four-times run is itself unresolved at gaps "
             "of one to three of its spacings (drag 738, 552, 400 at 1, 2, 3), while the coarse corrected drag (2407, "
             "835, 423 at 0.25, 0.5, 0.75 coarse spacings) lies within 0.2, 2 and 9 % of the film's leading order "
             "3 sqrt(2) pi (a/h)^(3/2) (2413, 853, 464); the coarse drag without the correction is 296, 283, 261.",
    "case": "sphere_wall.json",
    "variants": {"verification": {"runs": ver_runs}, "acceptance": {"runs": acc_runs}},
    "checks": checks,
    "figures": figures,
}
with open(out, "w") as f:
    json.dump(doc, f, indent=2, ensure_ascii=False)
    f.write("\n")
