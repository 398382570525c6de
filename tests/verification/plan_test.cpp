// Plans (verify --plan, tune --plan), run-plan and collect through the real executable: the
// manifest and the job-array script a plan writes, a collected report equal to the local
// command's (tests/compare_reports.py: byte for byte but performance and wall-clock lines), the
// jobs without a result named and resubmitted, an edited case refused. No Slurm here: the jobs
// run through `ibdem run-plan`; tests/cluster runs the same plans through real daemons.

#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <string>
#include <vector>

#include "tests/verification/cli_process.hpp"
#include "verification/suite/plan.hpp"
#include "verification/suite/process.hpp"

namespace ibdem::test {
namespace {

// Two quick benchmarks, a dry one and a fluid one (with figures), five runs in all.
const std::vector<std::string> kOnly = {"--only", "dry_elastic", "--only", "taylor_green"};

std::vector<std::string> verify_args(std::vector<std::string> tail) {
  std::vector<std::string> a = {"verify", "--label", "verification", "--quiet"};
  a.insert(a.end(), kOnly.begin(), kOnly.end());
  a.insert(a.end(), tail.begin(), tail.end());
  return a;
}

// tests/compare_reports.py A B: 0 if equal but for performance and wall-clock lines.
ProcessResult compare_reports(const fs::path& a, const fs::path& b) {
  const std::string script = (fs::path(IBDEM_SOURCE_DIR) / "tests" / "compare_reports.py").string();
  return run_process({"python3", script, a.string(), b.string()}, true);
}

json plan_of(const fs::path& dir) { return json::parse(read_text(dir / "plan.json")); }

TEST(Plan, WritesOneSelfContainedJobPerRunLongestFirstAndTheArrayScript) {
  TempDir tmp;
  const RunResult r = run_ibdem(verify_args({"--plan", "p", "--partition", "short", "--account", "proj42",
                                             "--time-factor", "4", "--max-parallel", "2", "--cpus-per-task", "3",
                                             "--sbatch", "--qos=normal"}),
                                tmp.path());
  ASSERT_EQ(r.status.code, 0) << r.err;
  const json plan = plan_of(tmp / "p");
  const json& jobs = plan["jobs"];
  ASSERT_EQ(jobs.size(), 2u + 6u);  // dry_elastic 2, taylor_green 6 runs (3 BGK, 3 TRT)
  double longest = 0.0, previous = INFINITY;
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    EXPECT_EQ(jobs[k]["index"], k);
    const json doc = json::parse(read_text(tmp / "p" / jobs[k]["case"].get<std::string>()));
    EXPECT_EQ(jobs[k]["case_hash"], case_hash(doc)) << k;
    EXPECT_LE(jobs[k]["node_updates"].get<double>(), previous) << "not longest first at " << k;
    previous = jobs[k]["node_updates"].get<double>();
    longest = std::max(longest, jobs[k]["seconds"].get<double>());
    EXPECT_GT(jobs[k]["memory_mb"].get<double>(), 0.0);
  }
  EXPECT_EQ(plan["command"]["command"], "verify");
  EXPECT_EQ(plan["ibdem"]["version"], "0.1.0");
  EXPECT_FALSE(plan["ibdem"]["commit"].get<std::string>().empty());
  const std::string s = read_text(tmp / "p" / "submit.sbatch");
  const std::string dir = plan["directory"];
  for (const std::string& line : std::vector<std::string>{"#SBATCH --array=0-7%2", "#SBATCH --cpus-per-task=3", "#SBATCH --partition=short", "#SBATCH --account=proj42",
        "#SBATCH --qos=normal", "#SBATCH --output=" + dir + "/logs/task-%a.job-%A.out",
        "#SBATCH --error=" + dir + "/logs/task-%a.job-%A.err",
        "#SBATCH --time=" + std::to_string(static_cast<long>(std::ceil(std::max(2.0, 4 * longest / 60)))),
        "#SBATCH --mem=" + std::to_string(plan["slurm"]["mem_mb"].get<long>()) + "M"})
    EXPECT_NE(s.find(line + "\n"), std::string::npos) << "no line " << line << " in\n" << s;
  EXPECT_NE(s.find(" run \"$run/case.json\" --out \"$run/out\" --threads \"$cpus\" --quiet"), std::string::npos) << s;
  EXPECT_NE(s.find("run=\"$plan/runs/$task\""), std::string::npos);
  EXPECT_NE(s.find("task=${SLURM_ARRAY_TASK_ID:?"), std::string::npos);
  EXPECT_FALSE(fs::exists(tmp / "results")) << "a plan runs nothing";
}

TEST(Plan, RefusesADirectoryThatAlreadyHoldsOne) {
  TempDir tmp;
  ASSERT_EQ(run_ibdem(verify_args({"--plan", "p"}), tmp.path()).status.code, 0);
  const RunResult again = run_ibdem(verify_args({"--plan", "p"}), tmp.path());
  EXPECT_EQ(again.status.code, 2);
  EXPECT_NE(again.err.find("already holds a plan (plan.json)"), std::string::npos) << again.err;
}

// The selection planned, run with run-plan and collected; and the same selection run locally.
struct Collected {
  TempDir tmp;
  RunResult collect;
  Collected() {
    EXPECT_EQ(run_ibdem(verify_args({"--plan", "p"}), tmp.path()).status.code, 0);
    const RunResult run = run_ibdem({"run-plan", "p", "--jobs", "2", "--quiet"}, tmp.path());
    EXPECT_EQ(run.status.code, 0) << run.err;
  }
};

TEST(Collect, WritesTheLocalVerifyReportByteForByteButPerformance) {
  Collected c;
  const RunResult col = run_ibdem({"collect", "p", "--out", "collected"}, c.tmp.path());
  ASSERT_EQ(col.status.code, 0) << col.err;
  ASSERT_EQ(run_ibdem(verify_args({"--out", "local"}), c.tmp.path()).status.code, 0);
  const ProcessResult same = compare_reports(c.tmp / "local", c.tmp / "collected");
  EXPECT_EQ(same.exit_code, 0) << same.output;
  EXPECT_NE(same.output.find(" 0 difference(s)"), std::string::npos) << same.output;
  // The comparison can fail: one verdict changed is a difference.
  std::string results = read_text(c.tmp / "collected" / "results.json");
  const auto at = results.find("\"verdict\": \"PASS\"");
  ASSERT_NE(at, std::string::npos);
  results.replace(at, 17, "\"verdict\": \"FAIL\"");
  write_text(c.tmp / "collected" / "results.json", results);
  EXPECT_EQ(compare_reports(c.tmp / "local", c.tmp / "collected").exit_code, 1);
  EXPECT_FALSE(fs::exists(c.tmp / "p" / "resubmit.sbatch"));
}

TEST(Collect, NamesMissingAndCorruptJobsResubmitsExactlyThoseAndWritesNoReport) {
  Collected c;
  const json plan = plan_of(c.tmp / "p");
  fs::remove(c.tmp / "p" / "runs" / "0" / "status.json");
  fs::remove(c.tmp / "p" / "runs" / "0" / "started.json");
  fs::remove(c.tmp / "p" / "runs" / "2" / "status.json");  // started, never ended: unfinished
  write_text(c.tmp / "p" / "runs" / "4" / "out" / "summary.json", "{\"case\": ");
  const RunResult col = run_ibdem({"collect", "p", "--out", "collected"}, c.tmp.path());
  EXPECT_EQ(col.status.code, 1);
  for (const auto& [k, why] : std::vector<std::pair<int, std::string>>{{0, "not started"}, {2, "unfinished"}, {4, "corrupt"}}) {
    const json& job = plan["jobs"][k];
    const std::string name = "task " + std::to_string(k) + " (" + job["benchmark"].get<std::string>() + " [" +
                             job["run"].get<std::string>() + "]): " + why;
    EXPECT_NE(col.err.find(name), std::string::npos) << "not named: " << name << "\n" << col.err;
  }
  EXPECT_EQ(std::count(col.err.begin(), col.err.end(), '\n'), 4) << col.err;  // three jobs and the verdict
  EXPECT_NE(read_text(c.tmp / "p" / "resubmit.sbatch").find("#SBATCH --array=0,2,4\n"), std::string::npos);
  EXPECT_FALSE(fs::exists(c.tmp / "collected"));
  // --partial: the report, with those runs marked MISSING and the suite failed.
  const RunResult partial = run_ibdem({"collect", "p", "--out", "collected", "--partial"}, c.tmp.path());
  EXPECT_EQ(partial.status.code, 1);
  const json results = json::parse(read_text(c.tmp / "collected" / "results.json"));
  int missing = 0;
  for (const auto& b : results["benchmarks"])
    for (const auto& r : b["runs"]) missing += r.value("error", "").rfind("MISSING: ", 0) == 0;
  EXPECT_EQ(missing, 3);
  EXPECT_FALSE(results["passed"].get<bool>());
  EXPECT_NE(read_text(c.tmp / "collected" / "VALIDATION.md").find("failed: MISSING: not started"), std::string::npos);
}

// A channel of 8 cells: a body force of 1000 makes the run diverge (exit 3) within 200 steps.
void write_channel(const fs::path& file) {
  write_text(file, R"({ "name": "channel",
    "domain": { "width": 1.0, "height": 0.5, "cells_across_width": 8, "periodic": ["y"] },
    "fluid": { "density": 1.0, "kinematic_viscosity": 0.1, "tau": 0.8, "body_force": [0.0, 0.1] },
    "run": { "end_time": 5.0, "output_interval": 0.5 } })");
}

// collect --baseline writes what verify --baseline writes: the section of the changes at the
// top of VALIDATION.md and meta.baseline; a tune plan has nothing to compare and is refused.
TEST(Collect, TakesABaselineAsTheLocalVerifyDoes) {
  Collected c;
  ASSERT_EQ(run_ibdem({"collect", "p", "--out", "first"}, c.tmp.path()).status.code, 0);
  const RunResult col =
      run_ibdem({"collect", "p", "--out", "second", "--baseline", "first/results.json", "--moved", "1e-6"}, c.tmp.path());
  ASSERT_EQ(col.status.code, 0) << col.err;
  const std::string md = read_text(c.tmp / "second" / "VALIDATION.md");
  const auto section = md.find("## Changes since the baseline\n");
  ASSERT_NE(section, std::string::npos) << md;
  EXPECT_LT(md.find("**Verdict: "), section);
  EXPECT_NE(md.find("**No change:** ", section), std::string::npos) << md.substr(section, 600);
  const json results = json::parse(read_text(c.tmp / "second" / "results.json"));
  EXPECT_EQ(results["meta"]["baseline"]["path"], "first/results.json");
  EXPECT_EQ(results["meta"]["baseline"]["moved"], 1e-6);
  EXPECT_EQ(results["meta"]["baseline"]["counts"]["values_moved"], 0);

  write_channel(c.tmp / "channel.json");
  ASSERT_EQ(run_ibdem({"tune", "channel.json", "--param", "fluid.tau", "--values", "0.8,0.9", "--metric",
                       "lattice.steps", "--plan", "t"},
                      c.tmp.path())
                .status.code,
            0);
  const RunResult tune = run_ibdem({"collect", "t", "--baseline", "first/results.json"}, c.tmp.path());
  EXPECT_EQ(tune.status.code, 2);
  EXPECT_NE(tune.err.find("--baseline: applies to a verify plan; t is a tune plan"), std::string::npos) << tune.err;
  EXPECT_EQ(lines_of(tune.err).size(), 1u) << tune.err;
}

TEST(Collect, RefusesAnEditedCaseByNameAndAcceptsAReformattedOne) {
  Collected c;
  const fs::path file = c.tmp / "p" / "runs" / "2" / "case.json";
  json doc = json::parse(read_text(file));
  write_text(file, doc.dump());  // the same case, another layout
  EXPECT_EQ(run_ibdem({"collect", "p", "--out", "collected"}, c.tmp.path()).status.code, 0);
  doc["run"]["end_time"] = doc["run"]["end_time"].get<double>() * 2;
  write_text(file, doc.dump(2));
  const RunResult col = run_ibdem({"collect", "p", "--out", "collected2"}, c.tmp.path());
  EXPECT_EQ(col.status.code, 2);
  const auto lines = lines_of(col.err);
  ASSERT_EQ(lines.size(), 1u) << col.err;
  const json job = plan_of(c.tmp / "p")["jobs"][2];
  EXPECT_NE(lines[0].find("runs/2/case.json (benchmark " + job["benchmark"].get<std::string>() + ", run " +
                          job["run"].get<std::string>() + "): differs from the case plan.json recorded"),
            std::string::npos)
      << lines[0];
  EXPECT_FALSE(fs::exists(c.tmp / "collected2"));
  // run-plan refuses it as well, before running anything.
  EXPECT_EQ(run_ibdem({"run-plan", "p", "--quiet"}, c.tmp.path()).status.code, 2);
}

TEST(Collect, TuneWithADivergingValueReportsThatRunsFailureAsTheLocalTune) {
  TempDir tmp;
  write_channel(tmp / "channel.json");
  const std::vector<std::string> tune = {"tune",     "channel.json", "--param", "fluid.body_force.1", "--values",
                                         "0.1,0.2,1000", "--metric", "lattice.steps", "--quiet"};
  auto with = [&](std::vector<std::string> tail) {
    std::vector<std::string> a = tune;
    a.insert(a.end(), tail.begin(), tail.end());
    return a;
  };
  ASSERT_EQ(run_ibdem(with({"--plan", "p"}), tmp.path()).status.code, 0);
  EXPECT_EQ(run_ibdem({"run-plan", "p", "--jobs", "2", "--quiet"}, tmp.path()).status.code, 1);
  const RunResult col = run_ibdem({"collect", "p", "--out", "collected"}, tmp.path());
  EXPECT_EQ(col.status.code, 1);
  EXPECT_TRUE(std::regex_search(col.err, std::regex(R"(task \d \(channel \[fluid.body_force.1=1000\]\): failed \(exit 3\): diverged at step 200 )")))
      << col.err;
  EXPECT_NE(read_text(tmp / "collected" / "TUNE.md").find("run failed: diverged at step 200"), std::string::npos);
  ASSERT_EQ(run_ibdem(with({"--out", "local"}), tmp.path()).status.code, 0);
  const ProcessResult same = compare_reports(tmp / "local", tmp / "collected");
  EXPECT_EQ(same.exit_code, 0) << same.output;
}

}  // namespace
}  // namespace ibdem::test
