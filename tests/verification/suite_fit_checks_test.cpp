// The check types "linear_fit" and "grid_convergence" of verification/suite/suite.cpp, on dry
// head-on collisions whose contact duration is known in closed form: with e_n = 1 the linear
// spring is set so that the peak overlap at the calibration speed U_0 is delta_max, so
// T_c = pi delta_max / U_0 = pi R (delta_max/R) / U_0 (METHOD.md §4; R = 10 in dry_head_on).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <numbers>

#include "tests/verification/cli_process.hpp"
#include "verification/suite/suite.hpp"

namespace ibdem::test {
namespace {

// Runs one benchmark (text) of a source tree of its own, with the real cases and reference data,
// without figures; returns its results.
json run_benchmark(const std::string& text) {
  TempDir src, out;
  const fs::path real = IBDEM_SOURCE_DIR;
  fs::create_directories(src / "verification" / "benchmarks");
  fs::create_directory_symlink(real / "verification" / "cases", src / "verification" / "cases");
  fs::create_directory_symlink(real / "reference_data", src / "reference_data");
  write_text(src / "verification" / "benchmarks" / "fit.json", text);
  const char* old = std::getenv("IBDEM_PYTHON");
  const std::string saved = old ? old : "";
  ::setenv("IBDEM_PYTHON", "", 1);
  ibdem::SuiteOptions opt;
  opt.source_dir = src.path();
  opt.out_dir = out.path();
  opt.threads = 1;
  const json r = ibdem::run_suite(opt);
  if (old) ::setenv("IBDEM_PYTHON", saved.c_str(), 1);
  else ::unsetenv("IBDEM_PYTHON");
  return r["benchmarks"][0];
}

const json* check(const json& bench, const std::string& id) {
  for (const auto& c : bench["checks"])
    if (c["id"] == id) return &c;
  return nullptr;
}

constexpr double kR = 10.0, kU0 = 0.1;

TEST(LinearFitCheck, AnExactLineHasRSquaredOneAndItsSlope) {
  // T_c against delta_max/R on a linear axis: slope pi R / U_0, intercept 0.
  const json b = run_benchmark(R"json({
    "name": "fit", "id": "T1", "order": 1, "case": "dry_head_on.json",
    "variants": { "verification": { "sweep": { "key": "contact.delta_max_over_radius", "values": [0.001, 0.002, 0.004, 0.008] } } },
    "checks": [
      { "id": "line", "type": "linear_fit", "metric": "dem.pair_0_1.contact_duration",
        "parameter": "contact.delta_max_over_radius", "x_scale": "linear", "min_r2": 0.999, "slope_min": 0 } ] })json");
  const json* c = check(b, "line");
  ASSERT_NE(c, nullptr) << b.dump(1);
  EXPECT_EQ((*c)["verdict"], "PASS");
  EXPECT_NEAR((*c)["r2"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR((*c)["slope"].get<double>(), std::numbers::pi * kR / kU0, 1e-9 * std::numbers::pi * kR / kU0);
  EXPECT_NEAR((*c)["intercept"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR((*c)["growth_rate"].get<double>(), kU0 / (std::numbers::pi * kR), 1e-12);
  ASSERT_EQ((*c)["table"].size(), 4u);
  EXPECT_NEAR((*c)["table"][2]["fitted"].get<double>(), std::numbers::pi * kR * 0.004 / kU0, 1e-9);
}

TEST(LinearFitCheck, AnExponentialAgainstTheLogIsNotALine) {
  // T_c = c q for q = 1, 2, 4, 8 (x 0.001) against ln q: y = c 2^k at equally spaced x = k ln 2,
  // whose least-squares line has R^2 = 11.5^2 / (5 x 28.75) = 0.92 and slope 2.3 c/ln 2 (c the
  // value at q = 0.001): below 0.95, the check fails.  Here x is a run metric (x_metric).
  const json b = run_benchmark(R"json({
    "name": "fit", "id": "T1", "order": 1, "case": "dry_head_on.json",
    "variants": { "verification": { "sweep": { "key": "contact.delta_max_over_radius", "values": [0.001, 0.002, 0.004, 0.008] } } },
    "checks": [
      { "id": "log", "type": "linear_fit", "metric": "dem.pair_0_1.contact_duration",
        "x_metric": "dem.pair_0_1.contact_duration", "min_r2": 0.95 },
      { "id": "log_slope", "type": "linear_fit", "metric": "dem.pair_0_1.contact_duration",
        "x_metric": "dem.pair_0_1.contact_duration", "min_r2": 0.9, "slope_max": 0 } ] })json");
  const json* c = check(b, "log");
  ASSERT_NE(c, nullptr) << b.dump(1);
  const double c0 = std::numbers::pi * kR * 0.001 / kU0;
  EXPECT_NEAR((*c)["r2"].get<double>(), 0.92, 1e-9);
  EXPECT_NEAR((*c)["slope"].get<double>(), 2.3 * c0 / std::log(2.0), 1e-9 * c0);
  EXPECT_EQ((*c)["verdict"], "FAIL");
  // R^2 would pass at 0.9, but the slope is positive, and slope_max = 0 asks a decreasing line.
  EXPECT_EQ((*check(b, "log_slope"))["verdict"], "FAIL");
}

TEST(GridConvergenceCheck, MonotoneValuesConvergeAndTheGciOfTheMiddleGridIsReported) {
  // With U_0 as the "grid" parameter N (h = 1/U_0), T_c = pi R (delta_max/R) h: first order
  // with f_ext = 0.  On h ratios 2 the middle grid's GCI is Fs |(f1 - f2)/f2| r^p/(r^p - 1) =
  // 1.25 x 1/2 x 2 = 1.25, far above 5 %, but the values are monotone, so the check passes.
  const json b = run_benchmark(R"json({
    "name": "fit", "id": "T1", "order": 1, "case": "dry_head_on.json",
    "variants": { "verification": { "runs": [
      { "label": "N=0.05", "set": { "contact.impact_velocity": 0.05 } },
      { "label": "N=0.1", "set": { "contact.impact_velocity": 0.1 } },
      { "label": "N=0.2", "set": { "contact.impact_velocity": 0.2 } } ] } },
    "checks": [
      { "id": "conv", "type": "grid_convergence", "metric": "dem.pair_0_1.contact_duration",
        "parameter": "contact.impact_velocity", "target": "N=0.1", "gci_max": 0.05 } ] })json");
  const json* c = check(b, "conv");
  ASSERT_NE(c, nullptr) << b.dump(1);
  EXPECT_TRUE((*c)["monotone"].get<bool>());
  EXPECT_NEAR((*c)["order"].get<double>(), 1.0, 1e-6);
  EXPECT_NEAR((*c)["gci_target"].get<double>(), 1.25, 1e-6);
  EXPECT_NEAR((*c)["extrapolated"].get<double>(), 0.0, 1e-6);
  EXPECT_EQ((*c)["verdict"], "PASS");
}

}  // namespace
}  // namespace ibdem::test
