#include "verification/suite/tune.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_interp.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "verification/run/case.hpp"
#include "verification/run/errors.hpp"
#include "verification/suite/process.hpp"
#include "verification/run/runner.hpp"
#include "verification/suite/pool.hpp"

namespace ibdem {

namespace fs = std::filesystem;

namespace {

std::string format_value(double v) {
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

bool parse_number(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return *end == '\0' && std::isfinite(out);
}

// A timeseries.csv as columns.
struct Columns {
  std::vector<std::string> names;
  std::vector<std::vector<double>> data;
  const std::vector<double>* find(const std::string& name) const {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return &data[i];
    return nullptr;
  }
};

Columns parse_csv(const std::string& text) {
  Columns c;
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) return c;
  std::istringstream h(line);
  for (std::string f; std::getline(h, f, ',');) c.names.push_back(f);
  c.data.resize(c.names.size());
  while (std::getline(in, line)) {
    std::istringstream r(line);
    std::size_t i = 0;
    for (std::string f; std::getline(r, f, ',') && i < c.data.size(); ++i) c.data[i].push_back(std::strtod(f.c_str(), nullptr));
  }
  return c;
}

// max |y(t) − y_ref(t)| over the times of y inside the reference's time span, the reference
// interpolated linearly (GSL), divided by the span max − min of y_ref.
double series_deviation(const Columns& ref, const Columns& run, const std::string& column) {
  const auto* t_ref = ref.find("t");
  const auto* y_ref = ref.find(column);
  const auto* t = run.find("t");
  const auto* y = run.find(column);
  if (!t_ref || !y_ref || !t || !y || t_ref->size() < 2) return std::numeric_limits<double>::quiet_NaN();
  const double span = *std::max_element(y_ref->begin(), y_ref->end()) - *std::min_element(y_ref->begin(), y_ref->end());
  gsl_interp* interp = gsl_interp_alloc(gsl_interp_linear, t_ref->size());
  gsl_interp_accel* acc = gsl_interp_accel_alloc();
  gsl_interp_init(interp, t_ref->data(), y_ref->data(), t_ref->size());
  double worst = 0.0;
  for (std::size_t i = 0; i < t->size(); ++i) {
    const double ti = (*t)[i];
    if (ti < t_ref->front() || ti > t_ref->back()) continue;
    const double yr = gsl_interp_eval(interp, t_ref->data(), y_ref->data(), ti, acc);
    worst = std::max(worst, std::abs((*y)[i] - yr));
  }
  gsl_interp_accel_free(acc);
  gsl_interp_free(interp);
  return span > 0.0 ? worst / span : worst;
}

std::string value_dir(const std::string& param, double v) {
  std::string s = param + "=" + format_value(v);
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '=' || c == '-' || c == '_')) c = '_';
  return s;
}

std::string python_interpreter() {
  if (const char* env = std::getenv("IBDEM_PYTHON")) return env;
  return IBDEM_PYTHON;
}

}  // namespace

std::vector<double> parse_value_list(const std::string& text, const std::string& key) {
  std::vector<double> out;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    double v;
    if (!parse_number(item, v))
      throw InputError(key, "\"" + item + "\" is not a finite number; allowed: a comma-separated list of numbers");
    out.push_back(v);
  }
  if (out.size() < 2) throw InputError(key, "needs at least two values, comma-separated");
  for (std::size_t i = 0; i < out.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (out[i] == out[j]) throw InputError(key, "value " + format_value(out[i]) + " is listed twice");
  return out;
}

TuneMetric parse_tune_metric(const std::string& text, double default_tolerance) {
  TuneMetric m;
  std::string name = text;
  m.tolerance = default_tolerance;
  // A trailing ":NUMBER" is the tolerance ("series:x_1:0.02"); "series:x_1" has none.
  const auto colon = text.rfind(':');
  double tol;
  if (colon != std::string::npos && colon > 0 && parse_number(text.substr(colon + 1), tol) &&
      text.substr(0, colon) != "series") {
    if (!(tol > 0.0)) throw InputError("--metric", "tolerance of " + text + " must be > 0");
    m.tolerance = tol;
    name = text.substr(0, colon);
  }
  m.name = name;
  if (name.compare(0, 7, "series:") == 0) {
    m.series = true;
    m.path = name.substr(7);
  } else {
    m.path = name;
  }
  if (m.path.empty()) throw InputError("--metric", "\"" + text + "\" names no metric");
  return m;
}

json tune_analysis(const TuneOptions& opt, const std::vector<json>& summaries,
                   const std::vector<std::string>& series, const std::vector<std::string>& errors) {
  const auto ref_it = std::find(opt.values.begin(), opt.values.end(), opt.reference_value);
  const std::size_t ref = static_cast<std::size_t>(ref_it - opt.values.begin());
  json a;
  a["param"] = opt.param;
  a["reference_value"] = opt.reference_value;
  a["prefer"] = opt.prefer_largest ? "largest" : "smallest";
  json metrics = json::array();
  for (const auto& m : opt.metrics) metrics.push_back({{"name", m.name}, {"tolerance", m.tolerance}, {"series", m.series}});
  a["metrics"] = metrics;

  std::vector<Columns> cols(series.size());
  for (std::size_t i = 0; i < series.size(); ++i) cols[i] = parse_csv(series[i]);

  json rows = json::array();
  std::optional<double> best;
  for (std::size_t i = 0; i < opt.values.size(); ++i) {
    json row;
    row["value"] = opt.values[i];
    row["reference"] = i == ref;
    bool ok = summaries[i].is_object();
    if (!ok) row["error"] = errors[i];
    json devs = json::array();
    for (const auto& m : opt.metrics) {
      json d;
      d["metric"] = m.name;
      if (summaries[i].is_object() && summaries[ref].is_object()) {
        if (m.series) {
          const double dev = i < cols.size() && ref < cols.size() ? series_deviation(cols[ref], cols[i], m.path)
                                                                 : std::numeric_limits<double>::quiet_NaN();
          d["deviation"] = std::isfinite(dev) ? json(dev) : json(nullptr);
        } else {
          const json* v = find_path(summaries[i], m.path);
          const json* r = find_path(summaries[ref], m.path);
          if (v && r && v->is_number() && r->is_number()) {
            const double x = v->get<double>(), xr = r->get<double>();
            d["value"] = x;
            d["deviation"] = xr != 0.0 ? std::abs(x - xr) / std::abs(xr) : std::abs(x - xr);
          } else {
            d["value"] = v ? *v : json(nullptr);
            d["deviation"] = nullptr;
          }
        }
      } else {
        d["deviation"] = nullptr;
      }
      const bool within = d["deviation"].is_number() && d["deviation"].get<double>() <= m.tolerance;
      d["within"] = within;
      ok = ok && within;
      devs.push_back(d);
    }
    row["deviations"] = devs;
    row["within_tolerance"] = ok;
    if (ok && i != ref) {
      const double v = opt.values[i];
      if (!best || (opt.prefer_largest ? v > *best : v < *best)) best = v;
    }
    rows.push_back(row);
  }
  a["rows"] = rows;
  a["recommendation"] = best ? json(*best) : json(nullptr);
  return a;
}

std::string tune_markdown(const json& a, const std::string& figure_dir) {
  std::ostringstream md;
  const std::string param = a["param"];
  md << "Each value of `" << param << "` compared with the reference run `" << param << " = "
     << format_value(a["reference_value"].get<double>()) << "`. Summary metrics: relative deviation "
     << "|m − m_ref|/|m_ref|; series metrics: largest deviation from the reference curve divided by "
     << "the range it spans.\n\n";
  md << "| " << param << " |";
  for (const auto& m : a["metrics"]) md << " " << m["name"].get<std::string>() << " (tol " << m["tolerance"].get<double>() << ") |";
  md << " within tolerance |\n|---|";
  for (std::size_t i = 0; i < a["metrics"].size(); ++i) md << "---|";
  md << "---|\n";
  for (const auto& r : a["rows"]) {
    md << "| " << format_value(r["value"].get<double>()) << (r["reference"].get<bool>() ? " (reference)" : "") << " |";
    for (const auto& d : r["deviations"]) {
      if (d["deviation"].is_number()) {
        std::ostringstream s;
        s << std::setprecision(3) << d["deviation"].get<double>();
        if (d.contains("value") && d["value"].is_number()) s << " (" << std::setprecision(6) << d["value"].get<double>() << ")";
        md << " " << s.str() << " |";
      } else {
        md << " n/a |";
      }
    }
    md << " " << (r.contains("error") ? "run failed: " + r["error"].get<std::string>()
                                      : (r["within_tolerance"].get<bool>() ? "yes" : "no"))
       << " |\n";
  }
  md << "\n";
  if (a["recommendation"].is_number())
    md << "**Recommendation:** `" << param << " = " << format_value(a["recommendation"].get<double>())
       << "`, the " << a["prefer"].get<std::string>() << " value whose metrics all stay within tolerance of the reference.\n\n";
  else
    md << "**No value other than the reference meets every tolerance.**\n\n";
  if (a.contains("figures"))
    for (const auto& f : a["figures"]) md << "![" << f["title"].get<std::string>() << "](" << figure_dir << "/" << f["file"].get<std::string>() << ")\n\n";
  return md.str();
}

std::vector<CaseSpec> tune_cases(const TuneOptions& opt) {
  if (std::find(opt.values.begin(), opt.values.end(), opt.reference_value) == opt.values.end())
    throw InputError("--reference", format_value(opt.reference_value) + " is not one of --values");
  // Every case is validated before anything runs: a bad value is a bad input, not a failed run.
  std::vector<CaseSpec> cases;
  for (double v : opt.values) {
    std::vector<std::string> sets = opt.overrides;
    sets.push_back(opt.param + "=" + format_value(v));
    CaseSpec c = load_case(opt.case_file.string(), sets);
    const json* current = find_path(c.raw, opt.param);
    if (!current || !current->is_number())
      throw InputError(opt.param, "is not a numeric key of the case; tune sweeps numeric keys only");
    cases.push_back(std::move(c));
  }
  return cases;
}

std::string tune_run_label(const TuneOptions& opt, std::size_t i) { return value_dir(opt.param, opt.values[i]); }

std::string read_series(const fs::path& run_dir) {
  std::ifstream in(run_dir / "timeseries.csv");
  std::stringstream buf;
  buf << in.rdbuf();
  return buf.str();
}

namespace {

// The deviation of every metric against the swept value, and each series metric's curves, one
// per value.
json tune_figures(const TuneOptions& opt, const json& a, const std::vector<std::string>& series) {
  json figures = json::array();
  json f;
  f["file"] = "tune_deviation.png";
  f["title"] = "Deviation from the reference run against " + opt.param;
  f["xlabel"] = opt.param;
  f["ylabel"] = "relative deviation";
  f["yscale"] = "log";
  json ss = json::array();
  const double lo = *std::min_element(opt.values.begin(), opt.values.end());
  const double hi = *std::max_element(opt.values.begin(), opt.values.end());
  for (std::size_t k = 0; k < opt.metrics.size(); ++k) {
    json s = {{"label", opt.metrics[k].name}, {"style", "linepoints"}, {"x", json::array()}, {"y", json::array()}};
    for (const auto& r : a["rows"]) {
      const json& d = r["deviations"][k];
      if (!r["reference"].get<bool>() && d["deviation"].is_number() && d["deviation"].get<double>() > 0) {
        s["x"].push_back(r["value"]);
        s["y"].push_back(d["deviation"]);
      }
    }
    ss.push_back(s);
    ss.push_back({{"label", "tolerance " + opt.metrics[k].name}, {"style", "dotted"},
                  {"x", {lo, hi}}, {"y", {opt.metrics[k].tolerance, opt.metrics[k].tolerance}}});
  }
  f["series"] = ss;
  figures.push_back(f);
  for (const auto& m : opt.metrics) {
    if (!m.series) continue;
    json g;
    g["file"] = "tune_series_" + m.path + ".png";
    g["title"] = m.path + " against t for each " + opt.param;
    g["xlabel"] = "t";
    g["ylabel"] = m.path;
    json curves = json::array();
    for (std::size_t i = 0; i < series.size(); ++i) {
      const Columns c = parse_csv(series[i]);
      const auto* t = c.find("t");
      const auto* y = c.find(m.path);
      if (!t || !y) continue;
      curves.push_back({{"label", opt.param + " = " + format_value(opt.values[i])}, {"style", "line"}, {"x", *t}, {"y", *y}});
    }
    g["series"] = curves;
    figures.push_back(g);
  }
  return figures;
}

}  // namespace

int write_tune(const TuneOptions& opt, const TuneRuns& runs, const json& performance,
               const std::string& performance_text) {
  json a = tune_analysis(opt, runs.summaries, runs.series, runs.errors);
  a["case"] = opt.case_file.string();
  a["performance"] = performance;
  const json figures = tune_figures(opt, a, runs.series);
  a["figures"] = figures;

  fs::create_directories(opt.out_dir / "figures");
  write_file_atomic(opt.out_dir / "tune.json", a.dump(2) + "\n");
  const std::string python = python_interpreter();
  const fs::path script = opt.source_dir / "reports" / "make_figures.py";
  bool drawn = false;
  if (!python.empty() && fs::exists(script)) {
    const fs::path spec = opt.out_dir / "tune_figures.json";
    write_file_atomic(spec, json({{"benchmarks", {{{"figures", figures}}}}}).dump() + "\n");
    drawn = run_process({python, script.string(), spec.string(), (opt.out_dir / "figures").string()}, false).exit_code == 0;
  }
  std::string md = "# ibdem tune: " + opt.param + "\n\nCase `" + opt.case_file.string() + "`, " +
                   std::to_string(opt.values.size()) + " runs.\n\n" + tune_markdown(a, "figures");
  if (!drawn) md += "(Figures not drawn: no Python interpreter with matplotlib was found.)\n\n";
  md += "## Performance\n\n" + performance_text + "\n";
  write_file_atomic(opt.out_dir / "TUNE.md", md);
  std::cerr << "ibdem tune: wrote " << (opt.out_dir / "TUNE.md").string() << "\n";
  return a["recommendation"].is_number() ? exit_code::ok : exit_code::check_failed;
}

int run_tune(const TuneOptions& opt) {
  const std::vector<CaseSpec> cases = tune_cases(opt);
  // One pool of runs with a thread budget, as in verify (runner.hpp run_pool): the threads of a
  // worker that has no more runs go to the runs still going.
  const int total = opt.threads > 0 ? opt.threads : omp_get_num_procs();
  const int jobs = pool_workers(opt.jobs, total, cases.size());
  const int per_job = std::max(1, total / jobs);
  TuneRuns runs{std::vector<json>(cases.size()), std::vector<std::string>(cases.size()),
                std::vector<std::string>(cases.size())};
  std::vector<double> work;
  for (const auto& c : cases) work.push_back(estimated_work(c));
  const std::vector<std::size_t> order = pool_order(work, jobs);
  std::mutex log;
  const auto start = std::chrono::steady_clock::now();
  run_pool(order, jobs, total, [&](std::size_t i, const std::atomic<int>& share) {
    const fs::path dir = opt.out_dir / "runs" / tune_run_label(opt, i);
    std::error_code ec;
    fs::remove(dir / "summary.json", ec);
    try {
      RunOptions ro{dir, per_job, opt.progress && jobs == 1};
      ro.thread_share = &share;
      runs.summaries[i] = run_case(cases[i], ro);
      runs.series[i] = read_series(dir);
    } catch (const std::exception& e) {
      runs.errors[i] = e.what();
    }
    std::lock_guard<std::mutex> lock(log);
    std::cerr << "ibdem tune: " << opt.param << " = " << format_value(opt.values[i])
              << (runs.errors[i].empty() ? " done" : " failed: " + runs.errors[i]) << "\n";
  });
  if (const int sig = stop_signal()) throw Interrupted(sig);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const json perf = {{"jobs", jobs}, {"threads_per_job", per_job}, {"wall_seconds", wall}};
  return write_tune(opt, runs, perf,
                    std::to_string(jobs) + " run(s) at a time, " + std::to_string(per_job) + " thread(s) each; " +
                        format_value(wall) + " s of wall time.");
}

}  // namespace ibdem
