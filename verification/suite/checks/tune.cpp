// The "tune" check: the tuning study of `ibdem tune` on the runs of a sweep.

#include <fstream>
#include <sstream>

#include "verification/suite/checks/registry.hpp"
#include "verification/suite/tune.hpp"

namespace ibdem::checks {

namespace {

// The tuning study of `ibdem tune` (verification/suite/tune.hpp) on the runs of a "tune" check.
json tune_study(const json& check, const std::vector<const Run*>& selected, TuneOptions& t) {
  t.param = check.at("parameter");
  t.prefer_largest = check.value("prefer", "largest") == "largest";
  for (const auto& m : check.at("metrics")) t.metrics.push_back(parse_tune_metric(m.get<std::string>(), check.value("tolerance", 0.01)));
  std::vector<json> summaries;
  std::vector<std::string> series, errors;
  for (const Run* r : selected) {
    t.values.push_back(parameter_of(*r, t.param));
    summaries.push_back(r->summary);
    errors.push_back(r->error);
    std::ifstream in(r->dir / "timeseries.csv");
    std::stringstream buf;
    buf << in.rdbuf();
    series.push_back(buf.str());
  }
  t.reference_value = check.contains("reference_value") ? check["reference_value"].get<double>() : t.values.front();
  return tune_analysis(t, summaries, series, errors);
}

}  // namespace

// "tune": each run's deviation from the reference run for the chosen metrics and the recommended
// value.  The check passes if the value named by "expect_within" (a claim, e.g. the paper's
// choice) is within tolerance, or with "expect_all" every run.
void evaluate_tune(const json& check, const CheckInput& in, json& rec) {
  TuneOptions t;
  const json a = tune_study(check, in.selected, t);
  rec["tune"] = a;
  rec["value"] = a["recommendation"];
  rec["reference"] = t.reference_value;
  rec["reference_source"] = "reference run " + t.param + " = " + fmt(t.reference_value, 4);
  bool pass = a["recommendation"].is_number();
  if (check.value("expect_all", false)) {
    // The claim that the swept parameter does not matter: every run within tolerance.
    pass = true;
    for (const auto& row : a["rows"]) pass = pass && row["within_tolerance"].get<bool>();
    rec["tolerance"] = "every run within tolerance of the reference";
  } else if (check.contains("expect_within")) {
    const double want = check["expect_within"].get<double>();
    bool found = false;
    for (const auto& row : a["rows"])
      if (row["value"].get<double>() == want) found = row["within_tolerance"].get<bool>();
    pass = found;
    rec["tolerance"] = t.param + " = " + fmt(want, 4) + " within tolerance of the reference";
  } else {
    rec["tolerance"] = "some value within tolerance";
  }
  rec["claim"] = check.value("claim", "");
  rec["verdict"] = pass ? "PASS" : "FAIL";
}

}  // namespace ibdem::checks
