#include "verification/runner.hpp"

#include <omp.h>

#include <chrono>
#include <cstdio>
#include <sstream>

#include "verification/progress.hpp"

namespace ibdem {

std::string TimeSeries::to_csv() const {
  std::ostringstream out;
  for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
  out << '\n';
  char buf[32];
  for (const auto& row : rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%.10g", row[i]);
      out << (i ? "," : "") << buf;
    }
    out << '\n';
  }
  return out.str();
}

json run_case(const CaseSpec& c, const RunOptions& opt) {
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  Progress progress(opt.progress, c.run.end_time, c.name);
  const auto start = std::chrono::steady_clock::now();
  RunOutput out = c.dry() ? run_dry(c, progress) : run_fluid(c, progress);
  progress.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  json& s = out.summary;
  s["case"] = c.name;
  if (!s.contains("status")) s["status"] = "ok";
  json perf = s.value("performance", json::object());
  perf["wall_seconds"] = wall;
  perf["threads"] = omp_get_max_threads();
  if (s.contains("lattice") && s["lattice"].contains("nx")) {
    const double cells = s["lattice"]["nx"].get<double>() * s["lattice"]["ny"].get<double>();
    perf["mlups"] = wall > 0 ? cells * s["lattice"]["steps"].get<double>() / wall / 1e6 : 0.0;
  } else {
    perf["mlups"] = nullptr;
  }
  s["performance"] = perf;

  write_file_atomic(opt.out_dir / "timeseries.csv", out.series.to_csv());
  write_file_atomic(opt.out_dir / "summary.json", s.dump(2) + "\n");
  return s;
}

}  // namespace ibdem
