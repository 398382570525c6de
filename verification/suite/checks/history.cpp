// The "history" check: one run's time series against a measured history.

#include <gsl/gsl_interp.h>

#include <algorithm>
#include <memory>

#include "verification/run/errors.hpp"
#include "verification/suite/checks/registry.hpp"

namespace ibdem::checks {

namespace {

// The time at which the reference's second curve ("until": x, y, "below") first falls below the
// level, linearly between its points; +inf if it never does.
double window_end(const json& until, const std::string& file, ReferenceStore& refs) {
  const auto t = reference_array(refs, file, until.at("x").get<std::string>());
  const auto y = reference_array(refs, file, until.at("y").get<std::string>());
  const double level = until.at("below").get<double>();
  for (std::size_t i = 1; i < std::min(t.size(), y.size()); ++i)
    if (y[i] < level && y[i - 1] >= level) return t[i - 1] + (t[i] - t[i - 1]) * (y[i - 1] - level) / (y[i - 1] - y[i]);
  return INFINITY;
}

// The run's series linearly interpolated (GSL) at the times t; NAN outside its time range.
std::vector<double> sampled_at(const std::vector<double>& ts, const std::vector<double>& ys,
                               const std::vector<double>& t) {
  std::vector<double> out(t.size(), NAN);
  if (ts.size() < 2 || ts.size() != ys.size()) return out;
  std::unique_ptr<gsl_interp, decltype(&gsl_interp_free)> in(gsl_interp_alloc(gsl_interp_linear, ts.size()),
                                                             gsl_interp_free);
  std::unique_ptr<gsl_interp_accel, decltype(&gsl_interp_accel_free)> acc(gsl_interp_accel_alloc(),
                                                                          gsl_interp_accel_free);
  if (gsl_interp_init(in.get(), ts.data(), ys.data(), ts.size()) != 0) return out;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= ts.front() && t[i] <= ts.back()) out[i] = gsl_interp_eval(in.get(), ts.data(), ys.data(), t[i], acc.get());
  return out;
}

}  // namespace

// "history": the RMS difference between the run's column ("series": {"x", "y"} of its
// timeseries.csv) and a measured history ("reference": {"data", "x", "y"}: arrays of a
// reference_data file) at the measured times up to the window's end ("until": where a second
// measured curve of the same file first falls below "below"), over the largest |y| measured;
// passes at or below "tolerance": {"rel": X}. A measured time the run did not reach fails it.
bool evaluate_history(const json& check, const Run& r, double, ReferenceStore& refs, json& rec) {
  const json& ref = check.at("reference");
  const std::string file = ref.at("data");
  const auto t = reference_array(refs, file, ref.at("x").get<std::string>());
  const auto y = reference_array(refs, file, ref.at("y").get<std::string>());
  if (t.size() != y.size()) throw InputError("checks." + check.value("id", "?") + ".reference", "x and y differ in length");
  const double end = check.contains("until") ? window_end(check["until"], file, refs) : INFINITY;
  const json& series = check.at("series");
  const auto csv = r.dir / series.value("file", "timeseries.csv");
  const auto sim = sampled_at(read_column(csv, series.value("x", "t")), read_column(csv, series.at("y")), t);
  double peak = 0.0, sum = 0.0, worst = 0.0;
  int used = 0, missing = 0;
  for (double v : y) peak = std::max(peak, std::abs(v));
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] > end) continue;
    if (std::isnan(sim[i])) {
      ++missing;
      continue;
    }
    const double d = sim[i] - y[i];
    sum += d * d, worst = std::max(worst, std::abs(d)), ++used;
  }
  const double rms = used > 0 ? std::sqrt(sum / used) : NAN;
  const double tol = check.at("tolerance").at("rel").get<double>();
  rec["metric"] = series.at("y");
  rec["value"] = rms / peak;
  rec["reference"] = 0.0;
  rec["reference_source"] = refs.file(file).at("source").value("short", file);
  rec["tag"] = refs.file(file).at("tag");
  rec["reference_peak"] = peak;
  rec["rms_difference"] = rms;
  rec["max_difference"] = worst;
  rec["points"] = used;
  rec["window_end"] = std::isfinite(end) ? json(end) : json(nullptr);
  rec["tolerance"] = "RMS difference <= " + fmt(100 * tol, 3) + " % of the measured peak " + fmt(peak, 4) + " over " +
                     std::to_string(used) + " measured points" +
                     (std::isfinite(end) ? " up to t = " + fmt(end, 4) : "") +
                     (missing > 0 ? " (" + std::to_string(missing) + " beyond the run)" : "");
  return used > 0 && missing == 0 && rms / peak <= tol;
}

}  // namespace ibdem::checks
