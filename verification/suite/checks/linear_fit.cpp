// The "linear_fit" check: a least-squares line through a metric of the runs.

#include "verification/suite/checks/registry.hpp"

namespace ibdem::checks {

// "linear_fit": least-squares fit metric = a + b x, x = ln(the parameter or the run metric
// "x_metric") ("x_scale": "log", the default) or the value itself ("linear"); gates R^2 >= min_r2
// and optionally the slope's range. With x = ln(offset) of a linear instability of growth rate
// s, an event time is ln(amplitude/offset)/s: the slope is -1/s.
void evaluate_linear_fit(const json& check, const CheckInput& in, json& rec) {
  const auto& selected = in.selected;
  const std::string metric = check.value("metric", "");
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
    const LineFit f = fit_line(xs, ys);
    a = f.intercept, b = f.slope;
    double mean = 0.0, ss_res = 0.0, ss_tot = 0.0;
    for (double y : ys) mean += y / n;
    for (int i = 0; i < n; ++i) {
      ss_res += (ys[i] - a - b * xs[i]) * (ys[i] - a - b * xs[i]);
      ss_tot += (ys[i] - mean) * (ys[i] - mean);
    }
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
}

}  // namespace ibdem::checks
