// The "order" check: the observed order of convergence of a sweep.

#include "verification/suite/checks/registry.hpp"

namespace ibdem::checks {

// "order": the observed order of convergence, the least-squares slope of log error against log h
// (h the parameter or its inverse), at least "min".
void evaluate_order(const json& check, const CheckInput& in, json& rec) {
  const auto& selected = in.selected;
  ReferenceStore& refs = in.refs;
  const std::string metric = check.value("metric", "");
  const std::string param = check.at("parameter");
  const bool inverse = check.value("spacing", "inverse") == "inverse";
  std::vector<double> h, e;
  json table = json::array();
  bool complete = true;
  for (const Run* r : selected) {
    double v = metric_of(*r, metric);
    if (check.contains("reference")) v = std::abs(v - refs.resolve(check["reference"], r->case_doc, r->label).value);
    const double p = parameter_of(*r, param);
    const double hh = inverse ? 1.0 / p : p;
    if (!(v > 0) || !(hh > 0)) complete = false;
    table.push_back({{"run", r->label}, {"parameter", p}, {"h", hh}, {"error", v}});
    h.push_back(hh);
    e.push_back(v);
  }
  for (std::size_t i = 1; i < table.size(); ++i)
    table[i]["local_order"] = std::log(e[i - 1] / e[i]) / std::log(h[i - 1] / h[i]);
  const double order = complete ? observed_order(h, e) : NAN;
  rec["value"] = order;
  rec["table"] = table;
  rec["parameter"] = param;
  rec["tolerance"] = ">= " + fmt(check.at("min").get<double>(), 3);
  rec["reference"] = check["min"];
  rec["reference_source"] = "required observed order";
  rec["verdict"] = (complete && order >= check["min"].get<double>()) ? "PASS" : "FAIL";
}

}  // namespace ibdem::checks
