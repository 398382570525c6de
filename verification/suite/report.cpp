// VALIDATION.md: the summary table of every check first, then one section per benchmark with its
// requirement, set-up, checks, convergence tables and figures (BENCHMARKS.md §E).

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <set>
#include <sstream>

#include "verification/run/json_io.hpp"
#include "verification/suite/process.hpp"
#include "verification/suite/suite.hpp"
#include "verification/suite/tune.hpp"

namespace ibdem {

namespace fs = std::filesystem;

namespace {

std::string num(const json& v, int prec = 4) {
  if (v.is_null()) return "—";
  if (v.is_string()) return v.get<std::string>();
  if (!v.is_number()) return v.dump();
  const double x = v.get<double>();
  if (std::isnan(x)) return "n/a";
  std::ostringstream ss;
  const double ax = std::abs(x);
  if (ax != 0.0 && (ax < 1e-3 || ax >= 1e5)) {
    ss.precision(prec - 1);
    ss << std::scientific << x;
  } else {
    ss.precision(prec + 1);
    ss << x;
  }
  return ss.str();
}

std::string anchor(const std::string& s) {
  std::string a;
  for (char c : s) {
    if (std::isalnum(static_cast<unsigned char>(c))) a += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    else if (c == ' ' || c == '-' || c == '_') a += c == ' ' ? '-' : c;
  }
  return a;
}

std::string escape_cell(std::string s) {
  for (std::size_t p = 0; (p = s.find('|', p)) != std::string::npos; p += 2) s.replace(p, 1, "\\|");
  for (auto& c : s)
    if (c == '\n') c = ' ';
  return s;
}

bool draw_figures(const fs::path& results_file, const fs::path& fig_dir, const fs::path& source_dir) {
  std::string python = IBDEM_PYTHON;
  if (const char* env = std::getenv("IBDEM_PYTHON")) python = env;
  if (python.empty()) return false;
  const fs::path script = source_dir / "reports" / "make_figures.py";
  if (!fs::exists(script)) return false;
  const auto r = run_process({python, script.string(), results_file.string(), fig_dir.string()}, false);
  return r.exit_code == 0;
}

// The verdict of a check record as the tables show it: PASS plain, every other verdict in bold;
// a record that does not gate is "info (...)"; a known disagreement names itself.
std::string verdict_cell(const json& c) {
  std::string v = c["verdict"].get<std::string>();
  if (v == "XFAIL") v = "XFAIL (known disagreement)";
  if (v == "XPASS") v = "XPASS (claim reproduced: re-examine the finding)";
  if (!c["gating"].get<bool>()) v = "info (" + v + ")";
  return v == "PASS" ? v : "**" + v + "**";
}

std::string claim_outcome(const json& c) {
  const std::string v = c["verdict"];
  if (v == "XFAIL") return "NOT reproduced, a known disagreement: see Findings";
  if (v == "XPASS") return "reproduced although marked as a known disagreement: re-examine the finding";
  return v == "PASS" ? "reproduced" : "NOT reproduced";
}

// What a check measured, for the findings: its value and, for a sweep, the value of each run.
std::string measured(const json& c) {
  std::string text = "`" + c.value("metric", "") + "` " + num(c.value("value", json()));
  if (c["type"] == "relation") text = "`" + c.value("metric", "") + "` per run: ";
  if (c["type"] == "relation" && c.contains("table")) {
    std::string rows;
    for (const auto& row : c["table"]) rows += (rows.empty() ? "" : ", ") + row["run"].get<std::string>() + ": " + num(row["value"]);
    text += rows + " (" + c.value("tolerance", "") + " required; largest relative change " + num(c["value"], 3) + ")";
  }
  return text;
}

// "ID name" of a benchmark: its section heading and the link to it.
std::string benchmark_title(const json& b) { return b.value("id", "") + " " + b["name"].get<std::string>(); }

// What a known disagreement's verdict means for the run: an XPASS fails it only where it gates.
std::string findings_verdict_note(const json& c) {
  const bool gating = c["gating"].get<bool>();
  if (c["verdict"] == "XPASS")
    return gating ? " (the claim was reproduced: the finding must be re-examined; fails the run)"
                  : " (the claim was reproduced where it does not gate: the finding must be re-examined; informative: "
                    "does not fail the run)";
  return std::string(" (not reproduced, as the finding says; does not fail the run)") +
         (gating ? "" : ", not gated under this label");
}

// The known disagreements at the top of the report (BENCHMARKS.md "Known disagreements"): each
// XFAIL or XPASS check with what was measured and the finding that explains it.
void findings_section(std::ostringstream& md, const json& results) {
  std::ostringstream items;
  for (const auto& b : results["benchmarks"])
    for (const auto& c : b["checks"]) {
      if (c["verdict"] != "XFAIL" && c["verdict"] != "XPASS") continue;
      items << "- **" << benchmark_title(b) << " / " << c["id"].get<std::string>()
            << "** — " << c["verdict"].get<std::string>()
            << findings_verdict_note(c) << ".\n";
      items << "  *Claim:* " << c.value("claim", "") << ". *Measured:* " << measured(c) << ".\n";
      items << "  *Finding:* " << c.value("finding", "") << "\n";
    }
  if (items.str().empty()) return;
  md << "## Findings: known disagreements with the paper (claims it makes that this code does not reproduce)\n\n" << items.str() << "\n";
}

// One row per benchmark: the checks by verdict, with the known disagreements in their own columns.
void benchmark_summary(std::ostringstream& md, const json& results) {
  md << "| benchmark | pass | fail | informative | XFAIL | XPASS | verdict |\n|---|---|---|---|---|---|---|\n";
  for (const auto& b : results["benchmarks"]) {
    const json n = verdict_counts(b["checks"]);
    const std::string title = benchmark_title(b);
    md << "| [" << title << "](#" << anchor(title) << ") | " << n["pass"] << " | " << n["fail"] << " | " << n["informative"]
       << " | " << n["xfail"] << " | " << n["xpass"]
       << (n["xpass_informative"].get<int>() ? " (" + n["xpass_informative"].dump() + " informative)" : "") << " | "
       << (b["passed"].get<bool>() ? "PASS" : "**FAIL**") << " |\n";
  }
  md << "\n";
}

// The title and the verdict over every check.
void report_header(std::ostringstream& md, const json& results) {
  const json& meta = results["meta"];
  md << "# ibdem validation report\n\n";
  md << "Generated by `ibdem verify --label " << meta.value("label", "") << "`; do not edit by hand.\n\n";
  const json n = total_verdict_counts(results);
  const char* verdict = !results["passed"].get<bool>() ? "SOME CHECKS FAIL"
                        : n["xfail"].get<int>() ? "every check passed but the known disagreements"
                                                : "every check passed";
  md << "**Verdict: " << verdict << "** — " << verdict_counts_text(n) << ".\n\n";
}

// The table of the build and the machine.
void build_table(std::ostringstream& md, const json& results) {
  const json& meta = results["meta"];
  md << "| | |\n|---|---|\n";
  md << "| commit | `" << meta.value("commit", "") << "`" << (meta.value("working_tree_clean", false) ? "" : " (uncommitted changes)") << " |\n";
  md << "| version | " << meta.value("version", "") << " |\n";
  md << "| compiler | " << meta.value("compiler", "") << " |\n";
  md << "| build type, flags | " << meta.value("build_type", "") << ", `" << meta.value("flags", "") << "` |\n";
  md << "| machine | " << meta.value("machine", "") << " (" << meta.value("cores", 0) << " cores) |\n";
  md << "| threads | " << meta.value("threads", 0) << " |\n";
  md << "| date | " << meta.value("date", "") << " |\n";
  md << "| total wall time | " << num(meta.value("wall_seconds", 0.0), 4) << " s |\n\n";
}

// One row per check of every benchmark.
void check_summary(std::ostringstream& md, const json& results) {
  md << "| benchmark | check | run | ours | reference | tolerance | verdict |\n|---|---|---|---|---|---|---|\n";
  for (const auto& b : results["benchmarks"])
    for (const auto& c : b["checks"]) {
      md << "| [" << benchmark_title(b) << "](#" << anchor(benchmark_title(b)) << ") | " << c["id"].get<std::string>()
         << " | " << c.value("run", "") << " | " << num(c.value("value", json())) << " | "
         << num(c.value("reference", json())) << " | " << escape_cell(c.value("tolerance", "")) << " | "
         << verdict_cell(c) << " |\n";
    }
  md << "\n";
}

// The heading of a benchmark's section: title, requirement, set-up, case, run time and verdict.
void benchmark_heading(std::ostringstream& md, const json& b) {
  md << "## " << benchmark_title(b) << "\n\n";
  if (b.contains("title")) md << "**" << b["title"].get<std::string>() << "**\n\n";
  if (b.contains("requirement")) md << "*Requirement:* " << b["requirement"].get<std::string>() << "\n\n";
  if (b.contains("setup")) md << "*Set-up:* " << b["setup"].get<std::string>() << "\n\n";
  md << "Case `verification/cases/" << b["case"].get<std::string>() << "`, label `" << b["label"].get<std::string>()
     << "`; " << b["runs"].size() << " run(s), "
     << num(b.value("run_seconds", b.value("wall_seconds", json())), 3) << " s of run time (sum over its runs)";
  if (!b["mean_mlups"].is_null()) md << ", mean " << num(b["mean_mlups"], 3) << " MLUPS";
  md << ". Verdict: **" << (b["passed"].get<bool>() ? "PASS" : "FAIL") << "**.\n\n";
}

// Lattice parameters of each run (physical and lattice units side by side), if any run has them.
void lattice_table(std::ostringstream& md, const json& b) {
  bool any_lattice = false;
  for (const auto& r : b["runs"]) any_lattice = any_lattice || (r.contains("summary") && r["summary"].contains("lattice") && r["summary"]["lattice"].contains("nx"));
  if (!any_lattice) return;
  md << "| run | nx × ny | dx | dt | tau | steps | wall s | MLUPS |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : b["runs"]) {
    if (!r.contains("summary")) continue;
    const auto& l = r["summary"]["lattice"];
    const auto& p = r["summary"]["performance"];
    md << "| " << r["label"].get<std::string>() << " | " << num(l.value("nx", json())) << " × " << num(l.value("ny", json()))
       << " | " << num(l.value("dx", json())) << " | " << num(l.value("dt", json())) << " | " << num(l.value("tau", json()))
       << " | " << num(l.value("steps", json())) << " | " << num(p.value("wall_seconds", json()), 3) << " | "
       << num(p.value("mlups", json()), 3) << " |\n";
  }
  md << "\n";
}

// The checks of a benchmark, one row each.
void checks_table(std::ostringstream& md, const json& b) {
  md << "| check | run | metric | ours | reference (source) | paper | tolerance | verdict |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : b["checks"]) {
    std::string ref = num(c.value("reference", json()));
    if (c.contains("reference_source")) ref += " (" + c["reference_source"].get<std::string>() + (c.contains("tag") ? ", [" + c["tag"].get<std::string>() + "]" : "") + ")";
    std::string paper = c.contains("paper") ? num(c["paper"]) : "—";
    if (c.contains("error_ratio")) paper += " (our error / paper's: " + num(c["error_ratio"], 2) + ")";
    md << "| " << c["id"].get<std::string>() << " | " << c.value("run", "") << " | `" << c.value("metric", "") << "` | "
       << num(c.value("value", json()))
       << (c.contains("error") && c["error"].is_number() ? " (error " + num(c["error"], 2) + ")" : std::string())
       << " | " << escape_cell(ref) << " | " << escape_cell(paper) << " | "
       << escape_cell(c.value("tolerance", "")) << " | " << verdict_cell(c) << " |\n";
  }
  md << "\n";
}

// The per-run table of a sweep check (an order check: spacing, error and local order).
void sweep_table(std::ostringstream& md, const json& c) {
  const bool order = c["type"] == "order";
  md << "\n| run | " << (order ? "h | error | local order" : "value") << " |\n|---|" << (order ? "---|---|---|" : "---|") << "\n";
  for (const auto& row : c["table"]) {
    md << "| " << row["run"].get<std::string>() << " | ";
    if (order) md << num(row["h"]) << " | " << num(row["error"]) << " | " << num(row.value("local_order", json()), 3) << " |\n";
    else md << num(row["value"]) << " |\n";
  }
  if (order) md << "\nObserved order (least-squares slope of log error against log h): **" << num(c["value"], 3) << "**.\n";
  md << "\n";
}

// Under the checks table: each check's reason or claim (once per id), its sweep table and its
// tuning study.
void check_details(std::ostringstream& md, const json& b) {
  std::set<std::string> explained;
  for (const auto& c : b["checks"]) {
    if ((!c.value("reason", "").empty() || !c.value("claim", "").empty()) &&
        explained.insert(c["id"].get<std::string>()).second) {
      md << "- **" << c["id"].get<std::string>() << "** ";
      if (!c.value("claim", "").empty()) md << "(claim: " << c["claim"].get<std::string>() << "; " << claim_outcome(c) << ") ";
      md << c.value("reason", "") << "\n";
      if (c.contains("finding")) md << "  *Finding (known disagreement):* " << c["finding"].get<std::string>() << "\n";
    }
    if (c.contains("table")) sweep_table(md, c);
    if (c.contains("tune")) md << "\n" << tune_markdown(c["tune"], "figures");
  }
}

// The figures of a benchmark, or a note for each that could not be drawn.
void figure_links(std::ostringstream& md, const json& b, bool figures_ok, const fs::path& fig_dir) {
  for (const auto& f : b["figures"]) {
    if (figures_ok && fs::exists(fig_dir / f["file"].get<std::string>()))
      md << "![" << f.value("title", "") << "](figures/" << f["file"].get<std::string>() << ")\n\n";
    else
      md << "*(figure " << f["file"].get<std::string>() << " not drawn: no Python with matplotlib)*\n\n";
    if (f.contains("caption")) md << "*" << f["caption"].get<std::string>() << "*\n\n";
  }
}

void benchmark_section(std::ostringstream& md, const json& b, bool figures_ok, const fs::path& fig_dir) {
  benchmark_heading(md, b);
  lattice_table(md, b);
  for (const auto& r : b["runs"])
    if (r.contains("error")) md << "- run `" << r["label"].get<std::string>() << "` failed: " << r["error"].get<std::string>() << "\n";
  checks_table(md, b);
  check_details(md, b);
  if (b.contains("notes")) md << "\n" << b["notes"].get<std::string>() << "\n\n";
  figure_links(md, b, figures_ok, fig_dir);
}

}  // namespace

json total_verdict_counts(const json& results) {
  json total = verdict_counts(json::array());
  for (const auto& b : results["benchmarks"]) {
    const json counts = verdict_counts(b["checks"]);  // a named object: items() does not keep a temporary alive
    for (const auto& [key, n] : counts.items()) total[key] = total[key].get<int>() + n.get<int>();
  }
  return total;
}

std::string verdict_counts_text(const json& n) {
  const int xpass_info = n["xpass_informative"], xpass_gating = n["xpass"].get<int>() - xpass_info;
  std::string text = std::to_string(n["pass"].get<int>()) + " passed, " + std::to_string(n["fail"].get<int>()) + " failed";
  if (n["informative"].get<int>()) text += ", " + std::to_string(n["informative"].get<int>()) + " informative (reported, not gated)";
  if (n["xfail"].get<int>()) text += ", " + std::to_string(n["xfail"].get<int>()) + " known disagreement(s) with the paper (XFAIL)";
  if (xpass_gating) text += ", " + std::to_string(xpass_gating) + " known disagreement(s) now reproduced (XPASS, fails the run)";
  if (xpass_info)
    text += ", " + std::to_string(xpass_info) +
            " known disagreement(s) reproduced where it does not gate (XPASS, informative: does not fail the run)";
  return text;
}

void write_report(const json& results, const fs::path& out_dir, const fs::path& source_dir, const std::string& changes) {
  const fs::path fig_dir = out_dir / "figures";
  fs::create_directories(fig_dir);
  const bool figures_ok = draw_figures(out_dir / "results.json", fig_dir, source_dir);
  std::ostringstream md;
  report_header(md, results);
  md << changes;
  build_table(md, results);
  findings_section(md, results);
  md << "## Summary by benchmark\n\n";
  benchmark_summary(md, results);
  md << "## Summary of every check\n\n";
  check_summary(md, results);
  for (const auto& b : results["benchmarks"]) benchmark_section(md, b, figures_ok, fig_dir);
  write_file_atomic(out_dir / "VALIDATION.md", md.str());
}

}  // namespace ibdem
