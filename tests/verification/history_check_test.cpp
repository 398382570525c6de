// The "history" check (S4): a run's time series against a measured history at the measured
// times, RMS over the measured peak, up to where a second measured curve falls below a level; and
// the "gci_max" bar of the "gci" check. Hand-made runs and reference files in a temporary directory.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "verification/run/errors.hpp"
#include "verification/suite/suite.hpp"

namespace {

namespace fs = std::filesystem;
using ibdem::BenchmarkRun;
using ibdem::json;

// A fresh directory under the system's temporary one, removed with the object.
struct HistoryScratch {
  fs::path dir;
  HistoryScratch() {
    dir = fs::temp_directory_path() / ("ibdem_history_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir / "run");
    fs::create_directories(dir / "refs");
  }
  ~HistoryScratch() { fs::remove_all(dir); }
};

// A measured history w(t) = -t at t = 0, 0.1, ..., 1.0 and a gap falling from 5 to 0 over it.
void write_measured(const fs::path& refs) {
  json t = json::array(), w = json::array(), gap = json::array();
  for (int i = 0; i <= 10; ++i) t.push_back(0.1 * i), w.push_back(-0.1 * i), gap.push_back(5.0 - 0.5 * i);
  const json doc = {{"source", {{"short", "hand-made history"}}},
                    {"tag", "D"},
                    {"values", {{"X", {{"velocity", {{"t", t}, {"w", w}}}, {"gap", {{"t", t}, {"g", gap}}}}}}}};
  std::ofstream(refs / "hist.json") << doc.dump();
}

// The run's series: w = -t + offset every 0.05 up to t_end.
void write_series(const fs::path& run, double offset, double t_end) {
  std::ofstream out(run / "timeseries.csv");
  out << "t,w\n";
  for (int i = 0; 0.05 * i <= t_end + 1e-12; ++i) out << 0.05 * i << "," << -0.05 * i + offset << "\n";
}

json history(double rel) {
  return {{"id", "history_under_test"},
          {"type", "history"},
          {"series", {{"x", "t"}, {"y", "w"}}},
          {"reference", {{"data", "hist.json"}, {"x", "X/velocity/t"}, {"y", "X/velocity/w"}}},
          {"until", {{"x", "X/gap/t"}, {"y", "X/gap/g"}, {"below", 1.0}}},
          {"tolerance", {{"rel", rel}}},
          {"reason", "the run's history against the measured one"}};
}

json evaluate_history_check(const json& check, const HistoryScratch& s, bool& passed) {
  BenchmarkRun r;
  r.label = "run";
  r.dir = s.dir / "run";
  r.summary = {{"metrics", json::object()}};
  ibdem::ReferenceStore refs(s.dir / "refs");
  const json bench = {{"name", "history_bench"}, {"checks", json::array({check})}};
  return ibdem::evaluate_checks(bench, {r}, "verification", refs, passed);
}

TEST(HistoryCheck, RmsOverThePeakUpToTheWindowsEnd) {
  HistoryScratch s;
  write_measured(s.dir / "refs");
  write_series(s.dir / "run", 0.004, 1.0);  // 0.004 above at every time: 4 % of the peak 0.1 ... of 1.0
  bool passed = true;
  json rec = evaluate_history_check(history(0.005), s, passed)[0];
  // The gap falls below 1 between t = 0.8 (1.0) and 0.9 (0.5): exactly at 0.8, so 9 points count.
  EXPECT_NEAR(rec["window_end"].get<double>(), 0.8, 1e-12);
  EXPECT_EQ(rec["points"].get<int>(), 9);
  EXPECT_NEAR(rec["value"].get<double>(), 0.004 / 1.0, 1e-12);
  EXPECT_EQ(rec["verdict"], "PASS");
  passed = true;
  rec = evaluate_history_check(history(0.003), s, passed)[0];
  EXPECT_EQ(rec["verdict"], "FAIL");
  EXPECT_FALSE(passed);
}

TEST(HistoryCheck, AMeasuredTimeTheRunDidNotReachFailsIt) {
  HistoryScratch s;
  write_measured(s.dir / "refs");
  write_series(s.dir / "run", 0.0, 0.5);  // exact, but stops at t = 0.5 before the window's end
  bool passed = true;
  const json rec = evaluate_history_check(history(0.05), s, passed)[0];
  EXPECT_EQ(rec["verdict"], "FAIL");
  EXPECT_NE(rec["tolerance"].get<std::string>().find("beyond the run"), std::string::npos);
}

TEST(HistoryCheck, AMissingArrayNamesTheFileAndTheKey) {
  HistoryScratch s;
  write_measured(s.dir / "refs");
  write_series(s.dir / "run", 0.0, 1.0);
  json check = history(0.05);
  check["reference"]["y"] = "X/velocity/u";
  bool passed = true;
  try {
    evaluate_history_check(check, s, passed);
    FAIL() << "no error";
  } catch (const ibdem::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("X/velocity/u"), std::string::npos) << e.what();
  }
}

// Three resolutions whose metric converges at second order: f = 1 + 1/N^2.
std::vector<BenchmarkRun> converging_runs() {
  std::vector<BenchmarkRun> out;
  for (int n : {10, 20, 40}) {
    BenchmarkRun r;
    r.label = "N=" + std::to_string(n);
    r.case_doc = {{"domain", {{"cells_across_width", n}}}};
    r.summary = {{"metrics", {{"v", 1.0 + 1.0 / (n * n)}}}};
    out.push_back(r);
  }
  return out;
}

TEST(GciCheck, GciMaxBoundsTheTargetsBand) {
  json check = {{"id", "gci_under_test"}, {"type", "gci"}, {"metric", "metrics.v"},
                {"parameter", "domain.cells_across_width"}, {"target", "N=20"}, {"reason", "bar"}};
  ibdem::ReferenceStore refs(std::filesystem::path(IBDEM_SOURCE_DIR) / "reference_data");
  bool passed = true;
  const json bench = {{"name", "gci_bench"}, {"checks", json::array({check})}};
  json rec = ibdem::evaluate_checks(bench, converging_runs(), "verification", refs, passed)[0];
  ASSERT_EQ(rec["verdict"], "PASS");
  const double band = rec["gci_target"].get<double>();  // the GCI at N = 20, a few tenths of a per cent
  ASSERT_GT(band, 1e-4);
  check["gci_max"] = 0.5 * band;
  const json tight = {{"name", "gci_bench"}, {"checks", json::array({check})}};
  passed = true;
  rec = ibdem::evaluate_checks(tight, converging_runs(), "verification", refs, passed)[0];
  EXPECT_EQ(rec["verdict"], "FAIL");
  check["gci_max"] = 2.0 * band;
  const json loose = {{"name", "gci_bench"}, {"checks", json::array({check})}};
  passed = true;
  rec = ibdem::evaluate_checks(loose, converging_runs(), "verification", refs, passed)[0];
  EXPECT_EQ(rec["verdict"], "PASS");
}

}  // namespace
