// The check records of a benchmark: which checks a label evaluates, where they gate, the known
// disagreements (XFAIL, XPASS), and the records counted by verdict.

#include <algorithm>

#include "verification/run/errors.hpp"
#include "verification/suite/checks/registry.hpp"
#include "verification/suite/suite.hpp"

namespace ibdem {

namespace {

// A known disagreement (BENCHMARKS.md "Known disagreements"): the check's verdict on its merits
// becomes XFAIL (it fails, as the finding says) or XPASS (it passes: strict, like pytest's
// xfail(strict=True), the run fails so that the finding is re-examined).
void apply_expectation(json& rec, const json& check) {
  if (check.value("expect", "") != "disagree") return;
  rec["expect"] = "disagree";
  rec["finding"] = check.at("finding");
  rec["verdict_on_merits"] = rec["verdict"];
  rec["verdict"] = rec["verdict"] == "PASS" ? "XPASS" : "XFAIL";
}

}  // namespace

json verdict_counts(const json& checks) {
  json n = {{"pass", 0}, {"fail", 0}, {"informative", 0}, {"xfail", 0}, {"xpass", 0}, {"xpass_informative", 0}};
  for (const auto& c : checks) {
    const std::string v = c["verdict"];
    const bool gating = c["gating"].get<bool>();
    const char* key = v == "XFAIL" ? "xfail" : v == "XPASS" ? "xpass" : !gating ? "informative" : v == "PASS" ? "pass" : "fail";
    n[key] = n[key].get<int>() + 1;
    // An XPASS where the check does not gate is reported, and fails nothing.
    if (v == "XPASS" && !gating) n["xpass_informative"] = n["xpass_informative"].get<int>() + 1;
  }
  return n;
}

void validate_benchmark(const json& bench) {
  const std::string name = bench.value("name", "?");
  for (const auto& check : bench.value("checks", json::array())) {
    if (!check.contains("expect")) continue;
    const std::string key = "benchmark " + name + ": checks." + check.value("id", "?");
    if (check["expect"] != "disagree")
      throw InputError(key + ".expect", "is " + check["expect"].dump() + ", allowed: \"disagree\"");
    // Only a claim of the paper may be a known disagreement, never an analytical or published value.
    if (check.value("claim", "").empty())
      throw InputError(key + ".expect", "\"disagree\" is allowed only on a claim of the paper (a check with \"claim\")");
    const json* finding = check.contains("finding") ? &check["finding"] : nullptr;
    if (!finding || !finding->is_string() || finding->get<std::string>().empty())
      throw InputError(key + ".finding",
                       "missing: a check with \"expect\": \"disagree\" must say what was measured, why it differs "
                       "and where the evidence is");
  }
}

json evaluate_checks(const json& bench, const std::vector<BenchmarkRun>& runs, const std::string& label,
                     ReferenceStore& refs, bool& passed) {
  json checks = json::array();
  for (const auto& check : bench.value("checks", json::array())) {
    if (check.contains("labels")) {
      const auto& ls = check["labels"];
      if (std::find(ls.begin(), ls.end(), label) == ls.end()) continue;
    }
    for (auto& rec : checks::evaluate_check(check, runs, refs)) {
      // A claim made at the paper's set-up gates only under the labels that run that set-up
      // ("gating_labels"); under the others it is evaluated and reported, not gated.
      if (check.contains("gating_labels")) {
        const auto& gl = check["gating_labels"];
        if (std::find(gl.begin(), gl.end(), label) == gl.end()) {
          rec["gating"] = false;
          rec["gating_note"] = "gates under " + gl.dump() + " only";
        }
      }
      apply_expectation(rec, check);
      if (rec["gating"].get<bool>() && rec["verdict"] != "PASS" && rec["verdict"] != "XFAIL") passed = false;
      checks.push_back(rec);
    }
  }
  for (const auto& r : runs)
    if (!r.error.empty()) passed = false;
  return checks;
}

}  // namespace ibdem
