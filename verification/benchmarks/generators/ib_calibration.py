#!/usr/bin/env python3
# Writes verification/benchmarks/ib_calibration.json (B5): its runs, checks and figures are regular
# over kernels, tau, resolutions and retractions, so they are generated rather than typed.
# Run from anywhere: python3 verification/benchmarks/generators/ib_calibration.py
import json
kernels = ["peskin4", "roma3", "hat2"]
taus = [0.55, 0.65, 0.8, 1.0]
rds = [0.25, 0.5]
# A kernel name may carry " MDF5" (five forcing passes) and/or " TRT" (two-relaxation-time
# collision at the magic parameter 3/16 instead of BGK).
def lab(flow, k, tau, n, rd): return f"{flow} {k} tau={tau} N={n} r_d={rd}"
def run(flow, k, tau, n, rd):
    kk, trt = (k[:-4], True) if k.endswith(" TRT") else (k, False)
    kk, passes = (kk[:-5], 5) if kk.endswith(" MDF5") else (kk, 1)
    s = {"ib.kernel": kk, "fluid.tau": tau, "domain.cells_across_width": n, "ib.retraction": rd}
    if passes > 1: s["ib.iterations"] = passes
    if trt: s["fluid.relaxation"] = "trt"
    return {"label": lab(flow, k, tau, n, rd), "case": "circular_couette.json" if flow == "couette" else "periodic_array.json", "set": s}

acc = []
for k in kernels:
    for t in taus:
        for n in (32, 64):
            for rd in rds: acc.append(run("couette", k, t, n, rd))
for t in taus:
    for n in (32, 64):
        for rd in rds: acc.append(run("couette", "peskin4 MDF5", t, n, rd))
for k in kernels + ["peskin4 MDF5"]:
    for t in taus:
        for n in (32, 64):
            for rd in rds: acc.append(run("couette", k + " TRT", t, n, rd))
grid = {"peskin4": [32, 64, 128, 256], "roma3": [32, 64, 128], "hat2": [32, 64, 128]}
for k, ns in grid.items():
    for n in ns:
        if n <= 64: continue
        for rd in rds: acc.append(run("couette", k, 0.8, n, rd))
arrays = [(k, 0.8) for k in kernels] + [("peskin4", 0.65)]
for k, t in arrays:
    for n in (32, 64):
        for rd in rds: acc.append(run("array", k, t, n, rd))
ver = [run("couette", "peskin4", 0.8, n, rd) for n in (32, 64) for rd in rds] + [run("array", "peskin4", 0.8, n, rd) for n in (32, 64) for rd in rds]
ver += [run("couette", "peskin4 TRT", 0.8, n, rd) for n in (32, 64) for rd in rds]

M = "metrics.effective_radius_shift_inner_torque"
MA = "metrics.effective_radius_shift"
def group(flow, k, t, n): return {"label": f"{flow} {k} tau={t} N={n}", "runs": [lab(flow, k, t, n, rd) for rd in rds]}
def calibrated(cid, config, t, verification, description, reason):
    """A root check: the zero-shift retraction of `config` at tau t from N = 32 and 64, extrapolated
    to fine grids, against the calibrated default."""
    return {"id": cid, "type": "root", "metric": M, "parameter": "ib.retraction",
            "labels": ["acceptance", "verification"] if verification else ["acceptance"],
            "groups": [group("couette", config, t, n) for n in (32, 64)], "extrapolate": "domain.cells_across_width",
            "tolerance": {"abs": 0.02}, "description": description, "reason": reason}
checks = []
for k in kernels:
    for t in taus:
        checks.append(calibrated(f"calibrated_{k}_tau{t}", k, t, (k, t) == ("peskin4", 0.8),
            f"{k}, tau = {t}: the retraction at which the Couette inner circle acts at its true radius (torque), at N = 32 and 64, extrapolated to fine grids (r_inf + beta / N), against the default of ib.retraction",
            "the default of ib.retraction must be what this benchmark measures; it is stored to 0.001, and 0.02 spacings (half the spread over resolutions) would move c_D at 40 cells per diameter by about 0.1 %."))
for t in taus:
    checks.append(calibrated(f"calibrated_peskin4_mdf5_tau{t}", "peskin4 MDF5", t, False,
        f"peskin4 with five forcing passes, tau = {t}: the zero-shift retraction at N = 32 and 64 extrapolated to fine grids, against the default of ib.retraction for ib.iterations = 5",
        "multi-direct forcing imposes the marker velocity more strictly and so moves the effective surface outwards; the calibration of the scheme with five passes is its own, held to what this benchmark measures as the one-pass value is."))
for k in kernels:
    for t in taus:
        checks.append(calibrated(f"calibrated_{k}_trt_tau{t}", k + " TRT", t, (k, t) == ("peskin4", 0.8),
            f"{k} with TRT (Lambda = 3/16), tau = {t}: the zero-shift retraction (Couette torque) at N = 32 and 64 extrapolated to fine grids, against the default of ib.retraction for fluid.relaxation = trt",
            "the TRT calibration is its own (the collision changes how the diffuse interface slips); held to what this benchmark measures as the BGK one is."))
for k, ns in grid.items():
    checks.append({"id": f"grid_{k}", "type": "root", "metric": M, "parameter": "ib.retraction",
        "labels": ["acceptance"], "groups": [group("couette", k, 0.8, n) for n in ns], "extrapolate": "domain.cells_across_width",
        "tolerance": {"abs": 0.02}, "spread_max": 0.05,
        "description": f"{k}, tau = 0.8: the zero-shift retraction at N = " + ", ".join(map(str, ns)) + " (inner radius 0.2 N spacings), its spread, and its fine-grid limit against the default",
        "reason": "the retraction must be a property of the kernel, not of the grid: it varies by less than 0.05 spacings from N = 32 up, and the fit over all resolutions gives the default the two coarsest give, within 0.02." if k != "hat2" else
                  "informative for the hat kernel: its Couette runs do not settle to 0.1 % (check steady_couette_hat2: the forcing of the turning circle flickers as markers cross the nodes), so its zero-shift retraction is uncertain by about 0.01 spacings at N = 128; gated for peskin4 (the default) and roma3."})
    if k == "hat2": checks[-1]["informative"] = True
for k, t in arrays:
    checks.append({"id": f"array_{k}_tau{t}", "type": "root", "metric": MA, "parameter": "ib.retraction",
        "labels": ["acceptance", "verification"] if (k, t) == ("peskin4", 0.8) else ["acceptance"],
        "groups": [group("array", k, t, n) for n in (32, 64)], "extrapolate": "domain.cells_across_width",
        "tolerance": {"abs": 0.05},
        "description": f"{k}, tau = {t}: the retraction at which a disk of a square periodic array (radius 4.8 and 9.6 spacings) gives the Sangani-Acrivos drag, extrapolated to fine grids, against the value calibrated on the Couette torque",
        "reason": "a second flow with an analytic answer (a convex body in an open flow instead of a pair of circles) gives the same fine-grid retraction within the 0.05-spacing spread over resolutions; its O(1/R) term differs, which the report shows."})
for k in kernels:
    checks.append({"id": f"tau_dependence_{k}", "type": "root", "metric": M, "parameter": "ib.retraction", "informative": True,
        "labels": ["acceptance"], "groups": [group("couette", k, t, 64) for t in taus],
        "tolerance": {"abs": 0.05}, "spread_max": 0.05,
        "description": f"{k}: spread of the zero-shift retraction over tau = 0.55 ... 1.0 (N = 64)",
        "reason": "informative: were it below 0.05 spacings one value per kernel would do; where it is not (with BGK the interface's slip changes with tau) the calibration is a function of tau, interpolated linearly between the four values."})
for t in taus:
    checks.append(calibrated(f"calibrated_peskin4_mdf5_trt_tau{t}", "peskin4 MDF5 TRT", t, False,
        f"peskin4 with five forcing passes and TRT (Lambda = 3/16), tau = {t}: the zero-shift retraction at N = 32 and 64 extrapolated to fine grids, against the default for ib.iterations = 5, fluid.relaxation = trt",
        "as calibrated_peskin4_mdf5_tau*, for the TRT collision."))
for k in kernels + ["peskin4 MDF5"]:
    name = k.replace(" MDF5", "_mdf5")
    if k.endswith("MDF5"):
        checks.append({"id": f"tau_dependence_{name}", "type": "root", "metric": M, "parameter": "ib.retraction", "informative": True,
            "labels": ["acceptance"], "groups": [group("couette", k, t, 64) for t in taus],
            "tolerance": {"abs": 0.05}, "spread_max": 0.05,
            "description": f"peskin4 with five forcing passes (BGK): spread of the zero-shift retraction over tau = 0.55 ... 1.0 (N = 64)",
            "reason": "informative: the residual slip of one direct-forcing pass grows with the lattice viscosity (tau - 1/2)/3; more passes shrink it, and with it part of the tau dependence."})
    checks.append({"id": f"tau_dependence_{name}_trt", "type": "root", "metric": M, "parameter": "ib.retraction", "informative": True,
        "labels": ["acceptance"], "groups": [group("couette", k + " TRT", t, 64) for t in taus],
        "tolerance": {"abs": 0.05}, "spread_max": 0.05,
        "description": f"{k} with TRT (Lambda = 3/16): spread of the zero-shift retraction over tau = 0.55 ... 1.0 (N = 64), beside tau_dependence_{name} (BGK)",
        "reason": "informative: TRT at fixed Lambda removes the tau dependence of the lattice's own steady solutions (its walls and bulk); what remains is the direct forcing's residual slip at the markers, which grows with the lattice viscosity (tau - 1/2)/3 and shrinks with more forcing passes. The spread against BGK's says how much of the tau dependence was the collision model's."})
checks.append({"id": "steady_couette", "type": "bound", "metric": "metrics.l2_error_change_last_tenth", "max": 0.001,
    "runs": [r["label"] for r in acc + ver if r["label"].startswith("couette") and "hat2" not in r["label"]],
    "description": "relative change of the Couette error over the last tenth of each run",
    "reason": "the radii are read from the steady flow; a change below 0.1 % cannot move them by 0.01 spacings."})
checks.append({"id": "steady_couette_hat2", "type": "bound", "metric": "metrics.l2_error_change_last_tenth", "max": 0.001, "informative": True, "labels": ["acceptance"],
    "runs": [r["label"] for r in acc if r["label"].startswith("couette") and "hat2" in r["label"]],
    "description": "relative change of the Couette error over the last tenth of each hat2 run",
    "reason": "informative: the hat kernel lacks the constant square sum of peskin4 and roma3, so the forcing of the turning inner circle flickers as its markers cross the nodes and the error need not settle to 0.1 %; the radius it gives moves far less than the 0.05-spacing spread."})
checks.append({"id": "steady_array", "type": "bound", "metric": "metrics.superficial_velocity_change_last_tenth", "max": 1e-4,
    "runs": [r["label"] for r in acc + ver if r["label"].startswith("array")],
    "description": "relative change of the superficial velocity over the last tenth of each array run",
    "reason": "a change of 1e-4 in U moves the inferred radius by under 0.001 spacings."})
for c in checks:
    if c["type"] == "bound":
        c["runs"] = sorted(set(c["runs"]), key=c["runs"].index)
figs = []
def series(flow, k, t, n, label, metric=M, style="linepoints"):
    return {"metric": metric, "label": label, "style": style, "runs": [lab(flow, k, t, n, rd) for rd in rds]}
figs.append({"type": "metric_vs_parameter", "title": "B5: effective-radius shift of the Couette inner circle against r_d (peskin4, N = 64); a line's zero is that tau's calibration",
    "xlabel": "marker retraction r_d [spacings]", "ylabel": "R_eff - R [spacings]", "parameter": "ib.retraction",
    "series": [series("couette", "peskin4", t, 64, f"tau = {t}") for t in taus]})
figs.append({"type": "metric_vs_parameter", "title": "B5: the same with TRT (Lambda = 3/16): the spread of the zeros over tau halves",
    "xlabel": "marker retraction r_d [spacings]", "ylabel": "R_eff - R [spacings]", "parameter": "ib.retraction",
    "series": [series("couette", "peskin4 TRT", t, 64, f"tau = {t}, TRT") for t in taus]})
figs.append({"type": "metric_vs_parameter", "title": "B5: TRT with five forcing passes: the four tau give one line (zeros within 0.006)",
    "xlabel": "marker retraction r_d [spacings]", "ylabel": "R_eff - R [spacings]", "parameter": "ib.retraction",
    "series": [series("couette", "peskin4 MDF5 TRT", t, 64, f"tau = {t}, TRT, 5 passes") for t in taus]})
figs.append({"type": "metric_vs_parameter", "title": "B5: effective-radius shift against r_d per kernel (tau = 0.8, N = 64): Couette torque (lines), periodic array (points)",
    "xlabel": "marker retraction r_d [spacings]", "ylabel": "R_eff - R [spacings]", "parameter": "ib.retraction",
    "series": [series("couette", k, 0.8, 64, f"{k}, Couette") for k in kernels] +
              [series("array", k, 0.8, 64, f"{k}, periodic array", MA, "points") for k in kernels]})
figs.append({"type": "metric_vs_parameter", "title": "B5: effective-radius shift against r_d at N = 32 ... 256 (peskin4, tau = 0.8)",
    "xlabel": "marker retraction r_d [spacings]", "ylabel": "R_eff - R [spacings]", "parameter": "ib.retraction",
    "series": [series("couette", "peskin4", 0.8, n, f"N = {n} (R1 = {0.2*n:g} spacings)") for n in grid["peskin4"]]})
b = {"name": "ib_calibration", "id": "B5", "order": 24,
 "title": "Calibration of the marker retraction of the immersed boundary",
 "requirement": "For each delta kernel and tau, the retraction r_d of the markers into the body at which the diffuse-interface body acts hydrodynamically at its true radius, measured on two flows with an analytic answer; it is a property of the kernel (it varies by less than 0.05 spacings between resolutions) and it is the default of ib.retraction.",
 "notes": "The effective radius: in the Couette cell, beyond the kernel's reach from both circles the steady flow is A r + B / r of circles at radii R1', R2'; the torque on the inner circle (-4 pi rho nu B) and the fitted A give R1' (the profile alone gives it too, to about 0.001 spacings). In the periodic array, the superficial velocity driven by a known body force, set against Sangani & Acrivos's drag law for square arrays, gives the radius. The shift R' - R falls linearly with r_d (slope -1.0), so two runs per configuration give its zero. That zero drifts with the resolution as r_inf + beta / N (a curvature term): the calibrated value is the fine-grid limit r_inf from N = 32 and 64, so the remaining shift at a body of R spacings is about beta' / R spacings, an error of second order in the spacing. Calibrated values (one forcing pass, BGK; one forcing pass, TRT at Lambda = 3/16) are in reference_data/ib_calibration.json, interpolated linearly in tau.",
 "setup": "Couette cell of B3 (R1 = 0.2, R2 = 0.4 in a walled unit box, nu = 0.1, t = 0.5) at N = 32 and 64 across for kernels peskin4, roma3, hat2 and tau = 0.55, 0.65, 0.8, 1.0, and up to N = 256 at tau = 0.8; r_d = 0.25 and 0.5; one forcing pass; each kernel and tau at N = 32 and 64 also with TRT (Lambda = 3/16). Periodic array: a disk of diameter 0.3 in a periodic unit cell (solid fraction 0.0707), body force 0.0192, nu = 0.1 (Re = 0.03), N = 32 and 64, t = 10.",
 "case": "circular_couette.json",
 "variants": {"verification": {"runs": ver}, "acceptance": {"runs": acc}},
 "checks": checks, "figures": figs}
import os
json.dump(b, open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "ib_calibration.json"), "w"), indent=1, ensure_ascii=False)
print(len(acc), len(ver), len(checks))
