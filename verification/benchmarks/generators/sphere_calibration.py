#!/usr/bin/env python3
# Writes verification/benchmarks/sphere_calibration.json (S8) and sphere_calibration_trt.json (S9):
# S2's calibration of the 3D marker retraction (the periodic array at c = 0.125 and the spherical
# Couette cell, each at two resolutions and two retractions) repeated for what S2 itself leaves out
# (its acceptance is at its ten minutes): S8 roma3 and hat2 at tau = 0.65 and 0.575 (BGK), S9 TRT
# (magic 3/16) for peskin4 at tau = 0.8, 0.65, 0.575 and for roma3 and hat2 at 0.8; two benchmarks
# so that each acceptance stays within ten minutes on 2 cores.
# Run from anywhere: python3 verification/benchmarks/generators/sphere_calibration.py
import json
import os

here = os.path.dirname(os.path.abspath(__file__))

DIAMETER = 0.6203504908994001  # c = 0.125 in the unit cell (S2's calibration sphere)
ARRAY_N = [20, 39]  # 6.2 and 12.1 cells of radius
COUETTE_N = [32, 64]  # inner sphere of 6.4 and 12.8 cells of radius
RETRACTIONS = [0.25, 0.5]
# (kernel, relaxation, tau): what ib_calibration_3d.json gains from each benchmark.
KERNEL_SETS = [("roma3", "bgk", 0.65), ("roma3", "bgk", 0.575), ("hat2", "bgk", 0.65), ("hat2", "bgk", 0.575)]
TRT_SETS = [("peskin4", "trt", 0.8), ("peskin4", "trt", 0.65), ("peskin4", "trt", 0.575), ("roma3", "trt", 0.8),
            ("hat2", "trt", 0.8)]


def name(kernel, relaxation, tau):
    return f"{kernel}{' trt' if relaxation == 'trt' else ''} tau={tau}"


def key(kernel, relaxation, tau):
    return f"{kernel}{'_trt' if relaxation == 'trt' else ''}_tau{tau}"


def common(kernel, relaxation, tau, rd):
    s = {"ib.kernel": kernel, "fluid.tau": tau, "ib.retraction": rd}
    if relaxation == "trt":
        s["fluid.relaxation"] = "trt"
    return s


def array_run(k, rel, tau, n, rd):
    s = {"domain.cells_across_width": n, "particles.0.diameter": DIAMETER, "run.end_time": 6.5}
    s.update(common(k, rel, tau, rd))
    return {"label": f"cal {name(k, rel, tau)} N={n} r_d={rd}", "set": s}


def couette_run(k, rel, tau, n, rd):
    s = {"domain.cells_across_width": n}
    s.update(common(k, rel, tau, rd))
    return {"label": f"couette {name(k, rel, tau)} N={n} r_d={rd}", "case": "spherical_couette.json", "set": s}


def root(kind, k, rel, tau, ns, runs_of, tolerance, description, reason):
    return {
        "id": f"{kind}_{key(k, rel, tau)}",
        "type": "root",
        "metric": "metrics.effective_radius_shift" if kind == "calibrated" else "metrics.effective_radius_shift_inner_torque",
        "parameter": "ib.retraction",
        "labels": ["acceptance"],
        "groups": [{"label": f"{name(k, rel, tau)} N={n}", "runs": [runs_of(k, rel, tau, n, rd)["label"] for rd in RETRACTIONS]}
                   for n in ns],
        "extrapolate": "domain.cells_across_width",
        "tolerance": {"abs": tolerance},
        "description": description,
        "reason": reason,
    }


def describe(k, rel, tau):
    return f"{k}, {'TRT (magic 3/16)' if rel == 'trt' else 'BGK'}, tau = {tau}"


def acceptance(sets):
    runs, checks = [], []
    for k, rel, tau in sets:
        runs += [array_run(k, rel, tau, n, rd) for n in ARRAY_N for rd in RETRACTIONS]
        runs += [couette_run(k, rel, tau, n, rd) for n in COUETTE_N for rd in RETRACTIONS]
        checks.append(root("calibrated", k, rel, tau, ARRAY_N, array_run, 0.02,
                           f"{describe(k, rel, tau)}: the retraction at which the sphere of the array (c = 0.125) acts "
                           "at its true radius at 12 and 24 cells per diameter, extrapolated to fine grids (r_inf + beta "
                           "/ N), against the 3D default of ib.retraction for this kernel, relaxation and tau",
                           "the default of ib.retraction for spheres must be what is measured for every kernel, "
                           "relaxation and tau it is used with (METHOD.md §2: r_d per kernel and tau, as B5 does it in "
                           "2D); 0.02 spacings as in B5 and S2."))
        checks.append(root("couette", k, rel, tau, COUETTE_N, couette_run, 0.02,
                           f"the second flow, {describe(k, rel, tau)}: the retraction at which the inner sphere of the "
                           "spherical Couette cell acts at its true radius, at N = 32 and 64, extrapolated to fine grids "
                           "(r_inf + beta / N), against the 3D default of ib.retraction",
                           "the calibration must not hang on the flow it is taken from (METHOD.md §2: flows with an "
                           "analytic answer): the Couette cell's fine-grid limit within 0.02 spacings of the default."))
    checks.append({
        "id": "steady", "type": "bound", "metric": "metrics.drag_change_last_tenth", "max": 1e-4,
        "runs": [r["label"] for r in runs if r["label"].startswith("cal ")], "labels": ["acceptance"],
        "description": "relative change of the drag over the last tenth of each array run",
        "reason": "the runs are as long as S2's (eleven e-folding times of the mean flow at c = 0.125): steady far "
                  "below the radius shifts measured."})
    checks.append({
        "id": "steady_couette", "type": "bound", "metric": "metrics.torque_change_last_tenth", "max": 1e-4,
        "runs": [r["label"] for r in runs if r["label"].startswith("couette ")], "labels": ["acceptance"],
        "description": "relative change of the inner sphere's torque over the last tenth of each Couette run",
        "reason": "twelve e-folding times of the gap's slowest mode, as in S2."})
    return runs, checks


# Verification: one set from the coarse pairs S2's verification uses (10 and 12 cells per diameter;
# the Couette cell at N = 32) and S2's bars for them.
def verification(k, rel, tau):
    runs = [array_run(k, rel, tau, n, rd) for n in (16, 20) for rd in RETRACTIONS]
    runs += [couette_run(k, rel, tau, 32, rd) for rd in RETRACTIONS]
    checks = [
        dict(root("calibrated", k, rel, tau, (16, 20), array_run, 0.05,
                  f"as under acceptance for {describe(k, rel, tau)}, from 10 and 12 cells per diameter",
                  "the coarse pair extrapolates to the calibrated value within 0.05 spacings if the zero-shift "
                  "retraction follows r_inf + beta / N down to 10 cells per diameter (S2's bar for its coarse pair)."),
             labels=["verification"]),
        {"id": f"couette_{key(k, rel, tau)}", "type": "root", "metric": "metrics.effective_radius_shift_inner_torque",
         "parameter": "ib.retraction", "labels": ["verification"],
         "groups": [{"label": f"{name(k, rel, tau)} N=32", "runs": [couette_run(k, rel, tau, 32, rd)["label"] for rd in RETRACTIONS]}],
         "tolerance": {"abs": 0.08},
         "description": f"the second flow for {describe(k, rel, tau)}, at N = 32 (6.4 cells of radius), against the 3D "
                        "default of ib.retraction",
         "reason": "at 6.4 cells of radius the zero-shift retraction lies above its fine-grid limit by beta / N: within "
                   "0.08 of the calibrated value (S2's bar at N = 32)."},
    ]
    return runs, checks


SETUP = ("S2's calibration runs with other kernels, relaxation or tau: one sphere in a periodic unit cube at c = 0.125 "
         "(diameter 0.620) at 20 and 39 cells across with r_d = 0.25 and 0.5, nu = 0.1, body force 0.02 along x, to "
         "t = 6.5; the spherical Couette cell of verification/cases/spherical_couette.json at N = 32 and 64 with the same "
         "r_d; one forcing pass")
NOTES = ("S2 calibrates the recommended scheme (peskin4, BGK) at tau = 0.8, 0.65, 0.575 and roma3 and hat2 at 0.8 within "
         "its ten minutes of acceptance; S8 and S9 extend the table the same way (the zero of the effective-radius "
         "shift between the two r_d at each resolution, extrapolated as r_inf + beta / N; "
         "verification/suite/checks/root.cpp), and their root checks hold reference_data/ib_calibration_3d.json to it. "
         "Written by verification/benchmarks/generators/sphere_calibration.py.")

BENCHMARKS = [
    {"file": "sphere_calibration.json", "name": "sphere_calibration", "id": "S8", "order": 86, "sets": KERNEL_SETS,
     "verification": ("roma3", "bgk", 0.65),
     "title": "The 3D marker retraction of the kernels roma3 and hat2 at tau = 0.65 and 0.575 (D3Q19, immersed boundary)",
     "requirement": "The calibrated retraction of reference_data/ib_calibration_3d.json for roma3 and hat2 at tau = 0.65 "
                    "and 0.575 is what S2's two flows measure: the periodic array's and the spherical Couette cell's "
                    "fine-grid zero-shift retraction within 0.02 spacings of it.",
     "setup": SETUP + ", BGK."},
    {"file": "sphere_calibration_trt.json", "name": "sphere_calibration_trt", "id": "S9", "order": 87, "sets": TRT_SETS,
     "verification": ("peskin4", "trt", 0.8),
     "title": "The 3D marker retraction with TRT (D3Q19, immersed boundary)",
     "requirement": "The calibrated retraction of reference_data/ib_calibration_3d.json with TRT (magic parameter 3/16) "
                    "for peskin4 at tau = 0.8, 0.65 and 0.575 and for roma3 and hat2 at 0.8 is what S2's two flows "
                    "measure: the periodic array's and the spherical Couette cell's fine-grid zero-shift retraction "
                    "within 0.02 spacings of it.",
     "setup": SETUP + ", TRT with the magic parameter 3/16 (the 2D calibration's)."},
]

for b in BENCHMARKS:
    runs, checks = acceptance(b["sets"])
    v_runs, v_checks = verification(*b["verification"])
    doc = {"name": b["name"], "id": b["id"], "order": b["order"], "title": b["title"], "requirement": b["requirement"],
           "setup": b["setup"], "notes": NOTES, "case": "sphere_array.json",
           "variants": {"verification": {"runs": v_runs}, "acceptance": {"runs": runs}},
           "checks": v_checks + checks, "figures": []}
    out = os.path.normpath(os.path.join(here, "..", b["file"]))
    with open(out, "w", encoding="utf-8") as f:
        f.write(json.dumps(doc, indent=2, ensure_ascii=False) + "\n")
    print(f"wrote {out}: {len(runs)} acceptance runs, {len(checks) + len(v_checks)} checks")
