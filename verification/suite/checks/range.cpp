// The "range" check: one run's value inside a published range.

#include "verification/suite/checks/registry.hpp"

namespace ibdem::checks {

// "range": a published range (both ends from reference data, e.g. the spread between methods).
bool evaluate_range(const json& check, const Run& r, double v, ReferenceStore& refs, json& rec) {
  const auto lo = refs.resolve(check.at("low"), r.case_doc, r.label);
  const auto hi = refs.resolve(check.at("high"), r.case_doc, r.label);
  rec["reference"] = 0.5 * (lo.value + hi.value);
  rec["reference_source"] = lo.source;
  rec["tag"] = lo.tag;
  rec["tolerance"] = "in [" + fmt(lo.value, 4) + ", " + fmt(hi.value, 4) + "]";
  return v >= lo.value && v <= hi.value;
}

}  // namespace ibdem::checks
