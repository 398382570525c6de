// Reliability of the executable: outputs are never half-written (SIGKILL at random moments),
// SIGINT and SIGTERM stop a run cleanly with exit code 4, output stays inside the chosen
// directory, child processes get no shell, and results are reproducible bit for bit.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "tests/verification/cli_process.hpp"
#include "verification/run/case.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/json_io.hpp"
#include "verification/suite/process.hpp"
#include "verification/run/runner.hpp"

namespace ibdem::test {
namespace {

using namespace std::chrono_literals;

// Taylor-Green vortex at 48 x 48: about a second of work, long enough to be hit mid-run.
json tg_case(int cells) {
  json c = source_case("taylor_green.json");
  c["domain"]["cells_across_width"] = cells;
  return c;
}

// A Poiseuille channel that runs for minutes unless stopped.
json long_case() {
  json c = source_case("poiseuille.json");
  c["run"]["end_time"] = 3000.0;
  return c;
}

bool parses_as_complete_summary(const fs::path& p, std::string* why) {
  const std::string text = read_text(p);
  try {
    const json s = json::parse(text);
    if (s.value("status", "") != "ok") {
      *why = "status is not ok";
      return false;
    }
    if (!s.contains("performance") || !s.contains("lattice")) {
      *why = "sections missing";
      return false;
    }
  } catch (const std::exception& e) {
    *why = std::string("not JSON (") + e.what() + "): " + text.substr(0, 200);
    return false;
  }
  return true;
}

TEST(AtomicOutput, SigkillAtRandomMomentsNeverLeavesAPartialSummary) {
  TempDir tmp;
  write_text(tmp / "case.json", tg_case(48).dump());
  const std::vector<std::string> args{"run", "case.json", "--out", "out", "--quiet", "--threads", "1"};

  // A complete run first: its summary is what a reader may see later, or nothing.
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult first = run_ibdem(args, tmp.path());
  const auto duration = std::chrono::steady_clock::now() - t0;
  ASSERT_EQ(first.status.code, 0) << first.err;
  const std::string reference = summary_without_performance(tmp / "out" / "summary.json");
  const std::string reference_csv = read_text(tmp / "out" / "timeseries.csv");

  // Kill moments spread uniformly over [0, 1.2 T]: some before, some during, some after the
  // writes. Seeded, so that a failure can be reproduced.
  std::mt19937 rng(20240601);
  std::uniform_real_distribution<double> when(0.0, 1.2);
  constexpr int kTrials = 25;
  int killed = 0, absent = 0, complete = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    fs::create_directories(tmp / ".io");
    Child child(args, tmp.path(), tmp / ".io");
    std::this_thread::sleep_for(std::chrono::duration_cast<std::chrono::microseconds>(duration * when(rng)));
    child.signal(SIGKILL);
    const ExitStatus st = child.wait();
    if (st.signal == SIGKILL) ++killed;
    const fs::path s = tmp / "out" / "summary.json";
    if (!fs::exists(s)) {
      ++absent;
    } else {
      std::string why;
      ASSERT_TRUE(parses_as_complete_summary(s, &why)) << "trial " << trial << ": " << why;
      EXPECT_EQ(summary_without_performance(s), reference) << "trial " << trial;
      ++complete;
    }
    // The time series is written (atomically) before the summary: whenever it is there it is
    // complete, and the deterministic run makes it equal to the first one.
    if (fs::exists(tmp / "out" / "timeseries.csv"))
      EXPECT_EQ(read_text(tmp / "out" / "timeseries.csv"), reference_csv) << "trial " << trial;
  }
  EXPECT_GT(killed, 0) << "no trial killed a running process: the test proves nothing";
  // A later complete run clears the temporary files a kill may have left behind.
  ASSERT_EQ(run_ibdem(args, tmp.path()).status.code, 0);
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(tmp / "out")) names.insert(e.path().filename().string());
  EXPECT_EQ(names, (std::set<std::string>{"summary.json", "timeseries.csv"}));
  std::cout << "[ info ] " << killed << " of " << kTrials << " killed mid-run; summary absent " << absent << ", complete " << complete
            << "\n";
}

void expect_clean_stop(int sig, const char* name) {
  TempDir tmp;
  write_text(tmp / "case.json", long_case().dump());
  write_text(tmp / "out" / "summary.json", "{\"stale\": true}\n");
  fs::create_directories(tmp / ".io");
  Child child({"run", "case.json", "--out", "out", "--quiet"}, tmp.path(), tmp / ".io");
  std::this_thread::sleep_for(700ms);  // well inside the step loop (the run takes minutes)
  const auto t0 = std::chrono::steady_clock::now();
  child.signal(sig);
  const ExitStatus st = child.wait(60s);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(st.signal, 0) << "died by the signal instead of stopping";
  EXPECT_EQ(st.code, exit_code::interrupted) << child.err();
  const auto lines = lines_of(child.err());
  ASSERT_EQ(lines.size(), 1u) << child.err();
  EXPECT_NE(lines[0].find(std::string("interrupted by ") + name + " at step "), std::string::npos) << lines[0];
  EXPECT_FALSE(fs::exists(tmp / "out" / "summary.json"));
  // The flag is polled every step; a step of this lattice takes microseconds.
  EXPECT_LT(seconds, 5.0);
  for (const auto& e : fs::directory_iterator(tmp / "out"))
    ADD_FAILURE() << "left behind: " << e.path().filename();
}

TEST(CleanStop, SigintStopsTheRunWithExitCodeFour) { expect_clean_stop(SIGINT, "SIGINT"); }
TEST(CleanStop, SigtermStopsTheRunWithExitCodeFour) { expect_clean_stop(SIGTERM, "SIGTERM"); }

TEST(CleanStop, RequestedStopThrowsInterruptedAndWritesNothing) {
  // The in-process API the runners poll: a stop requested before the first step ends the run
  // at step 1 with Interrupted, and run_case writes neither file.
  TempDir tmp;
  const CaseSpec c = parse_case(tg_case(16));
  request_stop(SIGTERM);
  try {
    run_case(c, RunOptions{tmp / "out", 1, false});
    ADD_FAILURE() << "run_case returned";
  } catch (const Interrupted& e) {
    EXPECT_EQ(e.signal(), SIGTERM);
    EXPECT_EQ(e.step(), 1);
  }
  clear_stop_request();
  EXPECT_FALSE(stop_requested());
  EXPECT_FALSE(fs::exists(tmp / "out" / "summary.json"));
  EXPECT_FALSE(fs::exists(tmp / "out" / "timeseries.csv"));
  // Cleared, the same case runs to the end.
  EXPECT_NO_THROW(run_case(c, RunOptions{tmp / "out", 1, false}));
  EXPECT_TRUE(fs::exists(tmp / "out" / "summary.json"));
}

TEST(AtomicOutput, WriteFileAtomicReplacesWholeAndLeavesNoTemporary) {
  TempDir tmp;
  const fs::path p = tmp / "d" / "f.json";
  write_file_atomic(p, "first\n");
  EXPECT_EQ(read_text(p), "first\n");
  const std::string big(1 << 20, 'x');
  write_file_atomic(p, big);
  EXPECT_EQ(read_text(p), big);
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(tmp / "d")) names.insert(e.path().filename().string());
  EXPECT_EQ(names, std::set<std::string>{"f.json"});
}

TEST(AtomicOutput, EveryOutputWriterOfTheHarnessUsesTheAtomicWrite) {
  // summary.json, timeseries.csv, results.json, VALIDATION.md, the tune report and checkpoints
  // are all written through write_file_atomic: no source of the harness or the solver opens an
  // output stream of its own.
  int scanned = 0;
  for (const char* top : {"verification", "solver"})
    for (const auto& e : fs::recursive_directory_iterator(fs::path(IBDEM_SOURCE_DIR) / top)) {
      const auto ext = e.path().extension();
      if (ext != ".cpp" && ext != ".hpp") continue;
      if (e.path().filename() == "json_io.cpp") continue;  // the atomic writer itself
      const std::string src = read_text(e.path());
      ++scanned;
      for (const char* writer : {"ofstream", "fopen(", "creat(", "O_WRONLY"})
        EXPECT_EQ(src.find(writer), std::string::npos) << e.path() << " writes a file directly (" << writer << ")";
    }
  EXPECT_GT(scanned, 20);
}

TEST(Paths, DefaultOutputStaysUnderResultsSlashName) {
  // Without --out the output goes to results/<case name> of the working directory and nowhere else.
  TempDir tmp;
  json c = tg_case(16);
  c["name"] = "tg.small-1";
  write_text(tmp / "case.json", c.dump());
  const RunResult r = run_ibdem({"run", "case.json", "--quiet"}, tmp.path());
  ASSERT_EQ(r.status.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(tmp / "results" / "tg.small-1" / "summary.json"));
  std::set<std::string> top;
  for (const auto& e : fs::directory_iterator(tmp.path())) top.insert(e.path().filename().string());
  EXPECT_EQ(top, (std::set<std::string>{".io", "case.json", "results"}));
}

TEST(Paths, CaseNamesThatCouldEscapeAreRefusedByTheLoader) {
  // The name becomes a directory under results/: no separator, no "..", no leading dot, no
  // absolute path; ordinary names pass.
  for (const char* bad : {"../x", "..", "a/b", "/tmp/x", ".x", "a/../../b", "a\\b", "~", "$HOME", "a b"}) {
    json c = tg_case(16);
    c["name"] = std::string(bad);
    EXPECT_THROW(parse_case(c), InputError) << bad;
  }
  for (const char* good : {"a", "taylor_green", "tg-32.v2", "A1_b"}) {
    json c = tg_case(16);
    c["name"] = std::string(good);
    EXPECT_NO_THROW(parse_case(c)) << good;
  }
}

TEST(Paths, ChildProcessesGetNoShell) {
  // run_process (the figure script, git) passes its arguments verbatim to the program: shell
  // syntax inside an argument is not interpreted.
  TempDir tmp;
  const std::string marker = (tmp / "pwned").string();
  const std::string arg = "; touch " + marker + " $(touch " + marker + ") `touch " + marker + "` | cat &";
  const ProcessResult r = run_process({"/bin/echo", arg}, true);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.output, arg + "\n");
  EXPECT_FALSE(fs::exists(marker));
  // A program that does not exist is a failure to start, not a shell's "command not found".
  EXPECT_NE(run_process({(tmp / "no such program").string()}, true).exit_code, 0);
}

// --- Determinism ----------------------------------------------------------------------------

struct RunFiles {
  std::string summary;  // without performance
  std::string csv;
  json summary_json;
};

RunFiles run_in(const TempDir& tmp, const std::string& sub, const json& c, int threads) {
  write_text(tmp / (sub + ".json"), c.dump());
  const RunResult r = run_ibdem({"run", sub + ".json", "--out", sub, "--quiet", "--threads", std::to_string(threads)},
                                tmp.path());
  EXPECT_EQ(r.status.code, 0) << r.err;
  RunFiles f;
  f.summary = summary_without_performance(tmp / sub / "summary.json");
  f.csv = read_text(tmp / sub / "timeseries.csv");
  f.summary_json = json::parse(f.summary);
  return f;
}

// Every number of a against b: |a - b| <= rel * max(|a|, |b|) (+ a floor for values that are
// round-off themselves, such as a mean velocity that should be zero).
void expect_numbers_close(const json& a, const json& b, double rel, double floor, const std::string& where) {
  ASSERT_EQ(a.type(), b.type()) << where;
  if (a.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    EXPECT_LE(std::abs(x - y), rel * std::max(std::abs(x), std::abs(y)) + floor) << where << ": " << x << " vs " << y;
  } else if (a.is_object()) {
    ASSERT_EQ(a.size(), b.size()) << where;
    for (auto it = a.begin(); it != a.end(); ++it) {
      ASSERT_TRUE(b.contains(it.key())) << where << "." << it.key();
      expect_numbers_close(*it, b[it.key()], rel, floor, where + "." + it.key());
    }
  } else if (a.is_array()) {
    ASSERT_EQ(a.size(), b.size()) << where;
    for (std::size_t i = 0; i < a.size(); ++i) expect_numbers_close(a[i], b[i], rel, floor, where + "." + std::to_string(i));
  } else {
    EXPECT_EQ(a, b) << where;
  }
}

std::vector<std::vector<double>> csv_numbers(const std::string& csv) {
  std::vector<std::vector<double>> rows;
  auto ls = lines_of(csv);
  for (std::size_t i = 1; i < ls.size(); ++i) {
    std::vector<double> row;
    std::stringstream ss(ls[i]);
    for (std::string cell; std::getline(ss, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

void check_determinism(const json& c) {
  TempDir tmp;
  const RunFiles a = run_in(tmp, "a", c, 1);
  const RunFiles b = run_in(tmp, "b", c, 1);
  // Same case, build and thread count: bit-identical.
  EXPECT_EQ(a.summary, b.summary);
  EXPECT_EQ(a.csv, b.csv);
  // One thread against two: the lattice update of a node does not depend on which thread does
  // it, and the harness sums serially, so the only admissible difference is the order of a
  // reduction. For sums of N <= 10^4 terms of one sign the relative round-off is bounded by
  // N * eps = 2e-12; that is the tolerance (in practice the results are identical).
  const RunFiles p = run_in(tmp, "p", c, 2);
  expect_numbers_close(a.summary_json, p.summary_json, 2e-12, 1e-300, "summary");
  const auto ra = csv_numbers(a.csv), rp = csv_numbers(p.csv);
  ASSERT_EQ(ra.size(), rp.size());
  ASSERT_FALSE(ra.empty());
  for (std::size_t i = 0; i < ra.size(); ++i) {
    ASSERT_EQ(ra[i].size(), rp[i].size());
    // The CSV holds 10 significant digits: equal to that precision.
    for (std::size_t k = 0; k < ra[i].size(); ++k)
      EXPECT_LE(std::abs(ra[i][k] - rp[i][k]), 1e-9 * std::max(std::abs(ra[i][k]), std::abs(rp[i][k])))
          << "row " << i << " column " << k;
  }
  if (a.summary != p.summary) std::cout << "[ info ] 1 and 2 threads differ in the last bits\n";
}

TEST(Determinism, TaylorGreenSameThreadsBitIdenticalOneVsTwoThreadsRoundOff) { check_determinism(tg_case(32)); }

TEST(Determinism, PoiseuilleSameThreadsBitIdenticalOneVsTwoThreadsRoundOff) {
  json c = source_case("poiseuille.json");
  c["domain"]["cells_across_width"] = 16;
  c["domain"]["height"] = 0.25;
  c["run"]["end_time"] = 3.0;
  c["run"]["output_interval"] = 0.5;
  check_determinism(c);
}

}  // namespace
}  // namespace ibdem::test
