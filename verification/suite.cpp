#include "verification/suite.hpp"

#include <omp.h>
#include <sys/utsname.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include <Eigen/Dense>

#include "verification/case.hpp"
#include "verification/errors.hpp"
#include "verification/gci.hpp"
#include "verification/process.hpp"
#include "verification/references.hpp"
#include "verification/runner.hpp"
#include "verification/tune.hpp"

namespace ibdem {

namespace fs = std::filesystem;

double observed_order(const std::vector<double>& h, const std::vector<double>& error) {
  // Fit log e = p log h + c by least squares (Eigen's QR); p is the observed order.
  const int n = static_cast<int>(h.size());
  if (n < 2) return NAN;
  Eigen::MatrixXd a(n, 2);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    a(i, 0) = std::log(h[i]);
    a(i, 1) = 1.0;
    b(i) = std::log(error[i]);
  }
  return a.colPivHouseholderQr().solve(b)(0);
}

std::vector<json> load_benchmarks(const fs::path& source_dir) {
  std::vector<json> out;
  const fs::path dir = source_dir / "verification" / "benchmarks";
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().extension() == ".json") out.push_back(read_json_file(entry.path()));
  std::sort(out.begin(), out.end(), [](const json& a, const json& b) {
    return std::make_pair(a.value("order", 999), a.value("name", "")) <
           std::make_pair(b.value("order", 999), b.value("name", ""));
  });
  return out;
}

namespace {

std::string fmt(double v, int prec = 6) {
  if (std::isnan(v)) return "n/a";
  std::ostringstream ss;
  ss.precision(prec);
  ss << v;
  return ss.str();
}

std::string safe_label(const std::string& label) {
  std::string s;
  for (char c : label) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.') ? c : '_';
  return s;
}

struct Run {
  std::string label;
  json set;       // the overrides of this run
  json case_doc;  // the case after every override
  json summary;   // null if the run failed
  std::string error;
  fs::path dir;
};

// Applies {"a.b": v, ...} overrides in document order.
void apply_set(json& doc, const json& set) {
  if (set.is_null()) return;
  for (const auto& [key, value] : set.items()) set_path(doc, key, value);
}

std::vector<std::pair<std::string, json>> expand_runs(const json& variant) {
  std::vector<std::pair<std::string, json>> runs;
  if (variant.contains("runs")) {
    for (const auto& r : variant["runs"]) runs.emplace_back(r.at("label").get<std::string>(), r.value("set", json::object()));
  } else if (variant.contains("sweep")) {
    const auto& sw = variant["sweep"];
    const auto key = sw.at("key").get<std::string>();
    const auto name = sw.value("name", key.substr(key.rfind('.') + 1));
    for (const auto& v : sw.at("values")) {
      json set = json::object();
      set[key] = v;
      if (sw.contains("also"))  // further keys set to the same value (e.g. impact velocity)
        for (const auto& k : sw["also"]) set[k.get<std::string>()] = v;
      runs.emplace_back(name + "=" + (v.is_string() ? v.get<std::string>() : v.dump()), set);
    }
  } else {
    runs.emplace_back("base", json::object());
  }
  return runs;
}

double metric_of(const Run& r, const std::string& path) {
  if (r.summary.is_null()) return NAN;
  const json* v = find_path(r.summary, path);
  if (!v || !v->is_number()) return NAN;
  return v->get<double>();
}

double parameter_of(const Run& r, const std::string& path) {
  const json* v = find_path(r.case_doc, path);
  if (!v || !v->is_number()) return NAN;
  return v->get<double>();
}

std::vector<const Run*> select_runs(const std::vector<Run>& runs, const json& check) {
  std::vector<const Run*> out;
  if (!check.contains("runs") || check["runs"] == "each") {
    for (const auto& r : runs) out.push_back(&r);
    return out;
  }
  for (const auto& want : check["runs"])
    for (const auto& r : runs)
      if (r.label == want.get<std::string>()) out.push_back(&r);
  return out;
}

std::string tolerance_text(const json& tol) {
  if (tol.contains("abs")) return "abs <= " + fmt(tol["abs"].get<double>(), 3);
  if (tol.contains("rel")) return "rel <= " + fmt(tol["rel"].get<double>(), 3);
  return "";
}

bool within(double value, double ref, const json& tol) {
  if (std::isnan(value) || std::isnan(ref)) return false;
  if (tol.contains("abs")) return std::abs(value - ref) <= tol["abs"].get<double>();
  if (tol.contains("rel")) return std::abs(value - ref) <= tol["rel"].get<double>() * std::abs(ref);
  return false;
}

json base_record(const json& check, const std::string& run_label) {
  json rec;
  rec["id"] = check.at("id");
  rec["type"] = check.value("type", "scalar");
  rec["description"] = check.value("description", "");
  rec["reason"] = check.value("reason", "");
  rec["run"] = run_label;
  rec["gating"] = !check.value("informative", false);
  return rec;
}

void add_paper(json& rec, const json& check, ReferenceStore& refs, const Run& run) {
  if (!check.contains("paper")) return;
  try {
    const auto p = refs.resolve(check["paper"], run.case_doc, run.label);
    rec["paper"] = p.value;
    rec["paper_source"] = p.source;
    if (check.contains("reference") || check.value("type", "scalar") == "scalar") {
      const double ref = rec.value("reference", double(NAN));  // double: NAN is a float
      if (!std::isnan(ref)) {  // a zero reference (e.g. no energy change) still has errors to compare
        const double ours = std::abs(rec.value("value", double(NAN)) - ref);
        const double theirs = std::abs(p.value - ref);
        rec["paper_error"] = theirs;
        rec["error_ratio"] = theirs > 0 ? ours / theirs : NAN;
      }
    }
  } catch (const InputError& e) {
    rec["paper_error_message"] = e.what();
  }
}

std::vector<json> evaluate_check(const json& check, const std::vector<Run>& runs, ReferenceStore& refs) {
  std::vector<json> records;
  const std::string type = check.value("type", "scalar");
  const std::string metric = check.value("metric", "");
  const auto selected = select_runs(runs, check);

  if (type == "scalar" || type == "bound" || type == "range") {
    for (const Run* r : selected) {
      json rec = base_record(check, r->label);
      const double v = metric_of(*r, metric);
      rec["metric"] = metric;
      rec["value"] = v;
      bool pass = false;
      if (type == "scalar") {
        const auto ref = refs.resolve(check.at("reference"), r->case_doc, r->label);
        rec["reference"] = ref.value;
        rec["reference_source"] = ref.source;
        rec["tag"] = ref.tag;
        const json& tol = check.at("tolerance");
        rec["tolerance"] = tolerance_text(tol);
        rec["error"] = std::abs(v - ref.value);
        if (ref.value != 0.0) rec["relative_error"] = std::abs(v - ref.value) / std::abs(ref.value);
        pass = within(v, ref.value, tol);
      } else if (type == "range") {
        // A published range (both ends from reference data, e.g. the spread between methods).
        const auto lo = refs.resolve(check.at("low"), r->case_doc, r->label);
        const auto hi = refs.resolve(check.at("high"), r->case_doc, r->label);
        rec["reference"] = 0.5 * (lo.value + hi.value);
        rec["reference_source"] = lo.source;
        rec["tag"] = lo.tag;
        rec["tolerance"] = "in [" + fmt(lo.value, 4) + ", " + fmt(hi.value, 4) + "]";
        pass = v >= lo.value && v <= hi.value;
      } else {
        std::string text;
        pass = !std::isnan(v);
        if (check.contains("max")) {
          pass = pass && v <= check["max"].get<double>();
          text = "<= " + fmt(check["max"].get<double>(), 4);
        }
        if (check.contains("min")) {
          pass = pass && v >= check["min"].get<double>();
          text += (text.empty() ? ">= " : ", >= ") + fmt(check["min"].get<double>(), 4);
        }
        rec["tolerance"] = text;
      }
      if (!r->error.empty()) rec["note"] = r->error;
      add_paper(rec, check, refs, *r);
      rec["verdict"] = pass ? "PASS" : "FAIL";
      records.push_back(rec);
    }
    return records;
  }

  json rec = base_record(check, "sweep");
  rec["metric"] = metric;
  if (type == "order") {
    const std::string param = check.at("parameter");
    const bool inverse = check.value("spacing", "inverse") == "inverse";
    std::vector<double> h, e;
    json table = json::array();
    bool complete = true;
    for (const Run* r : selected) {
      double v = metric_of(*r, metric);
      if (check.contains("reference")) v = std::abs(v - refs.resolve(check["reference"], r->case_doc, r->label).value);
      const double p = parameter_of(*r, param);
      const double hh = inverse ? 1.0 / p : p;
      if (!(v > 0) || !(hh > 0)) complete = false;
      table.push_back({{"run", r->label}, {"parameter", p}, {"h", hh}, {"error", v}});
      h.push_back(hh);
      e.push_back(v);
    }
    for (std::size_t i = 1; i < table.size(); ++i)
      table[i]["local_order"] = std::log(e[i - 1] / e[i]) / std::log(h[i - 1] / h[i]);
    const double order = complete ? observed_order(h, e) : NAN;
    rec["value"] = order;
    rec["table"] = table;
    rec["parameter"] = param;
    rec["tolerance"] = ">= " + fmt(check.at("min").get<double>(), 3);
    rec["reference"] = check["min"];
    rec["reference_source"] = "required observed order";
    rec["verdict"] = (complete && order >= check["min"].get<double>()) ? "PASS" : "FAIL";
  } else if (type == "gci") {
    // Richardson extrapolation and grid convergence index over the three finest runs
    // (verification/gci.hpp); the target run (the paper's resolution) must lie within its own
    // GCI band about the extrapolated value, and the order must be in [order_min, order_max].
    const std::string param = check.at("parameter");
    const std::string target = check.at("target");
    std::vector<double> h, v;
    json table = json::array();
    double f_target = NAN, h_target = NAN;
    for (const Run* r : selected) {
      const double val = metric_of(*r, metric);
      const double p = parameter_of(*r, param);
      table.push_back({{"run", r->label}, {"value", val}});
      if (std::isnan(val) || !(p > 0)) continue;
      h.push_back(1.0 / p);
      v.push_back(val);
      if (r->label == target) f_target = val, h_target = 1.0 / p;
    }
    GciResult g;
    if (h.size() >= 3) g = grid_convergence_index(h, v, check.value("safety_factor", 1.25));
    std::vector<double> hs = h;
    std::sort(hs.begin(), hs.end());
    double band = NAN;
    if (hs.size() >= 3 && h_target == hs[0]) band = g.gci_fine;
    if (hs.size() >= 3 && h_target == hs[1]) band = g.gci_medium;
    const double lo = check.value("order_min", 0.0), hi = check.value("order_max", 1e9);
    const bool in_band = std::abs(f_target - g.extrapolated) <= band * std::abs(f_target);
    rec["value"] = g.order;
    rec["table"] = table;
    rec["extrapolated"] = g.extrapolated;
    rec["gci_fine"] = g.gci_fine;
    rec["gci_target"] = band;
    rec["target_value"] = f_target;
    rec["monotone"] = g.monotone;
    rec["reference"] = g.extrapolated;
    rec["reference_source"] = "Richardson extrapolation of the three finest runs";
    rec["tolerance"] = "order in [" + fmt(lo, 3) + ", " + fmt(hi, 3) + "], monotone, " + target + " = " + fmt(f_target, 6) +
                       " within GCI " + fmt(100 * band, 3) + " % of f_ext = " + fmt(g.extrapolated, 6) +
                       " (GCI of the finest " + fmt(100 * g.gci_fine, 3) + " %)";
    rec["verdict"] = (g.monotone && g.order >= lo && g.order <= hi && in_band) ? "PASS" : "FAIL";
  } else if (type == "relation") {
    const std::string rel = check.at("relation");
    std::vector<double> v;
    json table = json::array();
    for (const Run* r : selected) {
      v.push_back(metric_of(*r, metric));
      table.push_back({{"run", r->label}, {"value", v.back()}});
    }
    bool pass = !v.empty() && std::none_of(v.begin(), v.end(), [](double x) { return std::isnan(x); });
    const double tol = check.contains("tolerance") ? check["tolerance"].value("rel", 0.0) : 0.0;
    for (std::size_t i = 1; pass && i < v.size(); ++i) {
      if (rel == "increasing") pass = v[i] > v[i - 1];
      else if (rel == "non_decreasing") pass = v[i] >= v[i - 1] * (1 - tol);
      else if (rel == "decreasing") pass = v[i] < v[i - 1];
      else if (rel == "non_increasing") pass = v[i] <= v[i - 1] * (1 + tol);
      else if (rel == "constant") pass = std::abs(v[i] - v[0]) <= tol * std::abs(v[0]);
      else throw InputError("checks." + check["id"].get<std::string>() + ".relation",
                            "is \"" + rel + "\", allowed: increasing, non_decreasing, decreasing, non_increasing, constant");
    }
    double spread = 0.0;
    for (double x : v) spread = std::max(spread, v.empty() || v[0] == 0 ? 0.0 : std::abs(x - v[0]) / std::abs(v[0]));
    rec["value"] = spread;
    rec["table"] = table;
    rec["relation"] = rel;
    rec["tolerance"] = rel + (tol > 0 ? " (rel " + fmt(tol, 3) + ")" : "");
    rec["verdict"] = pass ? "PASS" : "FAIL";
    rec["claim"] = check.value("claim", "");
  } else if (type == "tune") {
    // The tuning study of `ibdem tune` on the runs of a sweep: each run's deviation from the
    // reference run for the chosen metrics and the recommended value.  The check passes if the
    // value named by "expect_within" (a claim, e.g. the paper's choice) is within tolerance.
    TuneOptions t;
    t.param = check.at("parameter");
    t.prefer_largest = check.value("prefer", "largest") == "largest";
    for (const auto& m : check.at("metrics")) t.metrics.push_back(parse_tune_metric(m.get<std::string>(), check.value("tolerance", 0.01)));
    std::vector<json> summaries;
    std::vector<std::string> series, errors;
    for (const Run* r : selected) {
      t.values.push_back(parameter_of(*r, t.param));
      summaries.push_back(r->summary);
      errors.push_back(r->error);
      std::ifstream in(r->dir / "timeseries.csv");
      std::stringstream buf;
      buf << in.rdbuf();
      series.push_back(buf.str());
    }
    t.reference_value = check.contains("reference_value") ? check["reference_value"].get<double>() : t.values.front();
    const json a = tune_analysis(t, summaries, series, errors);
    rec["tune"] = a;
    rec["value"] = a["recommendation"];
    rec["reference"] = t.reference_value;
    rec["reference_source"] = "reference run " + t.param + " = " + fmt(t.reference_value, 4);
    bool pass = a["recommendation"].is_number();
    if (check.value("expect_all", false)) {
      // The claim that the swept parameter does not matter: every run within tolerance.
      pass = true;
      for (const auto& row : a["rows"]) pass = pass && row["within_tolerance"].get<bool>();
      rec["tolerance"] = "every run within tolerance of the reference";
    } else if (check.contains("expect_within")) {
      const double want = check["expect_within"].get<double>();
      bool found = false;
      for (const auto& row : a["rows"])
        if (row["value"].get<double>() == want) found = row["within_tolerance"].get<bool>();
      pass = found;
      rec["tolerance"] = t.param + " = " + fmt(want, 4) + " within tolerance of the reference";
    } else {
      rec["tolerance"] = "some value within tolerance";
    }
    rec["claim"] = check.value("claim", "");
    rec["verdict"] = pass ? "PASS" : "FAIL";
  } else if (type == "grid_convergence") {
    // Event times and the like on three or more grids: they converge if they change
    // monotonically with the grid, or if the GCI of the target run (from the target and its
    // coarser and finer neighbours; of the two coarser if it is the finest) is below gci_max.
    const std::string param = check.at("parameter");
    const std::string target = check.at("target");
    const double gci_max = check.at("gci_max").get<double>();
    std::vector<std::pair<double, double>> nv;  // (parameter, value), finite values only
    json table = json::array();
    bool complete = !selected.empty();
    for (const Run* r : selected) {
      const double val = metric_of(*r, metric), p = parameter_of(*r, param);
      table.push_back({{"run", r->label}, {"value", val}});
      if (std::isnan(val) || !(p > 0)) complete = false;
      else nv.emplace_back(p, val);
    }
    std::sort(nv.begin(), nv.end());
    bool monotone = complete && nv.size() >= 3;
    for (std::size_t i = 2; monotone && i < nv.size(); ++i)
      monotone = (nv[i].second - nv[i - 1].second) * (nv[i - 1].second - nv[i - 2].second) > 0;
    double p_target = NAN;
    for (const Run* r : selected)
      if (r->label == target) p_target = parameter_of(*r, param);
    std::size_t k = nv.size();
    for (std::size_t i = 0; i < nv.size(); ++i)
      if (nv[i].first == p_target) k = i;
    GciResult g;
    double gci = NAN;
    if (complete && nv.size() >= 3 && k < nv.size()) {
      const std::size_t mid = std::clamp<std::size_t>(k, 1, nv.size() - 2);
      std::vector<double> h, f;
      for (std::size_t i = mid - 1; i <= mid + 1; ++i) h.push_back(1.0 / nv[i].first), f.push_back(nv[i].second);
      g = grid_convergence_index(h, f, check.value("safety_factor", 1.25));
      gci = k == mid ? g.gci_medium : g.gci_fine;
    }
    rec["value"] = gci;
    rec["table"] = table;
    rec["parameter"] = param;
    rec["monotone"] = monotone;
    rec["order"] = g.order;
    rec["extrapolated"] = g.extrapolated;
    rec["gci_target"] = gci;
    rec["reference"] = gci_max;
    rec["reference_source"] = "largest admitted GCI of " + target;
    rec["tolerance"] = "monotone in " + param + " (" + (monotone ? "yes" : "no") + ") or GCI of " + target + " < " +
                       fmt(100 * gci_max, 3) + " % (GCI " + fmt(100 * gci, 3) + " %, observed order " + fmt(g.order, 3) +
                       ", f_ext = " + fmt(g.extrapolated, 6) + ")";
    rec["verdict"] = (monotone || (complete && gci < gci_max)) ? "PASS" : "FAIL";
  } else if (type == "linear_fit") {
    // Least-squares fit metric = a + b x, x = ln(the parameter or the run metric "x_metric")
    // ("x_scale": "log", the default) or the value itself ("linear"); gates R^2 >= min_r2 and
    // optionally the slope's range.  With x = ln(offset) of a linear instability of growth rate
    // s, an event time is ln(amplitude/offset)/s: the slope is -1/s.
    const bool from_metric = check.contains("x_metric");
    const std::string xname = from_metric ? check.at("x_metric").get<std::string>() : check.at("parameter").get<std::string>();
    const bool log_x = check.value("x_scale", "log") == "log";
    std::vector<double> xs, ys;
    json table = json::array();
    bool complete = !selected.empty();
    for (const Run* r : selected) {
      const double raw = from_metric ? metric_of(*r, xname) : parameter_of(*r, xname);
      const double x = log_x ? (raw > 0 ? std::log(raw) : NAN) : raw, y = metric_of(*r, metric);
      table.push_back({{"run", r->label}, {"x", raw}, {"fit_x", x}, {"value", y}});
      if (std::isnan(x) || std::isnan(y)) complete = false;
      else xs.push_back(x), ys.push_back(y);
    }
    const int n = static_cast<int>(xs.size());
    double a = NAN, b = NAN, r2 = NAN;
    if (complete && n >= 3) {
      Eigen::MatrixXd m(n, 2);
      Eigen::VectorXd y(n);
      for (int i = 0; i < n; ++i) m(i, 0) = 1.0, m(i, 1) = xs[i], y(i) = ys[i];
      const Eigen::VectorXd c = m.colPivHouseholderQr().solve(y);
      a = c(0), b = c(1);
      const double ss_res = (y - m * c).squaredNorm(), ss_tot = (y.array() - y.mean()).matrix().squaredNorm();
      r2 = ss_tot > 0 ? 1.0 - ss_res / ss_tot : NAN;
      for (int i = 0, j = 0; i < static_cast<int>(table.size()); ++i)
        if (table[i]["fit_x"].is_number() && table[i]["value"].is_number()) table[i]["fitted"] = a + b * xs[j++];
    }
    const double r2_min = check.at("min_r2").get<double>();
    bool pass = complete && n >= 3 && r2 >= r2_min;
    std::string text = "R^2 >= " + fmt(r2_min, 3);
    if (check.contains("slope_max")) {
      pass = pass && b <= check["slope_max"].get<double>();
      text += ", slope <= " + fmt(check["slope_max"].get<double>(), 4);
    }
    if (check.contains("slope_min")) {
      pass = pass && b >= check["slope_min"].get<double>();
      text += ", slope >= " + fmt(check["slope_min"].get<double>(), 4);
    }
    rec["value"] = r2;
    rec["table"] = table;
    rec["x"] = xname;
    rec["x_scale"] = log_x ? "log" : "linear";
    rec["slope"] = b;
    rec["intercept"] = a;
    rec["r2"] = r2;
    rec["growth_rate"] = std::abs(b) > 0 ? 1.0 / std::abs(b) : NAN;
    rec["reference"] = r2_min;
    rec["reference_source"] = "required R^2 of the fit";
    rec["tolerance"] = text + " (fit " + metric + " = " + fmt(a, 5) + (b < 0 ? " - " : " + ") + fmt(std::abs(b), 5) +
                       (log_x ? " ln(" : " (") + xname +
                       "); 1/|slope| = " + fmt(std::abs(b) > 0 ? 1.0 / std::abs(b) : NAN, 4) + ")";
    rec["claim"] = check.value("claim", "");
    rec["verdict"] = pass ? "PASS" : "FAIL";
  } else {
    throw InputError("checks." + check.value("id", "?") + ".type",
                     "is \"" + type + "\", allowed: scalar, bound, range, order, relation, tune, gci, grid_convergence, linear_fit");
  }
  return {rec};
}

std::vector<double> read_column(const fs::path& csv, const std::string& name) {
  std::ifstream in(csv);
  std::string line;
  std::vector<double> out;
  if (!std::getline(in, line)) return out;
  int col = -1, k = 0;
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ','); ++k)
    if (cell == name) col = k;
  if (col < 0) return out;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string cell;
    for (int i = 0; i <= col && std::getline(ls, cell, ','); ++i) {}
    out.push_back(std::strtod(cell.c_str(), nullptr));
  }
  return out;
}

json figure_data(const json& spec, const std::string& bench, int index, const std::vector<Run>& runs,
                 ReferenceStore& refs) {
  json fig;
  fig["file"] = bench + "_" + std::to_string(index) + ".png";
  for (const char* k : {"title", "xlabel", "ylabel", "xscale", "yscale", "caption"})
    if (spec.contains(k)) fig[k] = spec[k];
  fig["series"] = json::array();
  const std::string type = spec.at("type");
  if (type == "convergence" || type == "metric_vs_parameter") {
    const std::string param = spec.at("parameter");
    const bool inverse = type == "convergence" && spec.value("spacing", "inverse") == "inverse";
    for (const auto& s : spec.at("series")) {
      json series = {{"label", s.value("label", "")}, {"style", s.value("style", "points")}};
      json xs = json::array(), ys = json::array();
      if (s.contains("samples") && s.contains("reference") && !runs.empty()) {
        // A reference drawn as a curve: evaluated on "count" parameter values in [from, to] of
        // the first run's case (e.g. the analytical T_c(e_n) beside the measured points).
        const json& sm = s["samples"];
        const double lo = sm.at("from").get<double>(), hi = sm.at("to").get<double>();
        const int count = std::max(2, sm.value("count", 50));
        json doc = runs.front().case_doc;
        for (int k = 0; k < count; ++k) {
          const double p = lo + (hi - lo) * k / (count - 1);
          try {
            set_path(doc, param, p);
            xs.push_back(inverse ? 1.0 / p : p);
            ys.push_back(refs.resolve(s["reference"], doc, runs.front().label).value);
          } catch (const InputError&) {
            if (xs.size() > ys.size()) xs.erase(xs.size() - 1);
          }
        }
      }
      for (const auto& r : runs) {
        if (s.contains("samples")) break;
        if (s.contains("runs") && std::find(s["runs"].begin(), s["runs"].end(), json(r.label)) == s["runs"].end())
          continue;  // a series may show a subset of the runs
        double y = NAN;
        try {
          if (s.contains("metric")) {
            y = metric_of(r, s["metric"]);
            if (s.contains("minus")) y = std::abs(y - refs.resolve(s["minus"], r.case_doc, r.label).value);
          } else if (s.contains("reference")) {
            y = refs.resolve(s["reference"], r.case_doc, r.label).value;
            if (s.contains("minus")) y = std::abs(y - refs.resolve(s["minus"], r.case_doc, r.label).value);
          }
        } catch (const InputError&) {
        }
        const double p = parameter_of(r, param);
        if (std::isnan(y) || std::isnan(p)) continue;
        xs.push_back(inverse ? 1.0 / p : p);
        ys.push_back(y);
      }
      series["x"] = xs;
      series["y"] = ys;
      fig["series"].push_back(series);
    }
    if (type == "convergence" && spec.contains("slopes")) fig["slopes"] = spec["slopes"];
  } else if (type == "timeseries") {
    for (const auto& r : runs) {
      if (r.summary.is_null()) continue;
      if (spec.contains("runs") && std::find(spec["runs"].begin(), spec["runs"].end(), json(r.label)) == spec["runs"].end())
        continue;  // a figure may show a subset of the runs
      // Another CSV a run writes (e.g. a radial profile) may stand in for the time series.
      const fs::path csv = r.dir / spec.value("file", "timeseries.csv");
      for (const auto& col : spec.at("columns")) {
        json series = {{"label", (runs.size() > 1 ? r.label + " " : "") + col.value("label", col.at("y").get<std::string>())},
                       {"style", col.value("style", "line")}};
        if (col.contains("same_color")) series["same_color"] = col["same_color"];  // pairs ours/reference
        auto x = read_column(csv, col.value("x", "t"));
        auto y = read_column(csv, col.at("y").get<std::string>());
        const double scale = col.value("scale", 1.0);
        for (auto& v : y) v *= scale;
        series["x"] = x;
        series["y"] = y;
        fig["series"].push_back(series);
      }
    }
    // Literature marks: points or segments whose coordinates are numbers or reference specs
    // ({"data": FILE, "key": ...}), e.g. a published peak speed as a line across the plot.
    for (const auto& m : spec.value("references", json::array())) {
      json series = {{"label", m.value("label", "")}, {"style", m.value("style", "points")}};
      const Run* any_run = runs.empty() ? nullptr : &runs.front();
      auto coordinate = [&](const json& v) -> double {
        if (v.is_number()) return v.get<double>();
        try {
          return any_run ? refs.resolve(v, any_run->case_doc, any_run->label).value : NAN;
        } catch (const InputError&) {
          return NAN;
        }
      };
      json xs = json::array(), ys = json::array();
      for (std::size_t i = 0; i < m.at("x").size() && i < m.at("y").size(); ++i) {
        const double x = coordinate(m["x"][i]), y = coordinate(m["y"][i]);
        if (std::isnan(x) || std::isnan(y)) continue;
        xs.push_back(x);
        ys.push_back(y);
      }
      series["x"] = xs;
      series["y"] = ys;
      fig["series"].push_back(series);
    }
  } else if (type == "fields") {
    // Snapshots of a fluid field (VTK files of run.field_output) of one run, one panel per
    // snapshot, with the disks drawn at their positions of that time.
    fig["kind"] = "fields";
    fig["field"] = spec.value("field", "vorticity");
    if (spec.contains("vmax")) fig["vmax"] = spec["vmax"];
    const Run* run = nullptr;
    for (const auto& r : runs)
      if (!r.summary.is_null() && (!spec.contains("run") || r.label == spec["run"].get<std::string>())) {
        run = &r;
        break;
      }
    json panels = json::array();
    if (run) {
      const fs::path csv = run->dir / "timeseries.csv";
      const auto t = read_column(csv, "t");
      std::vector<double> radius;
      for (const auto& p : run->case_doc.value("particles", json::array())) radius.push_back(0.5 * p.value("diameter", 0.0));
      std::vector<std::vector<double>> xs, ys;
      for (std::size_t p = 0; p < radius.size(); ++p) {
        xs.push_back(read_column(csv, "x_" + std::to_string(p)));
        ys.push_back(read_column(csv, "y_" + std::to_string(p)));
      }
      for (int k = 0;; ++k) {
        char name[64];
        std::snprintf(name, sizeof name, "field_%04d.vti", k);
        const fs::path vti = run->dir / "fields" / name;
        if (!fs::exists(vti)) break;
        const auto times = run->case_doc.at("run").value("field_output", json::array());
        // A snapshot beyond run.field_output is the run's last state (e.g. the steady state of
        // a run that stops early): its time is the last row of the time series.
        const double tk = k < static_cast<int>(times.size()) ? times[k].get<double>() : (t.empty() ? NAN : t.back());
        json disks = json::array();
        if (!t.empty() && std::isfinite(tk)) {
          std::size_t best = 0;
          for (std::size_t i = 1; i < t.size(); ++i)
            if (std::abs(t[i] - tk) < std::abs(t[best] - tk)) best = i;
          for (std::size_t p = 0; p < radius.size(); ++p)
            if (best < xs[p].size() && best < ys[p].size()) disks.push_back({xs[p][best], ys[p][best], radius[p]});
        }
        panels.push_back({{"vti", fs::absolute(vti).string()}, {"time", tk}, {"disks", disks}});
      }
    }
    fig["panels"] = panels;
  } else {
    throw InputError("figures.type", "is \"" + type + "\", allowed: convergence, metric_vs_parameter, timeseries, fields");
  }
  return fig;
}

// A selected benchmark between the expansion of its runs and the evaluation of its checks.
struct Plan {
  const json* bench = nullptr;
  json res;  // the header of its results
  std::vector<Run> runs;
  std::vector<std::optional<CaseSpec>> cases;  // parsed, for the runs whose case is valid
};

// Expands the runs of a benchmark and parses their cases; a run whose overrides or case are
// invalid fails here (bad input) and is not queued.
Plan plan_benchmark(const json& b, const SuiteOptions& opt) {
  Plan p;
  p.bench = &b;
  const std::string name = b.at("name");
  const json& variant = b.at("variants").at(opt.label);
  for (const char* k : {"name", "id", "title", "requirement", "notes", "setup"})
    if (b.contains(k)) p.res[k] = b[k];
  p.res["label"] = opt.label;
  p.res["case"] = b.at("case");

  json base = read_json_file(opt.source_dir / "verification" / "cases" / b.at("case").get<std::string>());
  apply_set(base, b.value("set", json::object()));
  apply_set(base, variant.value("set", json::object()));

  for (const auto& [label, set] : expand_runs(variant)) {
    Run r;
    r.label = label;
    r.set = set;
    r.case_doc = base;
    r.dir = opt.out_dir / "runs" / name / safe_label(label);
    std::optional<CaseSpec> c;
    try {
      apply_set(r.case_doc, r.set);
      c = parse_case(r.case_doc);
    } catch (const InputError& e) {
      r.error = std::string("bad input: ") + e.what();
      std::cerr << "ibdem: " << name << " [" << r.label << "]: " << r.error << "\n";
    }
    p.runs.push_back(std::move(r));
    p.cases.push_back(std::move(c));
  }
  return p;
}

// Evaluates the checks and figures of a benchmark whose runs are all done.
json finish_benchmark(Plan& p, const SuiteOptions& opt, ReferenceStore& refs) {
  const json& b = *p.bench;
  const std::string name = b.at("name");
  const std::vector<Run>& runs = p.runs;
  json res = p.res;
  json runs_json = json::array();
  double mlups_sum = 0.0, run_seconds = 0.0;
  int mlups_n = 0;
  for (const auto& r : runs) {
    json rj = {{"label", r.label}, {"set", r.set}, {"dir", fs::relative(r.dir, opt.out_dir).string()}};
    if (!r.summary.is_null()) {
      rj["summary"] = r.summary;
      const json& m = r.summary["performance"]["mlups"];
      if (m.is_number()) {
        mlups_sum += m.get<double>();
        ++mlups_n;
      }
      const json& w = r.summary["performance"]["wall_seconds"];
      if (w.is_number()) run_seconds += w.get<double>();
    }
    if (!r.error.empty()) rj["error"] = r.error;
    runs_json.push_back(rj);
  }
  res["runs"] = runs_json;

  json checks = json::array();
  bool passed = true;
  for (const auto& check : b.value("checks", json::array())) {
    if (check.contains("labels")) {
      const auto& ls = check["labels"];
      if (std::find(ls.begin(), ls.end(), opt.label) == ls.end()) continue;
    }
    for (auto& rec : evaluate_check(check, runs, refs)) {
      // A claim made at the paper's set-up gates only under the labels that run that set-up
      // ("gating_labels"); under the others it is evaluated and reported, not gated.
      if (check.contains("gating_labels")) {
        const auto& gl = check["gating_labels"];
        if (std::find(gl.begin(), gl.end(), opt.label) == gl.end()) {
          rec["gating"] = false;
          rec["gating_note"] = "gates under " + gl.dump() + " only";
        }
      }
      if (rec["gating"].get<bool>() && rec["verdict"] != "PASS") passed = false;
      checks.push_back(rec);
    }
  }
  for (const auto& r : runs)
    if (!r.error.empty()) passed = false;
  res["checks"] = checks;

  json figures = json::array();
  int index = 0;
  for (const auto& spec : b.value("figures", json::array())) figures.push_back(figure_data(spec, name, index++, runs, refs));
  res["figures"] = figures;
  res["passed"] = passed;
  // The runs of all benchmarks share one pool, so a benchmark has no elapsed time of its own:
  // this is the sum of its runs' wall times (meta.wall_seconds is the suite's elapsed time).
  res["run_seconds"] = run_seconds;
  res["mean_mlups"] = mlups_n ? json(mlups_sum / mlups_n) : json(nullptr);
  return res;
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

json run_metadata(const SuiteOptions& opt) {
  json m;
  m["version"] = IBDEM_VERSION;
  const auto git = run_process({"git", "-C", opt.source_dir.string(), "rev-parse", "--short", "HEAD"}, true);
  m["commit"] = git.exit_code == 0 ? trim(git.output) : "unknown";
  const auto dirty = run_process({"git", "-C", opt.source_dir.string(), "status", "--porcelain", "--untracked-files=no"}, true);
  m["working_tree_clean"] = dirty.exit_code == 0 && trim(dirty.output).empty();
  m["compiler"] = IBDEM_COMPILER;
  m["build_type"] = IBDEM_BUILD_TYPE;
  m["flags"] = IBDEM_FLAGS;
  m["threads"] = omp_get_max_threads();
  struct utsname u {};
  std::string machine = "unknown";
  if (uname(&u) == 0) machine = std::string(u.sysname) + " " + u.release + " " + u.machine;
  std::ifstream cpu("/proc/cpuinfo");
  for (std::string line; std::getline(cpu, line);)
    if (line.rfind("model name", 0) == 0) {
      machine += ", " + trim(line.substr(line.find(':') + 2));
      break;
    }
  m["machine"] = machine;
  m["cores"] = omp_get_num_procs();
  std::time_t now = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  m["date"] = buf;
  m["label"] = opt.label;
  return m;
}

}  // namespace

json run_suite(const SuiteOptions& opt) {
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  const auto start = std::chrono::steady_clock::now();
  ReferenceStore refs(opt.source_dir / "reference_data");
  const auto all = load_benchmarks(opt.source_dir);
  for (const auto& want : opt.only) {
    const bool known = std::any_of(all.begin(), all.end(), [&](const json& b) { return b["name"] == want; });
    if (!known) {
      std::string list;
      for (const auto& b : all) list += (list.empty() ? "" : ", ") + b["name"].get<std::string>();
      throw InputError("--only", "no benchmark named \"" + want + "\" (known: " + list + ")");
    }
  }
  json results;
  results["meta"] = run_metadata(opt);
  results["benchmarks"] = json::array();

  // Every run of every selected benchmark first, then all of them from one pool.
  std::vector<Plan> plans;
  for (const auto& b : all) {
    const std::string name = b.at("name");
    if (!opt.only.empty() && std::find(opt.only.begin(), opt.only.end(), name) == opt.only.end()) continue;
    if (!b.at("variants").contains(opt.label)) continue;
    plans.push_back(plan_benchmark(b, opt));
  }
  struct Task {
    std::size_t plan, run;
  };
  std::vector<Task> tasks;
  std::vector<double> work;
  for (std::size_t p = 0; p < plans.size(); ++p)
    for (std::size_t r = 0; r < plans[p].runs.size(); ++r)
      if (plans[p].cases[r]) {
        tasks.push_back({p, r});
        work.push_back(estimated_work(*plans[p].cases[r]));
      }
  // Threads in all: --threads, else OpenMP's default (all cores unless OMP_NUM_THREADS says).
  const int total_threads = omp_get_max_threads();
  const int workers = pool_workers(opt.jobs, total_threads, tasks.size());
  // Runs of equal work keep the benchmarks' order.
  const std::vector<std::size_t> order = pool_order(work, workers);

  std::mutex log;
  std::size_t finished = 0;
  run_pool(order, workers, total_threads, [&](std::size_t i, const std::atomic<int>& share) {
    Plan& p = plans[tasks[i].plan];
    Run& r = p.runs[tasks[i].run];
    const std::string& name = p.bench->at("name").get_ref<const std::string&>();
    try {
      if (opt.progress && workers == 1) std::cerr << name << " [" << r.label << "]\n";
      RunOptions ro{r.dir, 0, opt.progress && workers == 1};
      ro.thread_share = &share;
      r.summary = run_case(*p.cases[tasks[i].run], ro);
    } catch (const InputError& e) {
      r.error = std::string("bad input: ") + e.what();
    } catch (const Divergence& e) {
      r.error = e.what();
    } catch (const Interrupted& e) {
      r.error = e.what();  // a worker thread must not let it escape; rethrown after the join
    }
    std::lock_guard<std::mutex> lock(log);
    ++finished;
    if (!r.error.empty()) {
      std::cerr << "ibdem: " << name << " [" << r.label << "]: " << r.error << "\n";
    } else if (opt.log_runs) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.1f s, %zu/%zu", r.summary["performance"]["wall_seconds"].get<double>(),
                    finished, tasks.size());
      std::cerr << name << " [" << r.label << "] done (" << buf << ")\n";
    }
  });
  omp_set_num_threads(total_threads);  // the calling thread ran runs too, following its share
  if (const int sig = stop_signal()) throw Interrupted(sig);

  bool passed = true;
  for (auto& p : plans) {
    json res = finish_benchmark(p, opt, refs);
    passed = passed && res["passed"].get<bool>();
    results["benchmarks"].push_back(res);
  }
  results["passed"] = passed;
  results["meta"]["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  write_file_atomic(opt.out_dir / "results.json", results.dump(1) + "\n");
  write_report(results, opt.out_dir, opt.source_dir);
  return results;
}

}  // namespace ibdem
