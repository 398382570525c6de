// The table of check types and the dispatch of a check to its evaluator.

#include "verification/suite/checks/registry.hpp"

#include "verification/run/errors.hpp"

namespace ibdem::checks {

namespace {

// The record of a per-run check on one run.
template <RunCheck evaluate>
json run_record(const json& check, const Run& r, ReferenceStore& refs) {
  const std::string metric = check.value("metric", "");
  json rec = base_record(check, r.label);
  const double v = metric_of(r, metric);
  rec["metric"] = metric;
  rec["value"] = v;
  const bool pass = evaluate(check, r, v, refs, rec);
  if (!r.error.empty()) rec["note"] = r.error;
  add_paper(rec, check, refs, r);
  rec["verdict"] = pass ? "PASS" : "FAIL";
  return rec;
}

template <RunCheck evaluate>
std::vector<json> each_run(const json& check, const CheckInput& in) {
  std::vector<json> records;
  for (const Run* r : in.selected) records.push_back(run_record<evaluate>(check, *r, in.refs));
  return records;
}

template <SweepCheck evaluate>
std::vector<json> one_sweep(const json& check, const CheckInput& in) {
  json rec = base_record(check, "sweep");
  rec["metric"] = check.value("metric", "");
  evaluate(check, in, rec);
  return {rec};
}

}  // namespace

const std::map<std::string, CheckEvaluator>& check_registry() {
  static const std::map<std::string, CheckEvaluator> reg = {
      {"scalar", each_run<evaluate_scalar>},
      {"bound", each_run<evaluate_bound>},
      {"range", each_run<evaluate_range>},
      {"history", each_run<evaluate_history>},
      {"order", one_sweep<evaluate_order>},
      {"relation", one_sweep<evaluate_relation>},
      {"tune", one_sweep<evaluate_tune>},
      {"gci", one_sweep<evaluate_gci>},
      {"root", one_sweep<evaluate_root>},
      {"grid_convergence", one_sweep<evaluate_grid_convergence>},
      {"linear_fit", one_sweep<evaluate_linear_fit>},
  };
  return reg;
}

std::vector<json> evaluate_check(const json& check, const std::vector<Run>& runs, ReferenceStore& refs) {
  const std::string type = check.value("type", "scalar");
  const auto& reg = check_registry();
  const auto it = reg.find(type);
  if (it == reg.end()) {
    std::string allowed;
    for (const auto& [name, fn] : reg) allowed += (allowed.empty() ? "" : ", ") + name;
    throw InputError("checks." + check.value("id", "?") + ".type", "is \"" + type + "\", allowed: " + allowed);
  }
  const auto selected = select_runs(runs, check);
  return it->second(check, CheckInput{runs, selected, refs});
}

}  // namespace ibdem::checks
