#pragma once
// The check types of a benchmark ("type" of each entry of "checks"), one file each under
// checks/, registered in one table (registry.cpp): a new type is its file and one row there.
//
// A per-run type ("scalar", "bound", "range", "history") gives one record per selected run; a sweep type
// gives one record ("run": "sweep") over the runs.

#include <map>
#include <string>
#include <vector>

#include "verification/suite/checks/common.hpp"

namespace ibdem::checks {

// What an evaluator sees of a benchmark's runs.
struct CheckInput {
  const std::vector<Run>& runs;             // every run of the benchmark, in its order
  const std::vector<const Run*>& selected;  // the runs the check names (select_runs)
  ReferenceStore& refs;
};

// A per-run type: the run's value v of the check's metric; sets the reference and tolerance of
// the record and returns whether v passes.
using RunCheck = bool (*)(const json& check, const Run& r, double v, ReferenceStore& refs, json& rec);

// A sweep type: fills the record (value, table, reference, tolerance) and sets its verdict.
using SweepCheck = void (*)(const json& check, const CheckInput& in, json& rec);

// The records of one check.
using CheckEvaluator = std::vector<json> (*)(const json& check, const CheckInput& in);

// Every check type by its "type" string.
const std::map<std::string, CheckEvaluator>& check_registry();

// The records of one check of a benchmark; a type outside the registry is an InputError naming
// checks.ID.type and the allowed types.
std::vector<json> evaluate_check(const json& check, const std::vector<Run>& runs, ReferenceStore& refs);

bool evaluate_scalar(const json& check, const Run& r, double v, ReferenceStore& refs, json& rec);
bool evaluate_range(const json& check, const Run& r, double v, ReferenceStore& refs, json& rec);
bool evaluate_bound(const json& check, const Run& r, double v, ReferenceStore& refs, json& rec);
bool evaluate_history(const json& check, const Run& r, double v, ReferenceStore& refs, json& rec);

void evaluate_order(const json& check, const CheckInput& in, json& rec);
void evaluate_gci(const json& check, const CheckInput& in, json& rec);
void evaluate_root(const json& check, const CheckInput& in, json& rec);
void evaluate_relation(const json& check, const CheckInput& in, json& rec);
void evaluate_tune(const json& check, const CheckInput& in, json& rec);
void evaluate_grid_convergence(const json& check, const CheckInput& in, json& rec);
void evaluate_linear_fit(const json& check, const CheckInput& in, json& rec);

}  // namespace ibdem::checks
