// The "scalar" check: one run's value against a reference.

#include "verification/suite/checks/registry.hpp"

namespace ibdem::checks {

// "scalar": the run's value against a reference, within a tolerance.
bool evaluate_scalar(const json& check, const Run& r, double v, ReferenceStore& refs, json& rec) {
  const auto ref = refs.resolve(check.at("reference"), r.case_doc, r.label);
  rec["reference"] = ref.value;
  rec["reference_source"] = ref.source;
  rec["tag"] = ref.tag;
  const json& tol = check.at("tolerance");
  rec["tolerance"] = tolerance_text(tol);
  rec["error"] = std::abs(v - ref.value);
  if (ref.value != 0.0) rec["relative_error"] = std::abs(v - ref.value) / std::abs(ref.value);
  return within(v, ref.value, tol);
}

}  // namespace ibdem::checks
