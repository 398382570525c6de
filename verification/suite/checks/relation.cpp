// The "relation" check: the runs' values increase, decrease or stay constant.

#include <algorithm>

#include "verification/run/errors.hpp"
#include "verification/suite/checks/registry.hpp"

namespace ibdem::checks {

// "relation": the values of the runs, in their order, increase, decrease or stay constant
// (within a relative tolerance for the non-strict relations); or, "closer", of three runs
// (reference, candidate, alternative), the candidate is closer to the reference than the
// alternative is (its value: the candidate's distance over the alternative's).
void evaluate_relation(const json& check, const CheckInput& in, json& rec) {
  const auto& selected = in.selected;
  const std::string metric = check.value("metric", "");
  const std::string rel = check.at("relation");
  std::vector<double> v;
  json table = json::array();
  for (const Run* r : selected) {
    v.push_back(metric_of(*r, metric));
    table.push_back({{"run", r->label}, {"value", v.back()}});
  }
  bool pass = !v.empty() && std::none_of(v.begin(), v.end(), [](double x) { return std::isnan(x); });
  const double tol = check.contains("tolerance") ? check["tolerance"].value("rel", 0.0) : 0.0;
  if (rel == "closer") {
    if (v.size() != 3)
      throw InputError("checks." + check["id"].get<std::string>() + ".runs",
                       "a \"closer\" relation needs three runs (reference, candidate, alternative), has " +
                           std::to_string(v.size()));
    const double candidate = std::abs(v[1] - v[0]), alternative = std::abs(v[2] - v[0]);
    rec["value"] = candidate / alternative;
    rec["table"] = table;
    rec["relation"] = rel;
    rec["tolerance"] = "closer to " + selected[0]->label + " than " + selected[2]->label;
    rec["verdict"] = pass && candidate < alternative ? "PASS" : "FAIL";
    rec["claim"] = check.value("claim", "");
    return;
  }
  for (std::size_t i = 1; pass && i < v.size(); ++i) {
    if (rel == "increasing") pass = v[i] > v[i - 1];
    else if (rel == "non_decreasing") pass = v[i] >= v[i - 1] * (1 - tol);
    else if (rel == "decreasing") pass = v[i] < v[i - 1];
    else if (rel == "non_increasing") pass = v[i] <= v[i - 1] * (1 + tol);
    else if (rel == "constant") pass = std::abs(v[i] - v[0]) <= tol * std::abs(v[0]);
    else throw InputError("checks." + check["id"].get<std::string>() + ".relation",
                          "is \"" + rel + "\", allowed: increasing, non_decreasing, decreasing, non_increasing, constant, closer");
  }
  double spread = 0.0;
  for (double x : v) spread = std::max(spread, v.empty() || v[0] == 0 ? 0.0 : std::abs(x - v[0]) / std::abs(v[0]));
  rec["value"] = spread;
  rec["table"] = table;
  rec["relation"] = rel;
  rec["tolerance"] = rel + (tol > 0 ? " (rel " + fmt(tol, 3) + ")" : "");
  rec["verdict"] = pass ? "PASS" : "FAIL";
  rec["claim"] = check.value("claim", "");
}

}  // namespace ibdem::checks
