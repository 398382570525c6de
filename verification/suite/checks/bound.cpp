// The "bound" check: one run's value between optional limits.

#include "verification/suite/checks/registry.hpp"

namespace ibdem::checks {

// "bound": a finite value below "max" and above "min" (either optional).
bool evaluate_bound(const json& check, const Run&, double v, ReferenceStore&, json& rec) {
  std::string text;
  bool pass = !std::isnan(v);
  if (check.contains("max")) {
    pass = pass && v <= check["max"].get<double>();
    text = "<= " + fmt(check["max"].get<double>(), 4);
  }
  if (check.contains("min")) {
    pass = pass && v >= check["min"].get<double>();
    text += (text.empty() ? ">= " : ", >= ") + fmt(check["min"].get<double>(), 4);
  }
  rec["tolerance"] = text;
  return pass;
}

}  // namespace ibdem::checks
