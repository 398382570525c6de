#!/usr/bin/env python3
# Writes verification/benchmarks/ten_cate.json (S4): its runs and checks repeat over the four
# experiments E1-E4 of ten Cate et al. (2002), so they are generated rather than typed.
# Run from anywhere: python3 verification/benchmarks/generators/ten_cate.py
import json
import os

here = os.path.dirname(os.path.abspath(__file__))
out = os.path.normpath(os.path.join(here, "..", "ten_cate.json"))
REF = "ten_cate_2002.json"
D = 0.015  # the sphere's diameter [m]

# The fluids of Table 1 (rho_f [kg/m^3], mu [Pa s]); tau per experiment keeps the lattice Mach
# number of the peak velocity below about 0.12 at 15 cells per diameter; the end times let the
# sphere reach the bottom (the experiments' landings: about 4.1, 2.5, 1.65 and 1.2 s).
EXPERIMENTS = {
    "E1": {"rho": 970.0, "mu": 0.373, "tau": 0.8, "end": 4.4},
    "E2": {"rho": 965.0, "mu": 0.212, "tau": 0.8, "end": 2.8},
    "E3": {"rho": 962.0, "mu": 0.113, "tau": 0.65, "end": 1.9},
    "E4": {"rho": 960.0, "mu": 0.058, "tau": 0.575, "end": 1.35},
}
FINE = 100  # cells across the box's 100 mm: 15 cells per diameter
GCI_RESOLUTIONS = [60, 80, 100]  # 9, 12 and 15 cells per diameter, for E4
COLORS = {"E1": "C0", "E2": "C1", "E3": "C2", "E4": "C3"}


def fluid(e):
    x = EXPERIMENTS[e]
    return {"fluid.density": x["rho"], "fluid.kinematic_viscosity": x["mu"] / x["rho"], "fluid.tau": x["tau"]}


def label(e, n, extra=""):
    return f"{e} N={n}" + (f" {extra}" if extra else "")


def run(e, n, extra="", more=None):
    s = fluid(e)
    s.update({"domain.cells_across_width": n, "run.end_time": EXPERIMENTS[e]["end"]})
    s.update(more or {})
    return {"label": label(e, n, extra), "set": s}


acceptance_runs = [run(e, FINE) for e in EXPERIMENTS]
acceptance_runs += [run("E4", n) for n in GCI_RESOLUTIONS if n != FINE]
acceptance_runs.append(run("E4", FINE, "without lubrication", {"contact.lubrication": False}))
acceptance_runs.append(run("E4", FINE, "paper scheme", {"ib.retraction": 0.0}))

# Verification: E4 and E1 at 6 cells per diameter (40 across); E4 with tau = 0.55 to keep its Mach
# number, E1 to 1 s (its acceleration and plateau only).
verification_runs = [
    run("E4", 40, more={"fluid.tau": 0.55}),
    run("E1", 40, more={"run.end_time": 1.0}),
]


def ref(e, what):
    return {"data": REF, "x": f"{e}/{what}/t", "y": f"{e}/{what}/" + ("w" if what == "velocity" else "gap_over_diameter")}


def informative_if(c, informative):
    if informative:
        c["informative"] = True
        c["reason"] = "informative: " + c["reason"]
    return c


def peak_check(e, runs, labels, informative=False, suffix=""):
    c = {"id": f"peak_velocity_{e}{suffix}", "type": "scalar", "metric": "metrics.max_settling_velocity",
         "runs": runs, "reference": {"data": REF, "key": f"{e}/peak_settling_velocity"},
         "tolerance": {"rel": 0.03}, "labels": labels,
         "description": f"{e}: the largest settling velocity [m/s] against the largest of the digitised measured history",
         "reason": "the issue's bar for S4: the maximum settling velocity within 3 % of the measured one at the "
                   "acceptance's finest resolution (15 cells per diameter)."}
    return informative_if(c, informative)


def history_check(e, runs, labels, informative=False, suffix=""):
    r = ref(e, "velocity")
    c = {"id": f"velocity_history_{e}{suffix}", "type": "history", "runs": runs,
         "series": {"x": "t", "y": "w"}, "reference": {"data": REF, "x": r["x"], "y": r["y"]},
         "until": {"x": f"{e}/gap/t", "y": f"{e}/gap/gap_over_diameter", "below": 1.0},
         "tolerance": {"rel": 0.05}, "labels": labels,
         "description": f"{e}: RMS difference of the vertical velocity from the measured history, at the measured "
                        "times from release until the measured sphere is one diameter above the bottom, over the "
                        "measured peak",
         "reason": "the issue's bar for S4: the velocity history within 5 % of the maximum (RMS) until one diameter "
                   "above the bottom."}
    return informative_if(c, informative)


checks = []
for e in EXPERIMENTS:
    checks.append(peak_check(e, [label(e, FINE)], ["acceptance"]))
    checks.append(history_check(e, [label(e, FINE)], ["acceptance"]))
for extra in ("without lubrication", "paper scheme"):
    sfx = "_" + extra.replace(" ", "_")
    checks.append(peak_check("E4", [label("E4", FINE, extra)], ["acceptance"], True, sfx))
    checks.append(history_check("E4", [label("E4", FINE, extra)], ["acceptance"], True, sfx))
checks.append({
    "id": "gci_peak_velocity_E4", "type": "gci", "metric": "metrics.max_settling_velocity",
    "runs": [label("E4", n) for n in GCI_RESOLUTIONS], "parameter": "domain.cells_across_width",
    "target": label("E4", 80), "gci_max": 0.02, "order_min": 0.5, "order_max": 4.0, "labels": ["acceptance"],
    "description": "E4's largest settling velocity at 9, 12 and 15 cells per diameter: Richardson extrapolation "
                   "and the grid convergence index at the middle resolution",
    "reason": "the issue's bar for S4: grid convergence of the maximum velocity at three resolutions for one case, "
              "the GCI at the middle one below 2 %."})
checks.append({
    "id": "lethe_digitisation_E4", "type": "history", "runs": [label("E4", FINE)], "informative": True,
    "series": {"x": "t", "y": "w"}, "reference": {"data": "ten_cate_2002_e4.json", "x": "E4/t", "y": "E4/w"},
    "tolerance": {"rel": 0.05}, "labels": ["acceptance"],
    "description": "E4: RMS difference from the second digitisation of the measured history (lethe's), over its "
                   "whole range",
    "reason": "informative: the two digitisations of E4 differ by 0.7 % at the peak; this says how much the "
              "judgement depends on which one is used."})
for e, n in (("E4", 40), ("E1", 40)):
    c = peak_check(e, [label(e, n)], ["verification"], suffix="_coarse")
    c["tolerance"] = {"rel": 0.2}
    c["description"] = f"{e} at 6 cells per diameter: the largest settling velocity [m/s] against the measured one"
    c["reason"] = ("a coarse regression bar, not the validation (acceptance judges at 15 cells per diameter within "
                   "3 %): at 6 cells per diameter the diffuse sphere acts larger (S2) and settles 15 % slower than "
                   "measured (E4 -13.5 % with tau = 0.575's retraction at its tau 0.55, E1 -15.1 %); a coupling whose drag falls with the sphere's motion across "
                   "the lattice (as with two lattice steps per body step: E4 +35 % at 9 cells per diameter) fails it.")
    checks.append(c)
checks.append(history_check("E4", [label("E4", 40)], ["verification"], True, "_coarse"))

velocity_refs = [{"curve": ref(e, "velocity"), "label": f"{e} ten Cate et al. (2002)", "style": "points",
                  "color": COLORS[e]} for e in EXPERIMENTS]
gap_refs = [{"curve": ref(e, "gap"), "label": f"{e} ten Cate et al. (2002)", "style": "points", "color": COLORS[e]}
            for e in EXPERIMENTS]
fine_runs = [label(e, FINE) for e in EXPERIMENTS]
figures = [
    {"type": "timeseries", "title": "S4: settling velocity E1-E4, measured (points), ibdem at 15 cells/D (lines)",
     "xlabel": "t [s]", "ylabel": "w [m/s]", "runs": fine_runs,
     "colors": {label(e, FINE): COLORS[e] for e in EXPERIMENTS},
     "columns": [{"y": "w", "label": "ibdem"}], "references": velocity_refs},
    {"type": "timeseries", "title": "S4: gap below the sphere over its diameter E1-E4, measured and ibdem",
     "xlabel": "t [s]", "ylabel": "(z - D/2) / D", "runs": fine_runs,
     "colors": {label(e, FINE): COLORS[e] for e in EXPERIMENTS},
     "columns": [{"y": "z", "label": "ibdem", "scale": 1.0 / D, "shift": -0.5}], "references": gap_refs},
    {"type": "timeseries", "title": "S4: E4's last diameter, with and without the lubrication correction",
     "xlabel": "t [s]", "ylabel": "(z - D/2) / D", "x_range": [1.1, 1.3], "y_range": [0.0, 1.0],
     "runs": [label("E4", FINE), label("E4", FINE, "without lubrication")],
     "colors": {label("E4", FINE): "C3", label("E4", FINE, "without lubrication"): "C7"},
     "columns": [{"y": "z", "label": "gap", "scale": 1.0 / D, "shift": -0.5}],
     "references": [gap_refs[3]]},
    {"type": "timeseries", "title": "S4: E4's velocity over its last diameter, with and without lubrication",
     "xlabel": "t [s]", "ylabel": "w [m/s]", "x_range": [1.1, 1.3], "y_range": [-0.13, 0.01],
     "runs": [label("E4", FINE), label("E4", FINE, "without lubrication")],
     "colors": {label("E4", FINE): "C3", label("E4", FINE, "without lubrication"): "C7"},
     "columns": [{"y": "w", "label": "w"}], "references": [velocity_refs[3]]},
]

bench = {
    "name": "ten_cate",
    "id": "S4",
    "order": 83,
    "title": "A sphere settling in a closed box of silicone oil against ten Cate et al.'s (2002) PIV at four "
             "Reynolds numbers (E1-E4, Re 1.5-31.9), lubrication on",
    "requirement": "At 15 cells per diameter, with the lubrication correction: the largest settling velocity of "
                   "each experiment within 3 % of the measured one, the velocity history within 5 % of that "
                   "maximum (RMS) from release until the sphere is one diameter above the bottom, and the grid "
                   "convergence of E4's largest velocity at 9, 12 and 15 cells per diameter with the GCI at the "
                   "middle one below 2 %; E4 without the correction and with the paper-style IB reported beside.",
    "setup": "verification/cases/ten_cate.json: box 100 x 100 x 160 mm with walls on every side, nylon sphere "
             "D = 15 mm, 1120 kg/m^3, released at rest with its centre 127.5 mm above the bottom (gap 8 D), "
             "g = 9.81 m/s^2; the fluids of Table 1 (E1 970 kg/m^3 and 0.373 Pa s, E2 965 and 0.212, E3 962 and "
             "0.113, E4 960 and 0.058), the paper's set-up as the lethe and musubi examples also give it "
             "(reference_data/ten_cate_2002.json). 100 cells across (15 per diameter); tau 0.8 (E1, E2), 0.65 (E3), "
             "0.575 (E4), peak lattice Mach number 0.017-0.12; recommended scheme (calibrated retraction of "
             "reference_data/ib_calibration_3d.json, measured at each of these tau in S2; E4's verification tau 0.55 "
             "takes 0.575's with a warning), peskin4, one forcing pass, "
             "kernels truncated at the walls, BGK; lubrication on (h_c = 1, h_min = 0.01 spacings); contact "
             "stiffness for 0.05 m/s, e_n = 0.5, no friction. E4 also at 60 and 80 across (GCI), without the "
             "correction and with the paper-style IB. Verification: E4 (tau = 0.55) and E1 to 1 s at 40 across "
             "(6 per diameter).",
    "notes": "Each history in reference_data/ten_cate_2002.json is the musubi project's WebPlotDigitizer reading "
             "of the paper's figures; E4 has a second digitisation (lethe's, ten_cate_2002_e4.json). The table's "
             "u_infinity is not the box's maximum (REFERENCES.md): the peaks judged here are the largest digitised "
             "velocities (36.7, 59.7, 86.7 and 122.3 mm/s). The history's window ends where the measured gap "
             "falls below one diameter. The run's series is sampled every 0.01 s and interpolated linearly "
             "(GSL) at the measured times. The coupling advances the lattice once per fluid step with the sphere: "
             "with two lattice steps per body step (as the settling runner did before this benchmark) the "
             "fluid saw markers at U that moved U / 2, the drag fell with the sphere's cell Reynolds number "
             "U dx / nu (10 % at 1.9 in a held-against-moving test), E4 settled 35-41 % too fast and a sphere "
             "of density ratio 1.17 was unstable below 15 cells per diameter.",
    "case": "ten_cate.json",
    "variants": {"verification": {"runs": verification_runs}, "acceptance": {"runs": acceptance_runs}},
    "checks": checks,
    "figures": figures,
}

with open(out, "w") as f:
    json.dump(bench, f, indent=2)
    f.write("\n")
print(out)
