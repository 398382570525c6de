#pragma once
// Runs one case and writes DIR/summary.json and DIR/timeseries.csv (INTERFACE.md).

#include <filesystem>
#include <string>
#include <vector>

#include "verification/case.hpp"
#include "verification/json_io.hpp"

namespace ibdem {

struct RunOptions {
  std::filesystem::path out_dir;  // where summary.json and timeseries.csv go
  int threads = 0;                // 0: leave OpenMP's default
  bool progress = false;          // draw a progress bar on stderr
};

struct TimeSeries {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::string to_csv() const;
};

struct RunOutput {
  json summary;
  TimeSeries series;
};

// The simulation kinds; each fills summary (without "performance") and series.
RunOutput run_dry(const CaseSpec& c, class Progress& progress);
RunOutput run_fluid(const CaseSpec& c, class Progress& progress);

// Runs the case, adds the performance section, writes both files atomically and returns the
// summary. Throws InputError or Divergence; on either, nothing is written.
json run_case(const CaseSpec& c, const RunOptions& opt);

}  // namespace ibdem
