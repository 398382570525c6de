#include "verification/run/two_disk_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "verification/run/errors.hpp"

namespace ibdem {

namespace {

int column_index(const TimeSeries& s, const std::string& name) {
  const auto it = std::find(s.columns.begin(), s.columns.end(), name);
  if (it == s.columns.end()) throw std::logic_error("two-disk metrics: no column " + name);
  return static_cast<int>(it - s.columns.begin());
}

// First time after t_after at which f(row) changes sign from >= 0 to < 0, interpolated.
template <class F>
std::optional<double> first_crossing(const TimeSeries& s, int it, double t_after, F f) {
  for (std::size_t k = 1; k < s.rows.size(); ++k) {
    const double t0 = s.rows[k - 1][it], t1 = s.rows[k][it];
    if (t1 <= t_after) continue;
    const double a = f(s.rows[k - 1]), b = f(s.rows[k]);
    if (a >= 0.0 && b < 0.0) {
      const double t = t0 + (t1 - t0) * a / (a - b);
      if (t > t_after) return t;
    }
  }
  return std::nullopt;
}

json opt(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

}  // namespace

void add_two_disk_metrics(const CaseSpec& c, double dx, RunOutput& out) {
  if (c.particles.size() != 2)
    throw InputError("run.analysis", "\"dkt\" needs exactly two particles, the case has " + std::to_string(c.particles.size()));
  TimeSeries& s = out.series;
  if (s.rows.size() < 2) return;
  const int it = column_index(s, "t");
  const int up = c.particles[0].position.y() >= c.particles[1].position.y() ? 0 : 1;
  const int lo = 1 - up;
  const auto col = [&](const char* q, int p) { return column_index(s, std::string(q) + "_" + std::to_string(p)); };
  const int xu = col("x", up), yu = col("y", up), vu = col("v", up);
  const int xl = col("x", lo), yl = col("y", lo), vl = col("v", lo);
  const double r_sum = 0.5 * (c.particles[0].diameter + c.particles[1].diameter);
  const double d_mean = r_sum;  // the mean diameter of the two disks

  const auto gap = [&](const std::vector<double>& r) {
    return std::hypot(r[xu] - r[xl], r[yu] - r[yl]) - r_sum;
  };
  double min_gap = gap(s.rows[0]);
  double t_min_gap = s.rows[0][it];
  for (const auto& r : s.rows)
    if (gap(r) < min_gap) {
      min_gap = gap(r);
      t_min_gap = r[it];
    }

  // Drafting: −v_upper > 1.05 (−v_lower), both settling.
  const auto drafting = first_crossing(s, it, 0.0, [&](const std::vector<double>& r) {
    return 1.05 * std::max(-r[vl], 0.0) - std::max(-r[vu], 0.0);
  });

  // Kissing: the gap falls below δx, or the contact model's first contact, whichever is first.
  std::optional<double> kissing = first_crossing(s, it, 0.0, [&](const std::vector<double>& r) { return gap(r) - dx; });
  double peak_overlap_over_radius = 0.0, contact_active_time = 0.0;
  int contact_count = 0;
  for (const auto& ct : out.summary.value("contacts", json::array())) {
    const auto& b = ct["bodies"];
    if (b.size() == 2 && b[0].is_number() && b[1].is_number()) {
      if (ct["first_time"].is_number()) {
        const double t = ct["first_time"].get<double>();
        if (!kissing || t < *kissing) kissing = t;
      }
      peak_overlap_over_radius = ct.value("max_overlap_over_radius", 0.0);
      contact_active_time = ct.value("duration", 0.0);
      contact_count = ct.value("count", 0);
    }
  }
  std::optional<double> kissing_end, tumbling, overtaking;
  if (kissing) {
    kissing_end = first_crossing(s, it, *kissing, [&](const std::vector<double>& r) { return dx - gap(r); });
    tumbling = first_crossing(s, it, *kissing, [&](const std::vector<double>& r) { return r[yu] - r[yl]; });
    if (tumbling)
      overtaking = first_crossing(s, it, *tumbling, [&](const std::vector<double>& r) { return r[yu] - r[yl] + d_mean; });
  }
  // Kissing duration: the total time with the gap below δx (the kissing test), crossings
  // interpolated linearly; an episode is one interval of it.
  double kissing_duration = 0.0;
  int kissing_episodes = gap(s.rows[0]) < dx ? 1 : 0;
  for (std::size_t k = 1; k < s.rows.size(); ++k) {
    const double t0 = s.rows[k - 1][it], t1 = s.rows[k][it];
    const double a = gap(s.rows[k - 1]) - dx, b = gap(s.rows[k]) - dx;
    if (a < 0.0 && b < 0.0) kissing_duration += t1 - t0;
    else if (a < 0.0) kissing_duration += (t1 - t0) * a / (a - b);
    else if (b < 0.0) kissing_duration += (t1 - t0) * b / (b - a);
    if (a >= 0.0 && b < 0.0) ++kissing_episodes;
  }

  const bool sequence = drafting && kissing && tumbling && overtaking && *drafting < *kissing && *kissing < *tumbling &&
                        *tumbling < *overtaking;

  // The surface gap as a column of its own, for the gap-against-time figure.
  std::vector<double> gaps;
  for (const auto& r : s.rows) gaps.push_back(gap(r));
  out.series.columns.push_back("gap_0_1");
  for (std::size_t k = 0; k < gaps.size(); ++k) out.series.rows[k].push_back(gaps[k]);

  json& m = out.summary["metrics"];
  m["upper_particle"] = up;
  m["initial_offset"] = std::abs(c.particles[up].position.x() - c.particles[lo].position.x());
  m["drafting_time"] = opt(drafting);
  m["kissing_time"] = opt(kissing);
  m["kissing_end_time"] = opt(kissing_end);
  m["kissing_duration"] = kissing_duration;
  m["kissing_episodes"] = kissing_episodes;
  m["tumbling_time"] = opt(tumbling);
  m["overtaking_time"] = opt(overtaking);
  m["min_gap"] = min_gap;
  m["min_gap_over_dx"] = min_gap / dx;
  m["min_gap_time"] = t_min_gap;
  m["contact_active_time"] = contact_active_time;
  m["contact_count"] = contact_count;
  m["peak_overlap_over_radius"] = peak_overlap_over_radius;
  m["sequence_ok"] = sequence ? 1 : 0;
  m["end_time_reached"] = s.rows.back()[it];
  double max_re = 0.0;
  for (const auto& p : out.summary.value("particles", json::array()))
    if (p.contains("max_reynolds") && p["max_reynolds"].is_number()) max_re = std::max(max_re, p["max_reynolds"].get<double>());
  m["max_reynolds"] = max_re;
}

}  // namespace ibdem
