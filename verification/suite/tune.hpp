#pragma once
// `ibdem tune`: run one case per value of a numeric key and report how chosen metrics move away
// from a reference run (INTERFACE.md).  The paper's use is the choice of δ_max/R: the stiffest
// run is the reference and the recommendation is the largest value whose metrics stay within
// tolerance of it.  Nothing here knows about contacts: any case, any numeric key, any metric.
//
// A metric is either a dotted path into summary.json ("particles.1.max_reynolds",
// "contacts.0.duration", "metrics.kissing_duration") compared by its relative deviation
// |m − m_ref| / |m_ref|, or "series:COLUMN" (a timeseries.csv column such as x_1), compared by
// the largest deviation from the reference run's curve over their common times, divided by the
// range (max − min) the reference curve spans.  Either may carry its own tolerance, "NAME:TOL".

#include <filesystem>
#include <string>
#include <vector>

#include "verification/run/json_io.hpp"

namespace ibdem {

struct CaseSpec;

struct TuneMetric {
  std::string name;   // as given, without the tolerance
  double tolerance;   // relative
  bool series = false;
  std::string path;   // dotted summary path, or the column for a series metric
};

struct TuneOptions {
  std::filesystem::path case_file;
  std::vector<std::string> overrides;  // --set, applied before the swept key
  std::string param;
  std::vector<double> values;
  std::vector<TuneMetric> metrics;
  double reference_value = 0.0;  // the run the others are compared with
  bool prefer_largest = true;    // recommend the largest (else smallest) value within tolerance
  std::filesystem::path out_dir;
  std::filesystem::path source_dir;  // for the figure script
  int threads = 0;  // total threads (0: all cores), shared by the jobs
  int jobs = 1;     // runs at once
  bool progress = false;
};

// "0.001,0.002" -> numbers; InputError naming --values on anything else.
std::vector<double> parse_value_list(const std::string& text, const std::string& key);
// "metrics.x:0.02" -> {name, 0.02, ...}; default_tolerance when no ":TOL".
TuneMetric parse_tune_metric(const std::string& text, double default_tolerance);

// The analysis on runs that already exist: rows of deviations, the verdict of each value and
// the recommendation.  `summaries` and `series` (timeseries.csv text, may be empty) are per value,
// in the order of `values`; a null summary marks a run that failed (its "error" is in errors).
json tune_analysis(const TuneOptions& opt, const std::vector<json>& summaries,
                   const std::vector<std::string>& series, const std::vector<std::string>& errors);

// Runs everything, writes OUT/tune.json, OUT/TUNE.md and OUT/figures/, returns the exit code:
// 0 if some value other than the reference meets every tolerance, 1 if none does.
// run_tune() is tune_cases(), the runs in one local pool, and write_tune().
int run_tune(const TuneOptions& opt);

// The validated case of every value, in the order of opt.values; a bad value or a --reference
// that is not among them is an InputError before anything runs.
std::vector<CaseSpec> tune_cases(const TuneOptions& opt);
// The run of value i: its label and directory name under OUT/runs ("KEY=VALUE", made safe).
std::string tune_run_label(const TuneOptions& opt, std::size_t i);
// A run directory's timeseries.csv ("" if there is none).
std::string read_series(const std::filesystem::path& run_dir);

// The finished runs of a sweep, per value in the order of opt.values: summary (null if the run
// failed), timeseries.csv text and error message.
struct TuneRuns {
  std::vector<json> summaries;
  std::vector<std::string> series, errors;
};
// Writes OUT/tune.json (with `performance` under that key), OUT/TUNE.md (its last section,
// Performance, is `performance_text`) and the figures; returns the exit code as run_tune().
int write_tune(const TuneOptions& opt, const TuneRuns& runs, const json& performance,
               const std::string& performance_text);

// The Markdown section of a tune analysis (also embedded in the validation report).
std::string tune_markdown(const json& analysis, const std::string& figure_dir);

}  // namespace ibdem
