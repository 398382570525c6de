#pragma once
// What changed since a baseline: two results documents (results.json of `ibdem verify` or
// `ibdem collect`) compared benchmark by benchmark. Used by `verify --baseline`, `collect
// --baseline` (the "Changes since the baseline" section of VALIDATION.md, meta.baseline of
// results.json) and `ibdem compare` (the same section on stdout).
//
// Runs are matched by benchmark name and run label, checks by benchmark, check id and run label.
// A run's metrics are the numeric leaves of its summary (dotted paths, array indices included;
// a NaN, written as null, is a value too) except anything under "performance": timings never
// move. A check's value is its record's "value".

#include <filesystem>
#include <string>
#include <vector>

#include "verification/run/json_io.hpp"

namespace ibdem {

// The version of the results.json layout (meta.schema_version); a document without the key is
// version 1, a document of another version is refused.
inline constexpr int results_schema_version = 1;

// A value moves when |new - old| > moved * |old| (any change from 0 moves).
inline constexpr double default_moved_threshold = 1e-9;

// Reads a results document: an InputError naming the file if it is missing or unreadable, is not
// JSON, is no results document (no "meta" object and "benchmarks" array), or has another
// schema version.
json read_results_file(const std::filesystem::path& path);

struct BaselineComparison {
  struct Verdict {
    std::string benchmark, check, run, before, after;
    json value_before, value_after;
    bool gating = true;
  };
  struct Moved {
    std::string benchmark, run, what;  // what: a summary path, or "check ID"
    json before, after;
  };
  // A benchmark, run, check or metric in one document only; `what` names it within the benchmark
  // ("" for the benchmark itself).
  struct OneSided {
    std::string kind;  // "benchmark", "run", "check", "metric"
    std::string benchmark, what;
  };
  double moved_threshold = default_moved_threshold;
  std::vector<Verdict> worse;   // PASS -> FAIL first, then by how much worse
  std::vector<Verdict> better;  // most improved first
  std::vector<Moved> moved;     // benchmark by benchmark in the current document's order
  std::vector<OneSided> added, removed;
  int checks_compared = 0, values_compared = 0;

  bool worsened() const { return !worse.empty(); }
  // {"checks_compared", "values_compared", "verdicts_worse", "verdicts_better", "values_moved",
  //  "added": {kind: n}, "removed": {kind: n}}
  json counts() const;
};

BaselineComparison compare_results(const json& baseline, const json& current,
                                   double moved = default_moved_threshold);

// Where the baseline came from, for the section's first line and meta.baseline: its path, and
// the commit and label of its meta.
json baseline_origin(const std::filesystem::path& path, const json& baseline);

// The Markdown section "## Changes since the baseline": the verdicts that changed (worst first),
// the values that moved (a table per benchmark), what was added or removed; one line if nothing.
std::string comparison_markdown(const BaselineComparison& c, const json& origin);

// The baseline of `verify --baseline` and `collect --baseline`.
struct BaselineOptions {
  std::filesystem::path path;  // as given
  json doc;                    // read_results_file(path); null: no baseline
  double moved = default_moved_threshold;
};

// With a baseline: compares `results` with it, records meta.baseline (its origin, the threshold
// and the counts) and returns the Markdown section; without one returns "".
std::string apply_baseline(json& results, const BaselineOptions& baseline);

// Parses the value of --moved: a number >= 0 (InputError otherwise).
double parse_moved_threshold(const std::string& text);

}  // namespace ibdem
