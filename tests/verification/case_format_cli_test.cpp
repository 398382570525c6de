// The case format through the real executable: `ibdem schema` prints the committed schema,
// `ibdem verify --list` lists every benchmark and runs nothing, --only takes ids, --set reaches
// keys absent from the file, and a dry case needs no lattice.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/verification/cli_process.hpp"

namespace ibdem::test {
namespace {

const fs::path kSource = IBDEM_SOURCE_DIR;

TEST(CaseFormatCli, SchemaPrintsTheCommittedFile) {
  TempDir tmp;
  const RunResult r = run_ibdem({"schema"}, tmp.path());
  EXPECT_EQ(r.status.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, read_text(kSource / "verification" / "cases" / "case.schema.json"));
  EXPECT_TRUE(json::parse(r.out).is_object());
}

std::size_t benchmark_count() {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(kSource / "verification" / "benchmarks"))
    if (e.path().extension() == ".json") ++n;
  return n;
}

TEST(CaseFormatCli, VerifyListPrintsEveryBenchmarkAlignedAndRunsNothing) {
  TempDir tmp;
  const RunResult r = run_ibdem({"verify", "--list"}, tmp.path());
  EXPECT_EQ(r.status.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), benchmark_count() + 1) << r.out;
  EXPECT_EQ(lines[0].rfind("ID ", 0), 0u) << lines[0];
  const std::size_t name_col = lines[0].find("NAME");
  const std::size_t label_col = lines[0].find("LABEL");
  bool saw_d1 = false;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    EXPECT_NE(l[0], ' ') << l;
    EXPECT_NE(l[name_col], ' ') << "NAME column not aligned: " << l;
    EXPECT_EQ(l[name_col - 1], ' ') << l;
    EXPECT_EQ(l.compare(label_col, 14, "verification: "), 0) << "label column not aligned: " << l;
    EXPECT_TRUE(l.find(" runs, ") != std::string::npos || l.find(" run, ") != std::string::npos) << l;
    EXPECT_NE(l.find("acceptance: "), std::string::npos) << l;
    if (l.rfind("D1 ", 0) == 0) {
      saw_d1 = true;
      EXPECT_EQ(l.compare(name_col, 4, "dkt "), 0) << l;
    }
  }
  EXPECT_TRUE(saw_d1);
  EXPECT_FALSE(fs::exists(tmp / "results"));
  // --only filters by id (any case) or name.
  const RunResult one = run_ibdem({"verify", "--list", "--only", "d1", "--only", "poiseuille"}, tmp.path());
  EXPECT_EQ(one.status.code, 0) << one.err;
  const auto two = lines_of(one.out);
  ASSERT_EQ(two.size(), 3u) << one.out;
  EXPECT_EQ(two[1].rfind("B1 ", 0), 0u) << one.out;  // the suite's order
  EXPECT_EQ(two[2].rfind("D1 ", 0), 0u) << one.out;
}

json format_dry_case() {
  return json::parse(R"({
    "name": "format_dry", "domain": { "width": 10.0, "height": 10.0 }, "fluid": null,
    "particles": [ { "diameter": 1.0, "mass": 1.0, "position": [5.0, 5.0], "velocity": [1.0, 0.0] } ],
    "run": { "end_time": 0.1, "dt": 0.01 } })");
}

TEST(CaseFormatCli, ADryCaseRunsWithoutCellsAndWarnsWhenGivenThem) {
  TempDir tmp;
  write_text(tmp / "case.json", format_dry_case().dump());
  RunResult r = run_ibdem({"run", "case.json", "--out", "out", "--quiet"}, tmp.path());
  EXPECT_EQ(r.status.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_TRUE(fs::exists(tmp / "out" / "summary.json"));
  json with_cells = format_dry_case();
  with_cells["domain"]["cells_across_width"] = 100;
  write_text(tmp / "case2.json", with_cells.dump());
  r = run_ibdem({"run", "case2.json", "--out", "out2", "--quiet"}, tmp.path());
  EXPECT_EQ(r.status.code, 0) << r.err;
  EXPECT_EQ(r.err, "ibdem: warning: domain.cells_across_width is ignored without a fluid (\"fluid\": null)\n");
  EXPECT_EQ(read_text(tmp / "out" / "timeseries.csv"), read_text(tmp / "out2" / "timeseries.csv"));
}

TEST(CaseFormatCli, SetReachesKeysAbsentFromTheFile) {
  TempDir tmp;
  write_text(tmp / "case.json", format_dry_case().dump());
  // Neither "contact" nor "gravity" is in the file.
  const RunResult r = run_ibdem({"run", "case.json", "--out", "out", "--quiet", "--set", "contact.restitution=0.5",
                                 "--set", "gravity=[0,-1]", "--set", "run.analysis=[]"},
                                tmp.path());
  EXPECT_EQ(r.status.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(tmp / "out" / "summary.json"));
}

}  // namespace
}  // namespace ibdem::test
