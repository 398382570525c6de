// The "gci" check: Richardson extrapolation and the GCI band of the target run.

#include <algorithm>

#include "verification/suite/gci.hpp"
#include "verification/suite/checks/registry.hpp"

namespace ibdem::checks {

// "gci": Richardson extrapolation and grid convergence index over the three finest runs
// (verification/suite/gci.hpp); the target run (the paper's resolution) must lie within its own
// GCI band about the extrapolated value, and the order must be in [order_min, order_max].
void evaluate_gci(const json& check, const CheckInput& in, json& rec) {
  const auto& selected = in.selected;
  const auto& runs = in.runs;
  const std::string metric = check.value("metric", "");
  const std::string param = check.at("parameter");
  const std::string target = check.at("target");
  std::vector<double> h, v;
  json table = json::array();
  double f_target = NAN, h_target = NAN;
  for (const Run* r : selected) {
    const double val = metric_of(*r, metric);
    const double p = parameter_of(*r, param);
    table.push_back({{"run", r->label}, {"value", val}});
    if (std::isnan(val) || !(p > 0)) continue;
    h.push_back(1.0 / p);
    v.push_back(val);
    if (r->label == target) f_target = val, h_target = 1.0 / p;
  }
  GciResult g;
  if (h.size() >= 3) g = grid_convergence_index(h, v, check.value("safety_factor", 1.25));
  std::vector<double> hs = h;
  std::sort(hs.begin(), hs.end());
  double band = NAN;
  if (hs.size() >= 3 && h_target == hs[0]) band = g.gci_fine;
  if (hs.size() >= 3 && h_target == hs[1]) band = g.gci_medium;
  const double lo = check.value("order_min", 0.0), hi = check.value("order_max", 1e9);
  const bool in_band = std::abs(f_target - g.extrapolated) <= band * std::abs(f_target);
  // "target_within": the target run must also lie within this relative distance of f_ext
  // (C1 at the paper's resolution within 0.5 % of the grid-converged value).
  const double within_rel = check.value("target_within", double(NAN));
  const double distance = std::abs(f_target - g.extrapolated) / std::abs(g.extrapolated);
  const bool close = std::isnan(within_rel) || distance <= within_rel;
  rec["target_distance"] = distance;
  // "also_report": runs outside the fit (e.g. the paper's scheme) and their distance from f_ext.
  for (const auto& other : check.value("also_report", json::array()))
    for (const auto& r : runs)
      if (r.label == other.get<std::string>()) {
        const double val = metric_of(r, metric);
        table.push_back({{"run", r.label}, {"value", val}, {"distance_from_extrapolated", (val - g.extrapolated) / g.extrapolated}});
      }
  rec["value"] = g.order;
  rec["table"] = table;
  rec["extrapolated"] = g.extrapolated;
  rec["gci_fine"] = g.gci_fine;
  rec["gci_target"] = band;
  rec["target"] = target;
  rec["target_value"] = f_target;
  rec["monotone"] = g.monotone;
  rec["reference"] = g.extrapolated;
  rec["reference_source"] = "Richardson extrapolation of the three finest runs";
  rec["tolerance"] = "order in [" + fmt(lo, 3) + ", " + fmt(hi, 3) + "], monotone, " + target + " = " + fmt(f_target, 6) +
                     " within GCI " + fmt(100 * band, 3) + " % of f_ext = " + fmt(g.extrapolated, 6) +
                     " (GCI of the finest " + fmt(100 * g.gci_fine, 3) + " %)" +
                     (std::isnan(within_rel) ? "" : ", and within " + fmt(100 * within_rel, 3) + " % of f_ext (" +
                                                        fmt(100 * distance, 3) + " %)");
  // "gci_max": the target's GCI itself must be below this (S4: 2 % at the middle resolution).
  const double gci_max = check.value("gci_max", double(NAN));
  const bool small = std::isnan(gci_max) || band <= gci_max;
  if (!std::isnan(gci_max)) rec["tolerance"] = rec["tolerance"].get<std::string>() + ", GCI at " + target + " <= " + fmt(100 * gci_max, 3) + " %";
  rec["verdict"] = (g.monotone && g.order >= lo && g.order <= hi && in_band && close && small) ? "PASS" : "FAIL";
}

}  // namespace ibdem::checks
