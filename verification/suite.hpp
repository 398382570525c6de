#pragma once
// The benchmark suite. A benchmark is data (verification/benchmarks/NAME.json): a case, the
// overrides of each labelled variant, the runs of a sweep, the checks with their tolerances and
// reasons, the references with provenance, and the figures. This file turns that data into runs,
// verdicts and results.json; report.cpp turns results into VALIDATION.md.

#include <filesystem>
#include <string>
#include <vector>

#include "verification/json_io.hpp"

namespace ibdem {

struct SuiteOptions {
  std::filesystem::path source_dir;  // repository root (cases, benchmarks, reference_data)
  std::filesystem::path out_dir;
  std::string label = "verification";
  std::vector<std::string> only;
  int threads = 0;  // in all (0: OpenMP's default), shared by the runs in flight
  int jobs = 1;     // runs at once (at most `threads`), from one queue of every benchmark's runs
  bool progress = false;  // progress bars (a terminal)
  bool log_runs = false;  // one line on stderr per finished run, terminal or log file
};

// Runs the selected benchmarks (all their runs from one pool, the longest first, the threads of a
// finished worker handed to the runs still going; runner.hpp run_pool), writes out_dir/results.json, out_dir/VALIDATION.md and the
// figures. Returns the results document; results["passed"] tells whether every check passed.
json run_suite(const SuiteOptions& opt);

// The benchmark documents in source_dir/verification/benchmarks, sorted by their "order" key.
std::vector<json> load_benchmarks(const std::filesystem::path& source_dir);

// Least-squares slope of log(error) against log(h): the observed order of convergence.
double observed_order(const std::vector<double>& h, const std::vector<double>& error);

// Writes VALIDATION.md for a results document (and calls the figure script).
void write_report(const json& results, const std::filesystem::path& out_dir,
                  const std::filesystem::path& source_dir);

}  // namespace ibdem
