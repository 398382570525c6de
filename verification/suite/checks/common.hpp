#pragma once
// What the check evaluators (checks/*.cpp) and the figure data (figures.cpp) share: the values a
// run gives, the runs a check names, the skeleton of a check record, tolerances and fits.

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "verification/run/json_io.hpp"
#include "verification/suite/references.hpp"
#include "verification/suite/suite.hpp"

namespace ibdem::checks {

using Run = BenchmarkRun;

// A number as the records' tolerance texts print it ("n/a" for NAN).
std::string fmt(double v, int prec = 6);

// Least-squares line y = intercept + slope x (Eigen's QR); NAN below two points.
struct LineFit {
  double slope = NAN, intercept = NAN;
};
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y);

// A number of the run's summary at a dotted path; NAN if the run failed or it is no number.
double metric_of(const Run& r, const std::string& path);

// A number of the run's case (after every override) at a dotted path; NAN if it is no number.
double parameter_of(const Run& r, const std::string& path);

// The runs a check names ("runs": a list of labels, in its order), or all ("each" or absent).
std::vector<const Run*> select_runs(const std::vector<Run>& runs, const json& check);

// The column `name` of a run's CSV file (a header line, then numbers); empty if the file or the
// column is missing.
std::vector<double> read_column(const std::filesystem::path& csv, const std::string& name);

// The numbers of an array in a reference_data file: `key` a path "a/b/c" below its "values".
// Throws InputError when there is no array of numbers there.
std::vector<double> reference_array(ReferenceStore& refs, const std::string& file, const std::string& key);

// "abs <= X" or "rel <= X" of a {"abs": X} or {"rel": X} tolerance.
std::string tolerance_text(const json& tol);

// Whether value lies within the tolerance of ref; false if either is NAN.
bool within(double value, double ref, const json& tol);

// The fields every record of a check has: id, type, description, reason, run, gating, claim.
json base_record(const json& check, const std::string& run_label);

// The paper's value of the check ("paper") and, against the record's reference, the paper's error
// and the ratio of ours to it; a paper value that does not resolve leaves its message instead.
void add_paper(json& rec, const json& check, ReferenceStore& refs, const Run& run);

}  // namespace ibdem::checks
