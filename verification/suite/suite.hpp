#pragma once
// verification/suite: many runs and their verdicts: benchmarks, checks, the pool, tune, plans
// for a cluster, GCI, references and the Markdown report.
//
// The benchmark suite. A benchmark is data (verification/benchmarks/NAME.json): a case, the
// overrides of each labelled variant, the runs of a sweep, the checks with their tolerances and
// reasons, the references with provenance, and the figures. This file turns that data into runs,
// verdicts and results.json; report.cpp turns results into VALIDATION.md.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "verification/run/json_io.hpp"
#include "verification/suite/baseline.hpp"
#include "verification/suite/references.hpp"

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
  BaselineOptions baseline;  // what changed since it, at the top of VALIDATION.md (none: no section)
};

// Runs the selected benchmarks (all their runs from one pool, the longest first, the threads of a
// finished worker handed to the runs still going; runner.hpp run_pool), writes out_dir/results.json, out_dir/VALIDATION.md and the
// figures. Returns the results document; results["passed"] tells whether every check passed.
json run_suite(const SuiteOptions& opt);

// The benchmark documents in source_dir/verification/benchmarks, sorted by their "order" key.
std::vector<json> load_benchmarks(const std::filesystem::path& source_dir);

// Refuses a benchmark document whose checks are malformed where the suite cannot guess: a check
// marked "expect": "disagree" (a known disagreement, BENCHMARKS.md) must be a claim of the paper
// ("claim") and carry a non-empty "finding". Throws InputError naming the benchmark and check.
void validate_benchmark(const json& bench);

// A run of a benchmark as its checks and figures see it.
struct BenchmarkRun {
  std::string label;
  json set;       // the overrides of this run
  json case_doc;  // the case after every override
  json summary;   // null if the run failed
  std::string error;
  std::filesystem::path dir;
};

// The check records of a benchmark under `label` for its finished runs (the "checks" array of
// results.json). A known disagreement reads XFAIL when its check fails and XPASS when it passes;
// `passed` is cleared by a gating record that is neither PASS nor XFAIL, and by a failed run.
json evaluate_checks(const json& bench, const std::vector<BenchmarkRun>& runs, const std::string& label,
                     ReferenceStore& refs, bool& passed);

// Check records by verdict: {"pass", "fail", "informative", "xfail", "xpass", "xpass_informative"}.
// A known disagreement counts as xfail or xpass whether it gates or not, and an xpass that does
// not gate (it fails nothing) as xpass_informative too; any other record that does not gate
// counts as informative.
json verdict_counts(const json& checks);

// verdict_counts over every benchmark of a results document.
json total_verdict_counts(const json& results);

// The counts as the report's verdict line and the last line of verify and collect say them:
// "137 passed, 0 failed, 85 informative (reported, not gated), ...".
std::string verdict_counts_text(const json& counts);

struct CaseSpec;

// The benchmark names that --only selects in `all`: each entry an id (D1) or a name, in any
// case; an entry that is neither is an InputError naming the allowed ids and names. Empty: all.
std::vector<std::string> selected_benchmarks(const std::vector<json>& all, const std::vector<std::string>& only);

// What `ibdem verify --list` prints: every benchmark (those of opt.only if given) in the suite's
// order with, for each label it declares, its runs, the runs whose case is refused and the
// estimated work of the others (estimated_work, the pool's ordering: node updates; dry runs DEM
// steps x particles). Expands the runs and parses their cases; runs nothing.
struct BenchmarkListing {
  struct Label {
    std::string label;
    int runs = 0;
    int refused = 0;
    double work = 0.0;
  };
  std::string id, name;
  std::vector<Label> labels;
};
std::vector<BenchmarkListing> list_benchmarks(const SuiteOptions& opt);

// The selected benchmarks expanded into their runs before anything runs: what `ibdem verify`
// runs in its pool, what `verify --plan` writes out as jobs and what `ibdem collect` fills in
// from the finished jobs. run_suite() is construction, run_local() and finish().
class SuiteRuns {
 public:
  // Loads the benchmarks of opt.source_dir, refuses an --only that names none (InputError) and
  // expands the selected ones under opt.label; a run whose overrides or case are invalid gets
  // its error ("bad input: ...") and no case.
  explicit SuiteRuns(const SuiteOptions& opt);
  ~SuiteRuns();
  SuiteRuns(const SuiteRuns&) = delete;
  SuiteRuns& operator=(const SuiteRuns&) = delete;

  struct Entry {
    std::string benchmark;
    BenchmarkRun* run;     // set run->summary or run->error; run->dir is where its files belong
    const CaseSpec* spec;  // nullptr for a run refused while expanding
  };
  // Every run, benchmark by benchmark in the suite's order, each benchmark's runs in its order.
  std::vector<Entry> entries();
  // Runs every run that has a case, all from one local pool (opt.jobs, opt.threads).
  void run_local();
  // Evaluates checks and figures of the finished runs, writes out_dir/results.json,
  // VALIDATION.md and the figures; meta.wall_seconds is `wall_seconds` if >= 0, else the time
  // since construction. With opt.baseline: meta.baseline and the section of the changes.
  json finish(double wall_seconds = -1.0);

 private:
  struct State;
  std::unique_ptr<State> s_;
};

// What results.json records of the build and machine ("meta"): version, commit and whether the
// source tree is clean, compiler, build type and flags, threads, machine, cores, date, label.
json run_metadata(const SuiteOptions& opt);

// Least-squares slope of log(error) against log(h): the observed order of convergence.
double observed_order(const std::vector<double>& h, const std::vector<double>& error);

// Writes VALIDATION.md for a results document (and calls the figure script); `changes` (the
// section of comparison_markdown, or "") goes right after the verdict line.
void write_report(const json& results, const std::filesystem::path& out_dir,
                  const std::filesystem::path& source_dir, const std::string& changes = "");

}  // namespace ibdem
