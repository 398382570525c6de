// The comparison of a results document with a baseline (baseline.hpp) and its Markdown section.

#include "verification/suite/baseline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "verification/run/errors.hpp"

namespace ibdem {

namespace fs = std::filesystem;

json read_results_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path.string(), "no such file (a results.json of ibdem verify or collect)");
  if (!fs::is_regular_file(path, ec)) throw InputError(path.string(), "is not a regular file (a results.json)");
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  const json doc = parse_json_strict(ss.str(), path.string());
  if (!doc.is_object() || !doc.contains("meta") || !doc["meta"].is_object() || !doc.contains("benchmarks") ||
      !doc["benchmarks"].is_array())
    throw InputError(path.string(), "is not a results file (no \"meta\" object and \"benchmarks\" array)");
  const json& version = doc["meta"].contains("schema_version") ? doc["meta"]["schema_version"] : json(1);
  if (version != results_schema_version)
    throw InputError(path.string(), "has meta.schema_version " + version.dump() + ", this ibdem reads version " +
                                        std::to_string(results_schema_version) + " only");
  for (const auto& b : doc["benchmarks"])
    if (!b.is_object() || !b.contains("name") || !b["name"].is_string())
      throw InputError(path.string(), "is not a results file (a benchmark without a \"name\")");
  return doc;
}

double parse_moved_threshold(const std::string& text) {
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(x >= 0.0) || !std::isfinite(x))
    throw InputError("--moved", "is \"" + text + "\", allowed a number >= 0 (the relative change above which a value moved)");
  return x;
}

json baseline_origin(const fs::path& path, const json& baseline) {
  const json& meta = baseline["meta"];
  return {{"path", path.string()}, {"commit", meta.value("commit", "unknown")}, {"label", meta.value("label", "")}};
}

namespace {

using Comparison = BaselineComparison;

std::string title_of(const json& b) {
  const std::string id = b.contains("id") && b["id"].is_string() ? b["id"].get<std::string>() : "";
  return (id.empty() ? "" : id + " ") + b["name"].get<std::string>();
}

std::string text_of(const json& j, const char* key) {
  return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : "";
}

// A value as results.json stores it: a NaN or an infinity of a document still in memory is the
// null it is written as.
json stored(const json& v) {
  return v.is_number_float() && !std::isfinite(v.get<double>()) ? json() : v;
}

// The numeric leaves of a summary by dotted path; null stands for a NaN. Timings are left out.
void numeric_leaves(const json& j, const std::string& path, std::map<std::string, json>& out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items())
      if (k != "performance") numeric_leaves(v, path.empty() ? k : path + "." + k, out);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) numeric_leaves(j[i], path + "." + std::to_string(i), out);
  } else if (j.is_number() || j.is_null()) {
    out[path] = stored(j);
  }
}

// j[key] if it is an array, else an empty one; a reference, so that pointers into it stay valid.
const json& array_at(const json& j, const char* key) {
  static const json none = json::array();
  return j.contains(key) && j[key].is_array() ? j[key] : none;
}

bool is_value(const json& v) { return v.is_number() || v.is_null(); }

bool moved(const json& a, const json& b, double threshold) {
  if (a.is_null() || b.is_null()) return a.is_null() != b.is_null();
  const double x = a.get<double>(), y = b.get<double>();
  return x != y && std::abs(y - x) > threshold * std::abs(x);
}

// Better verdicts rank lower: a known disagreement not reproduced (XFAIL) is expected, one
// reproduced (XPASS) fails a gating run, FAIL (or anything else) is worst.
int verdict_rank(const std::string& v) {
  if (v == "PASS") return 0;
  if (v == "XFAIL") return 1;
  if (v == "XPASS") return 2;
  return 3;
}

// The elements of an array keyed by key(element), the first of equal keys kept.
template <class Key>
std::map<std::string, const json*> index_by(const json& array, Key key) {
  std::map<std::string, const json*> out;
  for (const auto& e : array) out.emplace(key(e), &e);
  return out;
}

std::string run_key(const json& r) { return text_of(r, "label"); }
std::string check_key(const json& c) { return text_of(c, "id") + "\n" + text_of(c, "run"); }
std::string check_name(const json& c) { return text_of(c, "id") + " [" + text_of(c, "run") + "]"; }

void compare_metrics(Comparison& out, const std::string& title, const json& old_run, const json& new_run) {
  std::map<std::string, json> a, b;
  if (old_run.contains("summary")) numeric_leaves(old_run["summary"], "", a);
  if (new_run.contains("summary")) numeric_leaves(new_run["summary"], "", b);
  const std::string run = run_key(new_run);
  for (const auto& [path, v] : b) {
    const auto it = a.find(path);
    if (it == a.end()) {
      out.added.push_back({"metric", title, run + ": " + path});
      continue;
    }
    ++out.values_compared;
    if (moved(it->second, v, out.moved_threshold)) out.moved.push_back({title, run, path, it->second, v});
  }
  for (const auto& [path, v] : a)
    if (!b.count(path)) out.removed.push_back({"metric", title, run + ": " + path});
}

// Pairs the elements of two arrays by key(element): both(old, new) for each pair; the others are
// added or removed, as one_sided(element) names them.
template <class Key, class OneSided, class Both>
void match(Comparison& out, const json& old_list, const json& new_list, Key key, OneSided one_sided, Both both) {
  const auto old_index = index_by(old_list, key);
  const auto new_index = index_by(new_list, key);
  for (const auto& e : new_list) {
    const auto it = old_index.find(key(e));
    if (it == old_index.end()) out.added.push_back(one_sided(e));
    else both(*it->second, e);
  }
  for (const auto& e : old_list)
    if (!new_index.count(key(e))) out.removed.push_back(one_sided(e));
}

void compare_runs(Comparison& out, const std::string& title, const json& old_b, const json& new_b) {
  match(out, array_at(old_b, "runs"), array_at(new_b, "runs"), run_key,
        [&](const json& r) { return Comparison::OneSided{"run", title, run_key(r)}; },
        [&](const json& a, const json& b) { compare_metrics(out, title, a, b); });
}

void compare_check(Comparison& out, const std::string& title, const json& a, const json& c) {
  ++out.checks_compared;
  const std::string before = text_of(a, "verdict"), after = text_of(c, "verdict");
  const json va = stored(a.value("value", json())), vc = stored(c.value("value", json()));
  if (before != after) {
    const Comparison::Verdict v{title, text_of(c, "id"), text_of(c, "run"), before, after, va, vc,
                                c.value("gating", true)};
    (verdict_rank(after) > verdict_rank(before) ? out.worse : out.better).push_back(v);
  }
  if (is_value(va) && is_value(vc)) {
    ++out.values_compared;
    if (moved(va, vc, out.moved_threshold)) out.moved.push_back({title, text_of(c, "run"), "check " + text_of(c, "id"), va, vc});
  }
}

void compare_checks(Comparison& out, const std::string& title, const json& old_b, const json& new_b) {
  match(out, array_at(old_b, "checks"), array_at(new_b, "checks"), check_key,
        [&](const json& c) { return Comparison::OneSided{"check", title, check_name(c)}; },
        [&](const json& a, const json& c) { compare_check(out, title, a, c); });
}

// PASS -> FAIL first, then the largest fall; improvements the largest rise first. Stable, so
// that equal changes keep the benchmarks' order.
void sort_verdicts(Comparison& out) {
  auto fall = [](const Comparison::Verdict& v) { return verdict_rank(v.after) - verdict_rank(v.before); };
  std::stable_sort(out.worse.begin(), out.worse.end(), [&](const auto& x, const auto& y) {
    const bool px = x.before == "PASS" && x.after == "FAIL", py = y.before == "PASS" && y.after == "FAIL";
    return px != py ? px : fall(x) > fall(y);
  });
  std::stable_sort(out.better.begin(), out.better.end(), [&](const auto& x, const auto& y) { return fall(x) < fall(y); });
}

}  // namespace

BaselineComparison compare_results(const json& baseline, const json& current, double moved_threshold) {
  Comparison out;
  out.moved_threshold = moved_threshold;
  match(out, baseline["benchmarks"], current["benchmarks"], [](const json& b) { return b["name"].get<std::string>(); },
        [](const json& b) { return Comparison::OneSided{"benchmark", title_of(b), ""}; },
        [&](const json& a, const json& b) {
          compare_runs(out, title_of(b), a, b);
          compare_checks(out, title_of(b), a, b);
        });
  sort_verdicts(out);
  return out;
}

std::string apply_baseline(json& results, const BaselineOptions& baseline) {
  if (baseline.doc.is_null()) return "";
  const BaselineComparison c = compare_results(baseline.doc, results, baseline.moved);
  json origin = baseline_origin(baseline.path, baseline.doc);
  const std::string md = comparison_markdown(c, origin);
  origin["moved"] = baseline.moved;
  origin["counts"] = c.counts();
  results["meta"]["baseline"] = origin;
  return md;
}

json BaselineComparison::counts() const {
  json n = {{"checks_compared", checks_compared}, {"values_compared", values_compared},
            {"verdicts_worse", worse.size()},     {"verdicts_better", better.size()},
            {"values_moved", moved.size()}};
  for (const auto& [key, list] : {std::pair{"added", &added}, std::pair{"removed", &removed}}) {
    json k = {{"benchmark", 0}, {"run", 0}, {"check", 0}, {"metric", 0}};
    for (const auto& e : *list) k[e.kind] = k[e.kind].get<int>() + 1;
    n[key] = k;
  }
  return n;
}

}  // namespace ibdem
