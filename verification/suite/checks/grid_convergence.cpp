// The "grid_convergence" check: monotone convergence or a small GCI of the target run.

#include <algorithm>

#include "verification/suite/gci.hpp"
#include "verification/suite/checks/registry.hpp"

namespace ibdem::checks {

// "grid_convergence": event times and the like on three or more grids converge if they change
// monotonically with the grid, or if the GCI of the target run (from the target and its
// coarser and finer neighbours; of the two coarser if it is the finest) is below gci_max.
void evaluate_grid_convergence(const json& check, const CheckInput& in, json& rec) {
  const auto& selected = in.selected;
  const std::string metric = check.value("metric", "");
  const std::string param = check.at("parameter");
  const std::string target = check.at("target");
  const double gci_max = check.at("gci_max").get<double>();
  std::vector<std::pair<double, double>> nv;  // (parameter, value), finite values only
  json table = json::array();
  bool complete = !selected.empty();
  for (const Run* r : selected) {
    const double val = metric_of(*r, metric), p = parameter_of(*r, param);
    table.push_back({{"run", r->label}, {"value", val}});
    if (std::isnan(val) || !(p > 0)) complete = false;
    else nv.emplace_back(p, val);
  }
  std::sort(nv.begin(), nv.end());
  bool monotone = complete && nv.size() >= 3;
  for (std::size_t i = 2; monotone && i < nv.size(); ++i)
    monotone = (nv[i].second - nv[i - 1].second) * (nv[i - 1].second - nv[i - 2].second) > 0;
  double p_target = NAN;
  for (const Run* r : selected)
    if (r->label == target) p_target = parameter_of(*r, param);
  std::size_t k = nv.size();
  for (std::size_t i = 0; i < nv.size(); ++i)
    if (nv[i].first == p_target) k = i;
  GciResult g;
  double gci = NAN;
  if (complete && nv.size() >= 3 && k < nv.size()) {
    const std::size_t mid = std::clamp<std::size_t>(k, 1, nv.size() - 2);
    std::vector<double> h, f;
    for (std::size_t i = mid - 1; i <= mid + 1; ++i) h.push_back(1.0 / nv[i].first), f.push_back(nv[i].second);
    g = grid_convergence_index(h, f, check.value("safety_factor", 1.25));
    gci = k == mid ? g.gci_medium : g.gci_fine;
  }
  rec["value"] = gci;
  rec["table"] = table;
  rec["parameter"] = param;
  rec["monotone"] = monotone;
  rec["order"] = g.order;
  rec["extrapolated"] = g.extrapolated;
  rec["gci_target"] = gci;
  rec["reference"] = gci_max;
  rec["reference_source"] = "largest admitted GCI of " + target;
  rec["tolerance"] = "monotone in " + param + " (" + (monotone ? "yes" : "no") + ") or GCI of " + target + " < " +
                     fmt(100 * gci_max, 3) + " % (GCI " + fmt(100 * gci, 3) + " %, observed order " + fmt(g.order, 3) +
                     ", f_ext = " + fmt(g.extrapolated, 6) + ")";
  rec["verdict"] = (monotone || (complete && gci < gci_max)) ? "PASS" : "FAIL";
}

}  // namespace ibdem::checks
