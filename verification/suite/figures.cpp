// The data of a benchmark's figures in results.json (reports/make_figures.py draws them): series
// of the runs' metrics or time series, reference lines and bands, GCI overlays, field snapshots.

#include "verification/suite/figures.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "verification/run/errors.hpp"
#include "verification/suite/checks/common.hpp"

namespace ibdem {

namespace fs = std::filesystem;

namespace {

using checks::fmt;
using checks::metric_of;
using checks::parameter_of;
using checks::read_column;
using checks::Run;

// The x of a run in a convergence or metric-vs-parameter figure: a run metric ("x_metric", e.g.
// metrics.cells_per_diameter when the swept parameter is not the resolution the figure names) or
// the swept parameter; its inverse, the spacing h, when `inverse`.
double figure_x(const json& spec, const Run& r, bool inverse) {
  const double p = spec.contains("x_metric") ? metric_of(r, spec["x_metric"]) : parameter_of(r, spec.at("parameter"));
  return inverse ? 1.0 / p : p;
}

// A coordinate or value of a figure given as a number or as a reference spec, resolved for the
// case of the first run; NAN if there are no runs or the reference does not resolve.
double number_or_reference(const json& v, const std::vector<Run>& runs, ReferenceStore& refs) {
  if (v.is_number()) return v.get<double>();
  try {
    return runs.empty() ? NAN : refs.resolve(v, runs.front().case_doc, runs.front().label).value;
  } catch (const InputError&) {
    return NAN;
  }
}

// Whether a figure or series shows run r: all runs, unless it names a subset in "runs".
bool shows_run(const json& spec, const Run& r) {
  return !spec.contains("runs") || std::find(spec["runs"].begin(), spec["runs"].end(), json(r.label)) != spec["runs"].end();
}

// Horizontal reference lines of a figure ("reference_line": one object or an array of them), each
// with the source in its "label": a reference spec ("reference": {"data": FILE, "key": K} or
// {"analytic": NAME}), a number ("value"), the reference of a check ("check": ID), or a run metric
// ("metric", of the run "run" or the first); "low" and "high" (numbers or specs) give a band.
json reference_lines(const json& spec, const std::vector<Run>& runs, const json& checks, ReferenceStore& refs) {
  json out = json::array();
  if (!spec.contains("reference_line") || runs.empty()) return out;
  const json& given = spec["reference_line"];
  const json list = given.is_array() ? given : json::array({given});
  auto value = [&](const json& v) { return number_or_reference(v, runs, refs); };
  for (const auto& l : list) {
    json line = {{"label", l.value("label", "")}, {"style", l.value("style", "dashed")}};
    double y = NAN;
    if (l.contains("low") && l.contains("high")) {
      line["low"] = value(l["low"]);
      line["high"] = value(l["high"]);
    } else if (l.contains("check")) {
      for (const auto& c : checks)
        if (c["id"] == l["check"] && c.contains("reference") && c["reference"].is_number()) {
          y = c["reference"].get<double>();
          break;
        }
    } else if (l.contains("metric")) {
      for (const auto& r : runs)
        if (!l.contains("run") || r.label == l["run"].get<std::string>()) {
          y = metric_of(r, l["metric"]);
          break;
        }
    } else {
      y = value(l.contains("reference") ? l["reference"] : l.at("value"));
    }
    if (!line.contains("low")) line["y"] = y;
    out.push_back(line);
  }
  return out;
}

// The Richardson-extrapolated value of a "gci" check of this benchmark ("gci_check": ID, or a list
// of IDs of which the first evaluated under this label is drawn) and the GCI band of its target
// run (the paper's resolution), for a metric-vs-parameter figure. Null if none is evaluated.
json gci_overlay(const json& spec, const std::vector<Run>& runs, const json& checks, bool inverse) {
  const json ids = spec["gci_check"].is_array() ? spec["gci_check"] : json::array({spec["gci_check"]});
  for (const auto& c : checks) {
    if (std::find(ids.begin(), ids.end(), c["id"]) == ids.end() || c["type"] != "gci") continue;
    json g = {{"check", c["id"]}, {"extrapolated", c["extrapolated"]}, {"order", c["value"]},
              {"target", c.value("target", "")}, {"target_value", c["target_value"]}, {"gci", c["gci_target"]}};
    for (const auto& r : runs)
      if (r.label == g["target"].get<std::string>()) g["x"] = figure_x(spec, r, inverse);
    const double f = c["target_value"].is_number() ? c["target_value"].get<double>() : NAN;
    const double band = c["gci_target"].is_number() ? c["gci_target"].get<double>() : NAN;
    g["band"] = band * std::abs(f);  // GCI is relative to the target value (Roache)
    return g;
  }
  return nullptr;
}

// One series of a convergence or metric-vs-parameter figure: a metric (or a reference, "minus"
// another) at each run, or a reference curve sampled in the parameter ("samples").
json parameter_series(const json& spec, const json& s, bool inverse, const std::vector<Run>& runs, ReferenceStore& refs) {
  const std::string param = spec.at("parameter");
  json series = {{"label", s.value("label", "")}, {"style", s.value("style", "points")}};
  json xs = json::array(), ys = json::array();
  if (s.contains("samples") && s.contains("reference") && !runs.empty()) {
    // A reference drawn as a curve: evaluated on "count" parameter values in [from, to] of
    // the case of the run named by "run" (default: the first run), e.g. the analytical T_c(e_n)
    // beside the measured points.
    const json& sm = s["samples"];
    const double lo = sm.at("from").get<double>(), hi = sm.at("to").get<double>();
    const int count = std::max(2, sm.value("count", 50));
    const Run* base = &runs.front();
    for (const auto& r : runs)
      if (sm.contains("run") && r.label == sm["run"].get<std::string>()) base = &r;
    json doc = base->case_doc;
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
    series["sampled"] = true;
  }
  for (const auto& r : runs) {
    if (s.contains("samples")) break;
    if (!shows_run(s, r)) continue;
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
    const double x = figure_x(spec, r, inverse);
    if (std::isnan(y) || std::isnan(x)) continue;
    xs.push_back(x);
    ys.push_back(y);
  }
  series["x"] = xs;
  series["y"] = ys;
  return series;
}

// A convergence figure (error against the spacing h, or against the resolution 1/h) or a metric
// against a parameter: the series, the x ticks at the runs ("xticks": "runs"), the slope guides
// of a convergence figure ("slopes"), reference lines and the GCI overlay.
void parameter_figure(json& fig, const json& spec, const std::string& type, const std::vector<Run>& runs,
                      const json& checks, ReferenceStore& refs) {
  const bool inverse = type == "convergence" && spec.value("spacing", "inverse") == "inverse";
  std::vector<double> ticks;
  for (const auto& s : spec.at("series")) {
    json series = parameter_series(spec, s, inverse, runs, refs);
    if (!series.value("sampled", false))
      for (const auto& x : series["x"]) ticks.push_back(x.get<double>());
    fig["series"].push_back(series);
  }
  fig["x_is_spacing"] = inverse;  // the slope guides rise with x; against a resolution they fall
  if (type == "convergence" && spec.contains("slopes")) fig["slopes"] = spec["slopes"];
  if (spec.value("xticks", "") == "runs") {
    std::sort(ticks.begin(), ticks.end());
    ticks.erase(std::unique(ticks.begin(), ticks.end()), ticks.end());
    json labels = json::array();
    for (double x : ticks) labels.push_back(inverse ? "1/" + fmt(1.0 / x, 4) : fmt(x, 4));
    fig["xticks"] = ticks;
    fig["xtick_labels"] = labels;
  }
  fig["reference_lines"] = reference_lines(spec, runs, checks, refs);
  if (spec.contains("gci_check")) fig["gci"] = gci_overlay(spec, runs, checks, inverse);
}

// y * "scale" + "shift" of a figure's column or curve (1 and 0 when absent; no shift added when
// zero, so that the values stay those of the file).
void rescale(std::vector<double>& y, const json& spec) {
  const double scale = spec.value("scale", 1.0), shift = spec.value("shift", 0.0);
  for (auto& v : y) v = shift != 0.0 ? v * scale + shift : v * scale;
}

// A time-series figure: the columns "columns" of each run's time series (or of another CSV a
// run writes, "file"), one series per run and column.
void timeseries_series(json& fig, const json& spec, const std::vector<Run>& runs) {
  for (const auto& r : runs) {
    if (r.summary.is_null()) continue;
    if (!shows_run(spec, r)) continue;
    // Another CSV a run writes (e.g. a radial profile) may stand in for the time series.
    const fs::path csv = r.dir / spec.value("file", "timeseries.csv");
    for (const auto& col : spec.at("columns")) {
      json series = {{"label", (runs.size() > 1 ? r.label + " " : "") + col.value("label", col.at("y").get<std::string>())},
                     {"style", col.value("style", "line")}};
      if (col.contains("same_color")) series["same_color"] = col["same_color"];  // pairs ours/reference
      // "colors": {run label: colour}, so that a run's lines and its measured points match.
      if (spec.contains("colors") && spec["colors"].contains(r.label)) series["color"] = spec["colors"][r.label];
      auto x = read_column(csv, col.value("x", "t"));
      auto y = read_column(csv, col.at("y").get<std::string>());
      rescale(y, col);
      series["x"] = x;
      series["y"] = y;
      fig["series"].push_back(series);
    }
  }
}

// Shaded x intervals of a figure, one per run shown and span: each span names a metric that is
// a pair [from, to] of the run's summary (e.g. the band of a kernel's support next to a wall).
void span_bands(json& fig, const json& spec, const std::vector<Run>& runs) {
  if (!spec.contains("spans")) return;
  fig["spans"] = json::array();
  for (const auto& r : runs) {
    if (r.summary.is_null() || !shows_run(spec, r)) continue;
    for (const auto& sp : spec["spans"]) {
      const json* v = find_path(r.summary, sp.at("metric").get<std::string>());
      if (!v || !v->is_array() || v->size() != 2 || !(*v)[0].is_number() || !(*v)[1].is_number()) continue;
      fig["spans"].push_back({{"from", (*v)[0]}, {"to", (*v)[1]}, {"run", r.label}, {"label", sp.value("label", "")}});
    }
  }
}

// Literature marks of a time-series figure: points or segments whose coordinates are numbers or
// reference specs ({"data": FILE, "key": ...}), e.g. a published peak speed as a line across the plot.
// A mark with "curve": {"data": FILE, "x": KEY, "y": KEY} is a measured history, the two arrays
// of a reference_data file ("scale" and "shift" applied to y: y * scale + shift).
void literature_marks(json& fig, const json& spec, const std::vector<Run>& runs, ReferenceStore& refs) {
  for (const auto& m : spec.value("references", json::array())) {
    json series = {{"label", m.value("label", "")}, {"style", m.value("style", "points")}};
    if (m.contains("same_color")) series["same_color"] = m["same_color"];
    if (m.contains("color")) series["color"] = m["color"];
    if (m.contains("curve")) {
      const json& c = m["curve"];
      const std::string file = c.at("data");
      auto y = checks::reference_array(refs, file, c.at("y").get<std::string>());
      rescale(y, c);
      series["x"] = checks::reference_array(refs, file, c.at("x").get<std::string>());
      series["y"] = y;
      fig["series"].push_back(series);
      continue;
    }
    json xs = json::array(), ys = json::array();
    for (std::size_t i = 0; i < m.at("x").size() && i < m.at("y").size(); ++i) {
      const double x = number_or_reference(m["x"][i], runs, refs), y = number_or_reference(m["y"][i], runs, refs);
      if (std::isnan(x) || std::isnan(y)) continue;
      xs.push_back(x);
      ys.push_back(y);
    }
    series["x"] = xs;
    series["y"] = ys;
    fig["series"].push_back(series);
  }
}

// The disks (x, y, radius) of a run at the row of its time series nearest to time tk; none
// without a time series or a finite time.
json disks_at(const std::vector<double>& t, double tk, const std::vector<std::vector<double>>& xs,
              const std::vector<std::vector<double>>& ys, const std::vector<double>& radius) {
  json disks = json::array();
  if (t.empty() || !std::isfinite(tk)) return disks;
  std::size_t best = 0;
  for (std::size_t i = 1; i < t.size(); ++i)
    if (std::abs(t[i] - tk) < std::abs(t[best] - tk)) best = i;
  for (std::size_t p = 0; p < radius.size(); ++p)
    if (best < xs[p].size() && best < ys[p].size()) disks.push_back({xs[p][best], ys[p][best], radius[p]});
  return disks;
}

// The disks (x, y, radius) of a snapshot's fields/disks_NNNN.csv.
json disks_of_snapshot(const fs::path& csv) {
  const auto x = read_column(csv, "x"), y = read_column(csv, "y"), r = read_column(csv, "radius");
  json disks = json::array();
  for (std::size_t p = 0; p < x.size() && p < y.size() && p < r.size(); ++p) disks.push_back({x[p], y[p], r[p]});
  return disks;
}

// One panel per field file of the run (fields/field_NNNN.vti, relative to out_dir), with its time
// and the disks at that time.
json field_panels(const Run& run, const fs::path& out_dir) {
  json panels = json::array();
  const fs::path csv = run.dir / "timeseries.csv";
  const auto t = read_column(csv, "t");
  std::vector<double> radius;
  for (const auto& p : run.case_doc.value("particles", json::array())) radius.push_back(0.5 * p.value("diameter", 0.0));
  std::vector<std::vector<double>> xs, ys;
  auto from_series = [&](double tk) {  // read once, and only for a snapshot without its disks file
    if (xs.empty())
      for (std::size_t p = 0; p < radius.size(); ++p) {
        xs.push_back(read_column(csv, "x_" + std::to_string(p)));
        ys.push_back(read_column(csv, "y_" + std::to_string(p)));
      }
    return disks_at(t, tk, xs, ys, radius);
  };
  for (int k = 0;; ++k) {
    char name[64];
    std::snprintf(name, sizeof name, "field_%04d.vti", k);
    const fs::path vti = run.dir / "fields" / name;
    if (!fs::exists(vti)) break;
    const auto times = run.case_doc.at("run").value("field_output", json::array());
    // A snapshot beyond run.field_output is the run's last state (e.g. the steady state of
    // a run that stops early): its time is the last row of the time series.
    const double tk = k < static_cast<int>(times.size()) ? times[k].get<double>() : (t.empty() ? NAN : t.back());
    // The disks of the snapshot itself where the run wrote them (every coupled run does), else
    // the row of the time series nearest to it.
    std::snprintf(name, sizeof name, "disks_%04d.csv", k);
    const fs::path disks_csv = run.dir / "fields" / name;
    json disks = fs::exists(disks_csv) ? disks_of_snapshot(disks_csv) : from_series(tk);
    panels.push_back({{"vti", fs::relative(vti, out_dir).generic_string()}, {"time", tk}, {"disks", std::move(disks)}});
  }
  return panels;
}

// Snapshots of a fluid field (VTK files of run.field_output) of one run, one panel per
// snapshot, with the disks drawn at their positions of that time.
void fields_figure(json& fig, const json& spec, const std::vector<Run>& runs, const fs::path& out_dir) {
  fig["kind"] = "fields";
  fig["field"] = spec.value("field", "vorticity");
  if (spec.contains("vmax")) fig["vmax"] = spec["vmax"];
  const Run* run = nullptr;
  for (const auto& r : runs)
    if (!r.summary.is_null() && (!spec.contains("run") || r.label == spec["run"].get<std::string>())) {
      run = &r;
      break;
    }
  fig["panels"] = run ? field_panels(*run, out_dir) : json::array();
}

}  // namespace

// `out_dir`: the report's directory; the field files a figure names are given relative to it, so
// that results.json does not depend on where the report was written (the figure script resolves
// them against the directory of results.json).
json figure_data(const json& spec, const std::string& bench, int index, const std::vector<Run>& runs,
                 const json& checks, ReferenceStore& refs, const fs::path& out_dir) {
  json fig;
  fig["file"] = bench + "_" + std::to_string(index) + ".png";
  for (const char* k : {"title", "xlabel", "ylabel", "xscale", "yscale", "caption", "x_range", "y_range"})
    if (spec.contains(k)) fig[k] = spec[k];
  fig["series"] = json::array();
  const std::string type = spec.at("type");
  if (type == "convergence" || type == "metric_vs_parameter") {
    parameter_figure(fig, spec, type, runs, checks, refs);
  } else if (type == "timeseries") {
    timeseries_series(fig, spec, runs);
    literature_marks(fig, spec, runs, refs);
    span_bands(fig, spec, runs);
  } else if (type == "fields") {
    fields_figure(fig, spec, runs, out_dir);
  } else {
    throw InputError("figures.type", "is \"" + type + "\", allowed: convergence, metric_vs_parameter, timeseries, fields");
  }
  return fig;
}

}  // namespace ibdem
