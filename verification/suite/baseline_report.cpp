// The "Changes since the baseline" section (baseline.hpp comparison_markdown): short when little
// changed, tables grouped by benchmark when much did, a long table folded but never cut.

#include <cmath>
#include <cstdio>
#include <sstream>

#include "verification/suite/baseline.hpp"

namespace ibdem {

namespace {

using Comparison = BaselineComparison;

// Above this many moved values a benchmark's table is folded (<details>), still listed whole.
constexpr std::size_t kFoldRows = 20;

std::string cell(std::string s) {
  for (std::size_t p = 0; (p = s.find('|', p)) != std::string::npos; p += 2) s.replace(p, 1, "\\|");
  return s;
}

std::string value_text(const json& v) {
  if (v.is_null()) return "n/a";
  if (!v.is_number()) return v.dump();
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v.get<double>());
  return buf;
}

std::string relative_change(const json& a, const json& b) {
  if (!a.is_number() || !b.is_number()) return "n/a";
  const double x = a.get<double>(), y = b.get<double>();
  if (x == 0.0) return "from 0";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%+.3g", (y - x) / std::abs(x));
  return buf;
}

std::string plural(std::size_t n, const std::string& word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

// "1 benchmark, 2 runs" of the entries of a list, by kind.
std::string kinds_text(const std::vector<Comparison::OneSided>& list) {
  std::string text;
  for (const char* kind : {"benchmark", "run", "check", "metric"}) {
    std::size_t n = 0;
    for (const auto& e : list) n += e.kind == kind;
    if (n) text += (text.empty() ? "" : ", ") + plural(n, kind);
  }
  return text;
}

void summary_line(std::ostringstream& md, const Comparison& c) {
  if (c.worse.empty() && c.better.empty() && c.moved.empty() && c.added.empty() && c.removed.empty()) {
    md << "**No change:** " << plural(c.checks_compared, "check") << " and " << plural(c.values_compared, "value")
       << " compared; every verdict is the same, no value moved, nothing was added or removed.\n\n";
    return;
  }
  md << "**" << c.worse.size() << " verdict(s) worse, " << c.better.size() << " better; " << c.moved.size() << " of "
     << plural(c.values_compared, "value") << " moved";
  if (!c.added.empty()) md << "; added: " << kinds_text(c.added);
  if (!c.removed.empty()) md << "; removed: " << kinds_text(c.removed);
  md << ".**\n\n";
}

void verdict_rows(std::ostringstream& md, const std::vector<Comparison::Verdict>& list, const char* direction) {
  for (const auto& v : list)
    md << "| " << direction << " | " << cell(v.benchmark) << " | " << cell(v.check) << " | " << cell(v.run) << " | "
       << v.before << " | **" << v.after << "**" << (v.gating ? "" : " (informative)") << " | "
       << value_text(v.value_before) << " → " << value_text(v.value_after) << " |\n";
}

void verdicts_section(std::ostringstream& md, const Comparison& c) {
  if (c.worse.empty() && c.better.empty()) return;
  md << "### Verdicts that changed, worst first\n\n"
     << "| | benchmark | check | run | baseline | now | value (baseline → now) |\n|---|---|---|---|---|---|---|\n";
  verdict_rows(md, c.worse, "worse");
  verdict_rows(md, c.better, "better");
  md << "\n";
}

void moved_table(std::ostringstream& md, const std::vector<const Comparison::Moved*>& rows) {
  md << "| run | value | baseline | now | relative change |\n|---|---|---|---|---|\n";
  for (const auto* m : rows)
    md << "| " << cell(m->run) << " | `" << cell(m->what) << "` | " << value_text(m->before) << " | "
       << value_text(m->after) << " | " << relative_change(m->before, m->after) << " |\n";
}

void moved_section(std::ostringstream& md, const Comparison& c) {
  if (c.moved.empty()) return;
  md << "### Values that moved (" << c.moved.size() << ")\n\n";
  for (std::size_t i = 0; i < c.moved.size();) {
    std::vector<const Comparison::Moved*> rows;
    const std::string& bench = c.moved[i].benchmark;
    for (; i < c.moved.size() && c.moved[i].benchmark == bench; ++i) rows.push_back(&c.moved[i]);
    md << "#### " << bench << ": " << plural(rows.size(), "value") << "\n\n";
    const bool fold = rows.size() > kFoldRows;
    if (fold) md << "<details><summary>" << rows.size() << " values of " << bench << "</summary>\n\n";
    moved_table(md, rows);
    md << (fold ? "\n</details>\n\n" : "\n");
  }
}

// One item per kind, and under it one line per benchmark with its entries:
// "- added 2 runs:\n  - B1 poiseuille: `a`, `b`".
void one_sided_lines(std::ostringstream& md, const std::vector<Comparison::OneSided>& list, const char* verb) {
  for (const char* kind : {"benchmark", "run", "check", "metric"}) {
    std::string lines, bench;
    std::size_t n = 0;
    for (const auto& e : list) {
      if (e.kind != kind) continue;
      ++n;
      if (e.what.empty()) {
        lines += (lines.empty() ? "" : ", ") + e.benchmark;
        continue;
      }
      lines += e.benchmark == bench ? ", " : "\n  - " + e.benchmark + ": ";
      lines += "`" + e.what + "`";
      bench = e.benchmark;
    }
    if (n) md << "- " << verb << " " << plural(n, kind) << ":" << (lines.rfind("\n", 0) == 0 ? "" : " ") << lines << "\n";
  }
}

}  // namespace

std::string comparison_markdown(const BaselineComparison& c, const json& origin) {
  std::ostringstream md;
  md << "## Changes since the baseline\n\n";
  md << "Baseline `" << origin.value("path", "") << "` (commit `" << origin.value("commit", "") << "`, label `"
     << origin.value("label", "") << "`). A value moved if |now − baseline| > " << value_text(c.moved_threshold)
     << " × |baseline|; timings (performance, run time, MLUPS) are never compared.\n\n";
  summary_line(md, c);
  verdicts_section(md, c);
  moved_section(md, c);
  if (!c.added.empty() || !c.removed.empty()) {
    md << "### Added and removed\n\n";
    one_sided_lines(md, c.added, "added");
    one_sided_lines(md, c.removed, "removed");
    md << "\n";
  }
  return md.str();
}

}  // namespace ibdem
