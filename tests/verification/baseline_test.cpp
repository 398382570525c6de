// What changed since a baseline (verification/suite/baseline.hpp) on small hand-made results
// documents: every kind of change, the Markdown section, the refused inputs; and through the
// real executable: `ibdem compare` and its exit codes, `verify --baseline`, bad inputs.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tests/verification/cli_process.hpp"
#include "verification/run/errors.hpp"
#include "verification/suite/baseline.hpp"

namespace ibdem::test {
namespace {

json check(const std::string& id, const std::string& run, const std::string& verdict, double value,
           bool gating = true) {
  return {{"id", id}, {"run", run}, {"verdict", verdict}, {"value", value}, {"gating", gating}, {"type", "scalar"}};
}

json run(const std::string& label, double metric, double wall_seconds = 1.0) {
  return {{"label", label},
          {"summary",
           {{"metrics", {{"drag", metric}, {"history", {1.0, 2.0}}}},
            {"status", "ok"},
            {"performance", {{"wall_seconds", wall_seconds}, {"mlups", 10.0 / wall_seconds}}}}}};
}

json benchmark(const std::string& name, const std::string& id, json runs, json checks) {
  return {{"name", name},     {"id", id},          {"runs", std::move(runs)}, {"checks", std::move(checks)},
          {"passed", true},   {"run_seconds", 2.0}, {"mean_mlups", 5.0}};
}

// Two benchmarks: B1 with two runs and a per-run check on each, C1 with one run and a sweep check.
json results(const std::string& commit = "abc1234") {
  return {{"meta", {{"commit", commit}, {"label", "verification"}, {"wall_seconds", 10.0}, {"date", "d1"}}},
          {"passed", true},
          {"benchmarks",
           {benchmark("poiseuille", "B1", {run("N=8", 1.0), run("N=16", 2.0)},
                      {check("slip", "N=8", "PASS", 0.1), check("slip", "N=16", "PASS", 0.2)}),
            benchmark("single_disk", "C1", {run("base", 3.0)}, {check("order", "sweep", "PASS", 2.0)})}}};
}

json& bench(json& doc, int k) { return doc["benchmarks"][k]; }

TEST(Baseline, IdenticalDocumentsShowNoChange) {
  const BaselineComparison c = compare_results(results(), results());
  EXPECT_TRUE(c.worse.empty() && c.better.empty() && c.moved.empty() && c.added.empty() && c.removed.empty());
  EXPECT_FALSE(c.worsened());
  EXPECT_EQ(c.checks_compared, 3);
  EXPECT_EQ(c.values_compared, 3 * 3 + 3);  // drag and two history entries per run, a value per check
  const std::string md = comparison_markdown(c, baseline_origin("base/results.json", results()));
  EXPECT_EQ(md.rfind("## Changes since the baseline\n", 0), 0u) << md;
  EXPECT_NE(md.find("Baseline `base/results.json` (commit `abc1234`, label `verification`)"), std::string::npos) << md;
  EXPECT_NE(md.find("**No change:** 3 checks and 12 values compared"), std::string::npos) << md;
  EXPECT_EQ(md.find("###"), std::string::npos) << md;
}

TEST(Baseline, TimingsNeverMove) {
  json now = results();
  for (auto& b : now["benchmarks"]) {
    b["run_seconds"] = 99.0;
    b["mean_mlups"] = 0.5;
    for (auto& r : b["runs"]) r["summary"]["performance"] = {{"wall_seconds", 50.0}, {"mlups", 0.2}, {"steps_per_second", 1}};
  }
  now["meta"]["wall_seconds"] = 1000.0;
  now["meta"]["date"] = "d2";
  now["meta"]["commit"] = "def5678";
  const BaselineComparison c = compare_results(results(), now);
  EXPECT_TRUE(c.moved.empty());
  EXPECT_TRUE(c.added.empty() && c.removed.empty());
  EXPECT_EQ(c.counts()["values_moved"], 0);
}

TEST(Baseline, AWorseVerdictIsListedWorstFirstAndPassToFailAheadOfTheRest) {
  json old = results(), now = results();
  bench(now, 0)["checks"][0]["verdict"] = "XPASS";  // PASS -> XPASS: worse
  bench(now, 1)["checks"][0]["verdict"] = "FAIL";   // PASS -> FAIL: worst, listed first
  bench(old, 0)["checks"][1]["verdict"] = "FAIL";   // FAIL -> PASS: better
  const BaselineComparison c = compare_results(old, now);
  ASSERT_EQ(c.worse.size(), 2u);
  EXPECT_TRUE(c.worsened());
  EXPECT_EQ(c.worse[0].benchmark, "C1 single_disk");
  EXPECT_EQ(c.worse[0].before + ">" + c.worse[0].after, "PASS>FAIL");
  EXPECT_EQ(c.worse[1].after, "XPASS");
  ASSERT_EQ(c.better.size(), 1u);
  EXPECT_EQ(c.better[0].check + " " + c.better[0].run + " " + c.better[0].after, "slip N=16 PASS");
  const std::string md = comparison_markdown(c, baseline_origin("b.json", old));
  const auto table = md.find("### Verdicts that changed, worst first");
  ASSERT_NE(table, std::string::npos) << md;
  EXPECT_LT(md.find("| worse | C1 single_disk | order | sweep | PASS | **FAIL** |"), md.find("| worse | B1 poiseuille"));
  EXPECT_LT(md.find("| worse | B1 poiseuille | slip | N=8 | PASS | **XPASS** |"), md.find("| better |"));
  EXPECT_NE(md.find("**2 verdict(s) worse, 1 better;"), std::string::npos) << md;
}

TEST(Baseline, AnImprovedVerdictAloneIsNoWorsening) {
  json old = results();
  bench(old, 1)["checks"][0]["verdict"] = "XFAIL";
  const BaselineComparison c = compare_results(old, results());
  EXPECT_FALSE(c.worsened());
  ASSERT_EQ(c.better.size(), 1u);
  EXPECT_EQ(c.counts()["verdicts_better"], 1);
}

TEST(Baseline, AValueMovedAboveTheThresholdIsListedBelowItIsNot) {
  json now = results();
  bench(now, 0)["runs"][0]["summary"]["metrics"]["drag"] = 1.0 + 1e-6;   // moved
  bench(now, 0)["runs"][1]["summary"]["metrics"]["drag"] = 2.0 + 1e-12;  // below 1e-9 relative
  bench(now, 1)["checks"][0]["value"] = 2.5;                              // a check's value
  bench(now, 1)["runs"][0]["summary"]["metrics"]["history"][1] = nullptr; // became NaN
  const BaselineComparison c = compare_results(results(), now);
  ASSERT_EQ(c.moved.size(), 3u);
  EXPECT_EQ(c.moved[0].run + " " + c.moved[0].what, "N=8 metrics.drag");
  EXPECT_EQ(c.moved[1].what, "metrics.history.1");
  EXPECT_EQ(c.moved[2].what, "check order");
  EXPECT_FALSE(c.worsened());
  json in_memory = now;  // a NaN not yet written out is the null of the file
  bench(in_memory, 1)["runs"][0]["summary"]["metrics"]["history"][1] = NAN;
  bench(in_memory, 1)["checks"][0]["value"] = NAN;
  json written = now;
  bench(written, 1)["checks"][0]["value"] = nullptr;
  EXPECT_TRUE(compare_results(written, in_memory).moved.empty());
  EXPECT_EQ(compare_results(results(), now, 1e-3).moved.size(), 2u);  // --moved 1e-3: 1e-6 is not
  EXPECT_EQ(compare_results(results(), now, 0.0).moved.size(), 4u);   // --moved 0: any change
  const std::string md = comparison_markdown(c, baseline_origin("b.json", results()));
  EXPECT_NE(md.find("### Values that moved (3)"), std::string::npos) << md;
  EXPECT_NE(md.find("#### B1 poiseuille: 1 value\n"), std::string::npos) << md;
  EXPECT_NE(md.find("| N=8 | `metrics.drag` | 1 | 1.000001 | +1e-06 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| base | `metrics.history.1` | 2 | n/a | n/a |"), std::string::npos) << md;
  EXPECT_NE(md.find("| sweep | `check order` | 2 | 2.5 | +0.25 |"), std::string::npos) << md;
}

TEST(Baseline, AValueThatLeavesZeroMovesAndManyAreFoldedButAllListed) {
  json old = results(), now = results();
  json& m_old = bench(old, 0)["runs"][0]["summary"]["metrics"];
  json& m_now = bench(now, 0)["runs"][0]["summary"]["metrics"];
  for (int k = 0; k < 30; ++k) {
    std::string key = "m";
    key += std::to_string(k);
    m_old[key] = 0.0;
    m_now[key] = 1.0 + k;
  }
  const BaselineComparison c = compare_results(old, now);
  ASSERT_EQ(c.moved.size(), 30u);
  const std::string md = comparison_markdown(c, baseline_origin("b.json", old));
  EXPECT_NE(md.find("<details><summary>30 values of B1 poiseuille</summary>"), std::string::npos) << md;
  EXPECT_NE(md.find("| N=8 | `metrics.m29` | 0 | 30 | from 0 |"), std::string::npos) << md;
}

TEST(Baseline, BenchmarksRunsChecksAndMetricsAddedAndRemoved) {
  json old = results(), now = results();
  now["benchmarks"].push_back(benchmark("marker_count", "C2", json::array(), json::array()));
  old["benchmarks"].push_back(benchmark("dkt", "D1", json::array(), json::array()));
  bench(now, 0)["runs"].push_back(run("N=32", 4.0));
  bench(old, 1)["runs"].push_back(run("old_run", 4.0));
  bench(now, 1)["checks"].push_back(check("spread", "sweep", "PASS", 0.0));
  bench(old, 0)["checks"].push_back(check("gone", "N=8", "FAIL", 0.0));
  bench(now, 1)["runs"][0]["summary"]["metrics"]["lift"] = 0.1;
  bench(now, 1)["runs"][0]["summary"]["metrics"].erase("drag");
  const BaselineComparison c = compare_results(old, now);
  EXPECT_FALSE(c.worsened()) << "a check removed is no worse verdict";
  const json n = c.counts();
  EXPECT_EQ(n["added"], json({{"benchmark", 1}, {"run", 1}, {"check", 1}, {"metric", 1}})) << n.dump();
  EXPECT_EQ(n["removed"], json({{"benchmark", 1}, {"run", 1}, {"check", 1}, {"metric", 1}})) << n.dump();
  const std::string md = comparison_markdown(c, baseline_origin("b.json", old));
  for (const char* line : {"- added 1 benchmark: C2 marker_count\n", "- added 1 run:\n  - B1 poiseuille: `N=32`\n",
                           "- added 1 check:\n  - C1 single_disk: `spread [sweep]`\n",
                           "- added 1 metric:\n  - C1 single_disk: `base: metrics.lift`\n", "- removed 1 benchmark: D1 dkt\n",
                           "- removed 1 run:\n  - C1 single_disk: `old_run`\n",
                           "- removed 1 check:\n  - B1 poiseuille: `gone [N=8]`\n",
                           "- removed 1 metric:\n  - C1 single_disk: `base: metrics.drag`\n"})
    EXPECT_NE(md.find(line), std::string::npos) << line << "\n" << md;
  EXPECT_NE(md.find("; added: 1 benchmark, 1 run, 1 check, 1 metric; removed: "), std::string::npos) << md;
}

// The message of the InputError that read_results_file throws for a file with this content.
std::string refusal(const std::string& content, bool write = true) {
  TempDir tmp;
  if (write) write_text(tmp / "r.json", content);
  try {
    read_results_file(tmp / "r.json");
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), (tmp / "r.json").string());
    return e.reason();
  }
  return "";
}

TEST(Baseline, ReadsAResultsFileOfItsSchemaVersionOnly) {
  EXPECT_EQ(refusal(results().dump()), "");  // no schema_version: version 1
  json v1 = results();
  v1["meta"]["schema_version"] = 1;
  EXPECT_EQ(refusal(v1.dump()), "");
  v1["meta"]["schema_version"] = 2;
  EXPECT_NE(refusal(v1.dump()).find("has meta.schema_version 2, this ibdem reads version 1 only"), std::string::npos);
  EXPECT_NE(refusal("", false).find("no such file"), std::string::npos);
  EXPECT_NE(refusal("{\"meta\": ").find("malformed JSON"), std::string::npos) << refusal("{\"meta\": ");
  EXPECT_NE(refusal("{\"name\": \"a case\"}").find("is not a results file"), std::string::npos);
  EXPECT_NE(refusal("{\"meta\": {}, \"benchmarks\": [{}]}").find("a benchmark without a \"name\""), std::string::npos);
}

// --- through the executable ---

struct Files {
  TempDir tmp;
  Files(const json& a, const json& b) {
    write_text(tmp / "a.json", a.dump(1));
    write_text(tmp / "b.json", b.dump(1));
  }
};

TEST(CompareCli, PrintsTheSectionAndExitsZeroWithoutAWorseVerdict) {
  json now = results();
  bench(now, 0)["runs"][0]["summary"]["metrics"]["drag"] = 1.5;
  Files f(results(), now);
  const RunResult r = run_ibdem({"compare", "a.json", "b.json"}, f.tmp.path());
  EXPECT_EQ(r.status.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, comparison_markdown(compare_results(results(), now), baseline_origin("a.json", results())));
  EXPECT_NE(r.out.find("| N=8 | `metrics.drag` | 1 | 1.5 | +0.5 |"), std::string::npos) << r.out;
  EXPECT_EQ(run_ibdem({"compare", "a.json", "b.json", "--moved", "0.6"}, f.tmp.path()).out.find("Values that moved"),
            std::string::npos);
  EXPECT_EQ(run_ibdem({"compare", "a.json", "a.json"}, f.tmp.path()).status.code, 0);
}

TEST(CompareCli, ExitsOneWhenAVerdictGotWorse) {
  json now = results();
  bench(now, 1)["checks"][0]["verdict"] = "XFAIL";  // PASS -> XFAIL is worse too
  Files f(results(), now);
  const RunResult r = run_ibdem({"compare", "a.json", "b.json"}, f.tmp.path());
  EXPECT_EQ(r.status.code, 1) << r.err;
  EXPECT_NE(r.out.find("| worse | C1 single_disk | order | sweep | PASS | **XFAIL** |"), std::string::npos) << r.out;
  EXPECT_EQ(run_ibdem({"compare", "b.json", "a.json"}, f.tmp.path()).status.code, 0) << "the other way is better";
}

TEST(CompareCli, BadInputsExitTwoWithOneLineNamingTheFile) {
  json v2 = results();
  v2["meta"]["schema_version"] = 2;
  Files f(results(), v2);
  write_text(f.tmp / "case.json", "{\"name\": \"x\"}");
  write_text(f.tmp / "broken.json", "[1, ");
  const std::vector<std::pair<std::vector<std::string>, std::string>> rows = {
      {{"compare", "a.json", "missing.json"}, "missing.json: no such file"},
      {{"compare", "case.json", "a.json"}, "case.json: is not a results file"},
      {{"compare", "broken.json", "a.json"}, "broken.json"},
      {{"compare", "a.json", "b.json"}, "b.json: has meta.schema_version 2"},
      {{"compare", "a.json"}, "compare: needs exactly two results files"},
      {{"compare", "a.json", "a.json", "--moved", "-1"}, "--moved: is \"-1\", allowed a number >= 0"},
      {{"compare", "a.json", "a.json", "--out", "x"}, "--out: is no option of ibdem compare (allowed: --moved)"},
      {{"verify", "--baseline", "missing.json", "--only", "A1"}, "missing.json: no such file"},
      {{"verify", "--baseline", "b.json", "--only", "A1"}, "b.json: has meta.schema_version 2"},
      {{"verify", "--moved", "0.1", "--only", "A1"}, "--moved: is an option of --baseline"},
      {{"verify", "--baseline", "a.json", "--plan", "p"}, "--baseline: has no effect with --plan"},
      {{"collect", ".", "--baseline", "case.json"}, "case.json: is not a results file"},
      {{"run", "x.json", "--baseline", "a.json"}, "--baseline: is an option of ibdem verify and ibdem collect"},
  };
  for (const auto& [args, message] : rows) {
    const RunResult r = run_ibdem(args, f.tmp.path(), std::chrono::seconds(60));
    EXPECT_EQ(r.status.code, 2) << args[0] << " " << args[1] << ": " << r.err;
    const auto lines = lines_of(r.err);
    ASSERT_EQ(lines.size(), 1u) << r.err;
    EXPECT_EQ(lines[0].rfind("ibdem: error: ", 0), 0u) << lines[0];
    EXPECT_NE(lines[0].find(message), std::string::npos) << "\"" << message << "\" not in: " << lines[0];
    EXPECT_EQ(r.out, "");
    EXPECT_FALSE(fs::exists(f.tmp / "results"));
  }
}

// verify --baseline on the quickest benchmark: the section after the verdict line, meta.baseline
// in results.json, the exit status that of the checks alone.
TEST(VerifyBaselineCli, WritesTheSectionAtTheTopAndRecordsTheBaseline) {
  TempDir tmp;
  const std::vector<std::string> quick = {"verify", "--only", "A1", "--quiet", "--threads", "1"};
  auto with = [&](std::vector<std::string> tail) {
    std::vector<std::string> a = quick;
    a.insert(a.end(), tail.begin(), tail.end());
    return a;
  };
  ASSERT_EQ(run_ibdem(with({"--out", "first"}), tmp.path()).status.code, 0);
  const json first = json::parse(read_text(tmp / "first" / "results.json"));
  EXPECT_EQ(first["meta"]["schema_version"], 1);
  json worse_baseline = first;  // a baseline whose first check failed: now it is better
  worse_baseline["benchmarks"][0]["checks"][0]["verdict"] = "FAIL";
  write_text(tmp / "old.json", worse_baseline.dump());

  const RunResult same = run_ibdem(with({"--out", "second", "--baseline", "first/results.json"}), tmp.path());
  ASSERT_EQ(same.status.code, 0) << same.err;
  const std::string md = read_text(tmp / "second" / "VALIDATION.md");
  const auto verdict = md.find("**Verdict: "), section = md.find("## Changes since the baseline");
  ASSERT_NE(section, std::string::npos) << md;
  EXPECT_LT(verdict, section);
  EXPECT_LT(section, md.find("| commit |"));
  EXPECT_NE(md.find("**No change:** ", section), std::string::npos) << md.substr(section, 600);
  const json second = json::parse(read_text(tmp / "second" / "results.json"));
  const json& b = second["meta"]["baseline"];
  EXPECT_EQ(b["path"], "first/results.json");
  EXPECT_EQ(b["commit"], first["meta"]["commit"]);
  EXPECT_EQ(b["label"], "verification");
  EXPECT_EQ(b["moved"], 1e-9);
  EXPECT_EQ(b["counts"]["verdicts_worse"], 0);

  const RunResult better = run_ibdem(with({"--out", "third", "--baseline", "old.json", "--moved", "0.5"}), tmp.path());
  EXPECT_EQ(better.status.code, 0) << better.err;
  const json third = json::parse(read_text(tmp / "third" / "results.json"));
  EXPECT_EQ(third["meta"]["baseline"]["counts"]["verdicts_better"], 1);
  EXPECT_EQ(third["meta"]["baseline"]["moved"], 0.5);
  EXPECT_NE(read_text(tmp / "third" / "VALIDATION.md").find("| better | A1 dry_elastic |"), std::string::npos);
}

}  // namespace
}  // namespace ibdem::test
