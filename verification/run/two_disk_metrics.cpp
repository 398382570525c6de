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

using Row = std::vector<double>;

// The columns of the two bodies in the time series, the upper one (at the start) first: disks in
// a plane (x, y; gravity along -y) or spheres in a box (x, y, z; gravity along -z).  The vertical
// is the last position column, its velocity v (disks) or w (spheres).
struct TwoDisks {
  int it, up, lo;
  bool box;
  int xu, yu, zu, vu, xl, yl, zl, vl;  // zu, zl: the vertical position columns (y of disks)
  double r_sum;  // sum of the radii, also the mean diameter
  // Surface gap of a row.
  double gap(const Row& r) const {
    const double dx = r[xu] - r[xl], dy = r[yu] - r[yl];
    return (box ? std::hypot(dx, dy, r[zu] - r[zl]) : std::hypot(dx, dy)) - r_sum;
  }
  // Height of the upper body over the lower one.
  double rise(const Row& r) const { return r[zu] - r[zl]; }
};

double height(const ParticleSpec& p, bool box) { return box ? p.position_z : p.position.y(); }

TwoDisks two_disks(const CaseSpec& c, const TimeSeries& s) {
  TwoDisks d;
  d.box = c.domain.dimension == 3;
  d.it = column_index(s, "t");
  d.up = height(c.particles[0], d.box) >= height(c.particles[1], d.box) ? 0 : 1;
  d.lo = 1 - d.up;
  const auto col = [&](const char* q, int p) { return column_index(s, std::string(q) + "_" + std::to_string(p)); };
  const char* vertical = d.box ? "z" : "y";
  const char* speed = d.box ? "w" : "v";
  d.xu = col("x", d.up), d.yu = col("y", d.up), d.zu = col(vertical, d.up), d.vu = col(speed, d.up);
  d.xl = col("x", d.lo), d.yl = col("y", d.lo), d.zl = col(vertical, d.lo), d.vl = col(speed, d.lo);
  d.r_sum = 0.5 * (c.particles[0].diameter + c.particles[1].diameter);
  return d;
}

// What the contact model logged for the pair of disks.
struct PairContact {
  std::vector<double> first_times;  // of each record of the pair
  double peak_overlap_over_radius = 0.0, active_time = 0.0;
  int count = 0;
};

PairContact pair_contact(const json& summary) {
  PairContact pc;
  for (const auto& ct : summary.value("contacts", json::array())) {
    const auto& b = ct["bodies"];
    if (b.size() == 2 && b[0].is_number() && b[1].is_number()) {
      if (ct["first_time"].is_number()) pc.first_times.push_back(ct["first_time"].get<double>());
      pc.peak_overlap_over_radius = ct.value("max_overlap_over_radius", 0.0);
      pc.active_time = ct.value("duration", 0.0);
      pc.count = ct.value("count", 0);
    }
  }
  return pc;
}

// Drafting, kissing and tumbling (DKT): the times of its events.
struct DktEvents {
  std::optional<double> drafting, kissing, kissing_end, tumbling, overtaking;
};

DktEvents dkt_events(const TimeSeries& s, const TwoDisks& d, double dx, const PairContact& pc) {
  DktEvents e;
  // Drafting: −v_upper > 1.05 (−v_lower), both settling.
  e.drafting = first_crossing(s, d.it, 0.0, [&](const Row& r) {
    return 1.05 * std::max(-r[d.vl], 0.0) - std::max(-r[d.vu], 0.0);
  });
  // Kissing: the gap falls below δx, or the contact model's first contact, whichever is first.
  e.kissing = first_crossing(s, d.it, 0.0, [&](const Row& r) { return d.gap(r) - dx; });
  for (const double t : pc.first_times)
    if (!e.kissing || t < *e.kissing) e.kissing = t;
  if (e.kissing) {
    e.kissing_end = first_crossing(s, d.it, *e.kissing, [&](const Row& r) { return dx - d.gap(r); });
    e.tumbling = first_crossing(s, d.it, *e.kissing, [&](const Row& r) { return d.rise(r); });
    if (e.tumbling)
      e.overtaking =
          first_crossing(s, d.it, *e.tumbling, [&](const Row& r) { return d.rise(r) + d.r_sum; });
  }
  return e;
}

// Kissing duration: the total time with the gap below δx (the kissing test), crossings
// interpolated linearly; an episode is one interval of it.
struct Kissing {
  double duration = 0.0;
  int episodes = 0;
};

Kissing kissing_time(const TimeSeries& s, const TwoDisks& d, double dx) {
  Kissing k;
  k.episodes = d.gap(s.rows[0]) < dx ? 1 : 0;
  for (std::size_t i = 1; i < s.rows.size(); ++i) {
    const double t0 = s.rows[i - 1][d.it], t1 = s.rows[i][d.it];
    const double a = d.gap(s.rows[i - 1]) - dx, b = d.gap(s.rows[i]) - dx;
    if (a < 0.0 && b < 0.0) k.duration += t1 - t0;
    else if (a < 0.0) k.duration += (t1 - t0) * a / (a - b);
    else if (b < 0.0) k.duration += (t1 - t0) * b / (b - a);
    if (a >= 0.0 && b < 0.0) ++k.episodes;
  }
  return k;
}

// The smallest surface gap and the first time it occurs; adds the gap as a column of its own,
// for the gap-against-time figure.
std::pair<double, double> add_gap_column(TimeSeries& s, const TwoDisks& d) {
  double min_gap = d.gap(s.rows[0]);
  double t_min_gap = s.rows[0][d.it];
  for (const auto& r : s.rows)
    if (d.gap(r) < min_gap) {
      min_gap = d.gap(r);
      t_min_gap = r[d.it];
    }
  std::vector<double> gaps;
  for (const auto& r : s.rows) gaps.push_back(d.gap(r));
  s.columns.push_back("gap_0_1");
  for (std::size_t k = 0; k < gaps.size(); ++k) s.rows[k].push_back(gaps[k]);
  return {min_gap, t_min_gap};
}

double max_reynolds(const json& summary) {
  double max_re = 0.0;
  for (const auto& p : summary.value("particles", json::array()))
    if (p.contains("max_reynolds") && p["max_reynolds"].is_number()) max_re = std::max(max_re, p["max_reynolds"].get<double>());
  return max_re;
}

}  // namespace

void add_two_disk_metrics(const CaseSpec& c, double dx, RunOutput& out) {
  if (c.particles.size() != 2)
    throw InputError("run.analysis", "\"dkt\" needs exactly two particles, the case has " + std::to_string(c.particles.size()));
  if (c.domain.dimension == 3 && (c.gravity.x() != 0.0 || c.gravity.y() != 0.0 || c.gravity_z >= 0.0))
    throw InputError("gravity", "\"dkt\" of two spheres needs gravity along -z, e.g. [0, 0, -981]");
  TimeSeries& s = out.series;
  if (s.rows.size() < 2) return;
  const TwoDisks d = two_disks(c, s);
  const PairContact pc = pair_contact(out.summary);
  const DktEvents e = dkt_events(s, d, dx, pc);
  const Kissing k = kissing_time(s, d, dx);
  const bool dkt = e.drafting && e.kissing && e.tumbling && *e.drafting < *e.kissing && *e.kissing < *e.tumbling;
  const bool sequence = dkt && e.overtaking && *e.tumbling < *e.overtaking;
  const auto [min_gap, t_min_gap] = add_gap_column(s, d);

  json& m = out.summary["metrics"];
  m["upper_particle"] = d.up;
  const ParticleSpec &pu = c.particles[d.up], &pl = c.particles[d.lo];
  m["initial_offset"] = d.box ? std::hypot(pu.position.x() - pl.position.x(), pu.position.y() - pl.position.y())
                              : std::abs(pu.position.x() - pl.position.x());
  m["drafting_time"] = opt(e.drafting);
  m["kissing_time"] = opt(e.kissing);
  m["kissing_end_time"] = opt(e.kissing_end);
  m["kissing_duration"] = k.duration;
  m["kissing_episodes"] = k.episodes;
  m["tumbling_time"] = opt(e.tumbling);
  m["overtaking_time"] = opt(e.overtaking);
  m["min_gap"] = min_gap;
  m["min_gap_over_dx"] = min_gap / dx;
  m["min_gap_time"] = t_min_gap;
  m["contact_active_time"] = pc.active_time;
  m["contact_count"] = pc.count;
  m["peak_overlap_over_radius"] = pc.peak_overlap_over_radius;
  m["sequence_ok"] = sequence ? 1 : 0;
  m["drafting_kissing_tumbling_ok"] = dkt ? 1 : 0;
  m["end_time_reached"] = s.rows.back()[d.it];
  m["max_reynolds"] = max_reynolds(out.summary);
}

}  // namespace ibdem
