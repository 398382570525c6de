// Known disagreements (BENCHMARKS.md): a claim of the paper marked "expect": "disagree" reads
// XFAIL when its check fails and does not fail the run, reads XPASS when it passes and fails the
// run (strict); a marked check without a finding, or that is no claim, is refused when loaded.
// These run the suite's own evaluation (evaluate_checks) on hand-made run summaries.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include "verification/run/errors.hpp"
#include "verification/suite/suite.hpp"

namespace {

using ibdem::BenchmarkRun;
using ibdem::json;

// A sweep claim like D3's "the peak overlap is slightly smaller at smaller e_n".
json claim_check() {
  return {{"id", "overlap_smaller"},
          {"type", "relation"},
          {"relation", "decreasing"},
          {"metric", "metrics.peak_overlap_over_radius"},
          {"claim", "the peak overlap is slightly smaller at smaller e_n"},
          {"reason", "runs ordered by decreasing e_n"}};
}

json disagreement() {
  json c = claim_check();
  c["expect"] = "disagree";
  c["finding"] = "the calibration reaches delta_max for every e_n; the overlap grows by 3 %";
  return c;
}

json benchmark(const json& check) {
  return {{"name", "sweep_under_test"}, {"checks", json::array({check})}};
}

// Runs of a sweep whose peak overlaps are the given values, in sweep order.
std::vector<BenchmarkRun> runs(const std::vector<double>& peak) {
  std::vector<BenchmarkRun> out;
  for (std::size_t i = 0; i < peak.size(); ++i) {
    BenchmarkRun r;
    r.label = "e_n=" + std::to_string(i);
    r.summary = {{"metrics", {{"peak_overlap_over_radius", peak[i]}}}};
    out.push_back(r);
  }
  return out;
}

struct Evaluated {
  json checks;
  bool passed = true;
};

Evaluated evaluate(const json& check, const std::vector<double>& peak, const std::string& label = "verification") {
  ibdem::ReferenceStore refs(std::filesystem::path(IBDEM_SOURCE_DIR) / "reference_data");
  Evaluated e;
  e.checks = ibdem::evaluate_checks(benchmark(check), runs(peak), label, refs, e.passed);
  return e;
}

const std::vector<double> growing = {1.405e-4, 1.415e-4, 1.450e-4};  // the measured D3 trend
const std::vector<double> shrinking = {1.450e-4, 1.415e-4, 1.405e-4};

TEST(KnownDisagreement, TheSameCheckUnmarkedFailsTheRun) {
  const auto e = evaluate(claim_check(), growing);
  ASSERT_EQ(e.checks.size(), 1u);
  EXPECT_EQ(e.checks[0]["verdict"], "FAIL");
  EXPECT_FALSE(e.passed);
}

TEST(KnownDisagreement, FailingOnItsMeritsIsXfailAndDoesNotFailTheRun) {
  const auto e = evaluate(disagreement(), growing);
  ASSERT_EQ(e.checks.size(), 1u);
  const json& c = e.checks[0];
  EXPECT_EQ(c["verdict"], "XFAIL");
  EXPECT_EQ(c["verdict_on_merits"], "FAIL");
  EXPECT_EQ(c["expect"], "disagree");
  EXPECT_EQ(c["finding"], disagreement()["finding"]);
  EXPECT_TRUE(e.passed);
  const json n = ibdem::verdict_counts(e.checks);
  EXPECT_EQ(n["xfail"], 1);
  EXPECT_EQ(n["fail"], 0);
}

TEST(KnownDisagreement, PassingIsXpassAndFailsTheRun) {
  const auto e = evaluate(disagreement(), shrinking);
  ASSERT_EQ(e.checks.size(), 1u);
  EXPECT_EQ(e.checks[0]["verdict"], "XPASS");
  EXPECT_EQ(e.checks[0]["verdict_on_merits"], "PASS");
  EXPECT_FALSE(e.passed);
  EXPECT_EQ(ibdem::verdict_counts(e.checks)["xpass"], 1);
}

TEST(KnownDisagreement, XpassOfACheckThatDoesNotGateUnderTheLabelIsReportedNotFailed) {
  json c = disagreement();
  c["gating_labels"] = {"acceptance"};
  const auto e = evaluate(c, shrinking, "verification");
  EXPECT_EQ(e.checks[0]["verdict"], "XPASS");
  EXPECT_FALSE(e.checks[0]["gating"].get<bool>());
  EXPECT_TRUE(e.passed);
  EXPECT_FALSE(evaluate(c, shrinking, "acceptance").passed);
}

// The message of the InputError that validate_benchmark throws, or "" if it accepts.
std::string refusal(const json& check) {
  try {
    ibdem::validate_benchmark(benchmark(check));
  } catch (const ibdem::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(KnownDisagreement, WithoutAFindingIsRefusedNamingBenchmarkAndCheck) {
  json c = disagreement();
  c.erase("finding");
  const std::string msg = refusal(c);
  EXPECT_NE(msg.find("sweep_under_test"), std::string::npos) << msg;
  EXPECT_NE(msg.find("overlap_smaller"), std::string::npos) << msg;
  EXPECT_NE(msg.find("finding"), std::string::npos) << msg;
  c["finding"] = "";
  EXPECT_NE(refusal(c), "");
  EXPECT_EQ(refusal(disagreement()), "");
  EXPECT_EQ(refusal(claim_check()), "");
}

TEST(KnownDisagreement, OnlyAClaimOfThePaperMayBeMarked) {
  json c = disagreement();
  c.erase("claim");
  EXPECT_NE(refusal(c).find("claim"), std::string::npos);
  c = disagreement();
  c["expect"] = "fail";
  EXPECT_NE(refusal(c).find("disagree"), std::string::npos);
}

TEST(KnownDisagreement, LoadingABenchmarkDirectoryRefusesAMarkedCheckWithoutFinding) {
  const auto dir = std::filesystem::temp_directory_path() / ("ibdem_suite_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "verification" / "benchmarks");
  json c = disagreement();
  c.erase("finding");
  std::ofstream(dir / "verification" / "benchmarks" / "bad.json") << benchmark(c).dump();
  EXPECT_THROW(ibdem::load_benchmarks(dir), ibdem::InputError);
  std::filesystem::remove_all(dir);
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// VALIDATION.md of one benchmark whose only check is `check` on runs with the given peaks.
std::string report(const json& check, const std::vector<double>& peak) {
  const auto e = evaluate(check, peak);
  json b = benchmark(check);
  b.erase("checks");
  b.update({{"id", "D0"}, {"case", "dkt.json"}, {"label", "verification"}, {"runs", json::array()},
            {"checks", e.checks}, {"figures", json::array()}, {"passed", e.passed}, {"mean_mlups", nullptr}});
  const json results = {{"meta", {{"label", "verification"}}}, {"benchmarks", {b}}, {"passed", e.passed}};
  const auto dir = std::filesystem::temp_directory_path() / ("ibdem_report_test_" + std::to_string(::getpid()));
  const char* python = std::getenv("IBDEM_PYTHON");
  const std::string saved = python ? python : "";
  setenv("IBDEM_PYTHON", "", 1);  // no figures to draw
  ibdem::write_report(results, dir, IBDEM_SOURCE_DIR);
  if (python) setenv("IBDEM_PYTHON", saved.c_str(), 1);
  else unsetenv("IBDEM_PYTHON");
  if (std::getenv("IBDEM_KEEP_REPORT")) std::cout << "\n" << read_file(dir / "VALIDATION.md");
  const std::string md = read_file(dir / "VALIDATION.md");
  std::filesystem::remove_all(dir);
  return md;
}

TEST(KnownDisagreement, TheReportListsItUnderFindingsAtTheTop) {
  const std::string md = report(disagreement(), growing);
  const auto findings = md.find("## Findings");
  ASSERT_NE(findings, std::string::npos) << md;
  EXPECT_LT(findings, md.find("## Summary of every check"));
  EXPECT_NE(md.find("D0 sweep_under_test / overlap_smaller** — XFAIL", findings), std::string::npos) << md;
  EXPECT_NE(md.find(disagreement()["finding"].get<std::string>(), findings), std::string::npos);
  EXPECT_NE(md.find("1.450e-04", findings), std::string::npos) << md;  // the measured values
  EXPECT_NE(md.find("| informative | XFAIL | XPASS |"), std::string::npos);
  EXPECT_NE(md.find("1 known disagreement(s) with the paper (XFAIL)"), std::string::npos) << md;
  EXPECT_NE(report(disagreement(), shrinking).find("XPASS (the claim was reproduced"), std::string::npos);
  EXPECT_EQ(report(claim_check(), growing).find("## Findings"), std::string::npos);
}

// D3 at the coarse resolution: the claim reproduced where it does not gate is no failure, and
// neither the verdict line nor the findings may read as one; where it gates it fails the run.
TEST(KnownDisagreement, AnXpassWhereItDoesNotGateIsReportedAsInformativeNotAsAFailure) {
  json c = disagreement();
  c["gating_labels"] = {"acceptance"};
  const json n = ibdem::verdict_counts(evaluate(c, shrinking).checks);
  EXPECT_EQ(n["xpass"], 1);
  EXPECT_EQ(n["xpass_informative"], 1);
  EXPECT_EQ(n["fail"], 0);
  const std::string md = report(c, shrinking);
  const std::string verdict = md.substr(md.find("**Verdict: "), md.find("\n", md.find("**Verdict: ")) - md.find("**Verdict: "));
  EXPECT_EQ(verdict, "**Verdict: every check passed** — 0 passed, 0 failed, 1 known disagreement(s) reproduced where "
                     "it does not gate (XPASS, informative: does not fail the run).");
  EXPECT_EQ(md.find("fails the run"), std::string::npos) << md;
  EXPECT_NE(md.find("— XPASS (the claim was reproduced where it does not gate: the finding must be re-examined; "
                    "informative: does not fail the run)."),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| 0 | 1 (1 informative) | PASS |"), std::string::npos) << md;
  EXPECT_EQ(ibdem::verdict_counts_text(n), verdict.substr(verdict.find("— ") + 4, verdict.size() - verdict.find("— ") - 5));

  const std::string gating = report(disagreement(), shrinking);
  EXPECT_NE(gating.find("**Verdict: SOME CHECKS FAIL** — 0 passed, 0 failed, 1 known disagreement(s) now reproduced "
                        "(XPASS, fails the run)."),
            std::string::npos)
      << gating;
  EXPECT_NE(gating.find("(the claim was reproduced: the finding must be re-examined; fails the run)."), std::string::npos);
  EXPECT_EQ(ibdem::verdict_counts(evaluate(disagreement(), shrinking).checks)["xpass_informative"], 0);
}

TEST(KnownDisagreement, TheSuiteMarksTheD3OverlapClaim) {
  bool found = false;
  for (const auto& b : ibdem::load_benchmarks(IBDEM_SOURCE_DIR))
    for (const auto& c : b.value("checks", json::array()))
      if (b["name"] == "dkt_restitution_sweep" && c["id"] == "overlap_smaller")
        found = c.value("expect", "") == "disagree" && !c.value("finding", "").empty();
  EXPECT_TRUE(found);
}

}  // namespace

namespace {

// "closer" (S3's disk at a wall): the second run's value nearer the first's than the third's is.
json closer_check() {
  return {{"id", "corrected_closer"},
          {"type", "relation"},
          {"relation", "closer"},
          {"metric", "metrics.peak_overlap_over_radius"},
          {"runs", {"e_n=0", "e_n=1", "e_n=2"}},
          {"reason", "reference, candidate, alternative"}};
}

TEST(RelationCloser, PassesOnlyWhenTheCandidateIsNearerTheReference) {
  auto e = evaluate(closer_check(), {10.0, 10.5, 9.0});
  ASSERT_EQ(e.checks.size(), 1u);
  EXPECT_EQ(e.checks[0]["verdict"], "PASS");
  EXPECT_DOUBLE_EQ(e.checks[0]["value"].get<double>(), 0.5);
  e = evaluate(closer_check(), {10.0, 11.5, 9.0});  // overshoots by more than the alternative falls short
  EXPECT_EQ(e.checks[0]["verdict"], "FAIL");
  EXPECT_FALSE(e.passed);
  json two = closer_check();
  two["runs"] = {"e_n=0", "e_n=1"};
  EXPECT_THROW(evaluate(two, {10.0, 10.5}), ibdem::InputError);
}

}  // namespace

namespace {

// S3's reference: the registry reads h/a from the case (the sphere's centre z over its radius)
// and gives Brenner's series, which must reproduce his own table (reference_data/brenner_1961.json).
TEST(AnalyticReference, BrennerFromTheCaseMatchesHisTable) {
  const std::filesystem::path dir = std::filesystem::path(IBDEM_SOURCE_DIR) / "reference_data";
  ibdem::ReferenceStore refs(dir);
  std::ifstream in(dir / "brenner_1961.json");
  const json table = json::parse(in)["values"]["table"];
  for (std::size_t k = 0; k < table["alpha"].size(); ++k) {
    const double h_over_a = std::cosh(table["alpha"][k].get<double>());
    const json doc = {{"particles", {{{"diameter", 2.0}, {"position", {1.0, 1.0, h_over_a}}}}}};
    const auto v = refs.resolve({{"analytic", "brenner_wall_correction"}}, doc, "h/a");
    EXPECT_NEAR(v.value, table["lambda"][k].get<double>(), 1e-4 * table["lambda"][k].get<double>()) << h_over_a;
  }
}

}  // namespace
