// The helpers of checks/common.hpp, and observed_order (suite.hpp).

#include "verification/suite/checks/common.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

#include <Eigen/Dense>

#include "verification/run/errors.hpp"

namespace ibdem {

namespace checks {

std::string fmt(double v, int prec) {
  if (std::isnan(v)) return "n/a";
  std::ostringstream ss;
  ss.precision(prec);
  ss << v;
  return ss.str();
}

std::vector<double> read_column(const std::filesystem::path& csv, const std::string& name) {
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

std::vector<double> reference_array(ReferenceStore& refs, const std::string& file, const std::string& key) {
  const json& v = refs.at(file, key);
  if (!v.is_array() || v.empty() || !std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_number(); }))
    throw InputError("reference_data/" + file, "\"" + key + "\" is not an array of numbers");
  return v.get<std::vector<double>>();
}

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  const int n = static_cast<int>(x.size());
  if (n < 2) return {};
  Eigen::MatrixXd a(n, 2);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    a(i, 0) = x[i];
    a(i, 1) = 1.0;
    b(i) = y[i];
  }
  const Eigen::Vector2d c = a.colPivHouseholderQr().solve(b);
  return {c(0), c(1)};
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
  if (check.contains("claim")) rec["claim"] = check["claim"];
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

}  // namespace checks

double observed_order(const std::vector<double>& h, const std::vector<double>& error) {
  // Fit log e = p log h + c; p is the observed order.
  std::vector<double> lh, le;
  for (std::size_t i = 0; i < h.size(); ++i) lh.push_back(std::log(h[i])), le.push_back(std::log(error[i]));
  return checks::fit_line(lh, le).slope;
}

}  // namespace ibdem
