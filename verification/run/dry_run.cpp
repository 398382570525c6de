// Dry DEM runs: particles and walls without fluid (BENCHMARKS.md A1–A6).  The case is in its own
// units (the paper's dry tests are in "lattice units", M = 20, R = 10) and is handed to the DEM
// unchanged: a dry case has no lattice to convert to.
//
// Impact velocity "auto" (contact.impact_velocity, U_0 of the calibration, METHOD.md §4): the
// largest normal speed at which any contact of the case can start, estimated from the initial
// state as the largest of
//   - |U_i − U_j| for every pair of free or prescribed particles (the closing speed if they
//     head for each other),
//   - sqrt(|U_i|² + 2 |g| h_i) for every particle, h_i the distance it can fall along gravity
//     before it touches a wall (its speed on reaching that wall if it fell freely),
// and, if all of these vanish (everything at rest, no gravity pulling anything), an error.  A
// disk resting on a wall under gravity gives h_i = 0 and U_0 = |U_i|; if that is zero too the
// estimate is sqrt(|g| δ_max), the speed for which the calibrated contact holds the disk's weight
// at a static overlap of δ_max (k_n δ_s = m g with k_n = m ω_0², ω_0 ≈ U_0/δ_max).

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>

#include "solver/dem/diagnostics.hpp"
#include "solver/dem/system.hpp"
#include "verification/analytic/collision.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/loop.hpp"
#include "verification/run/observers.hpp"
#include "verification/run/progress.hpp"
#include "verification/suite/references.hpp"
#include "verification/run/runner.hpp"

namespace ibdem {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();


double particle_mass(const ParticleSpec& p) {
  const double r = p.diameter / 2;
  return p.mass ? *p.mass : *p.density * std::numbers::pi * r * r;
}

// Distance particle p can fall along gravity before touching a wall (infinite if none).
double fall_height(const CaseSpec& c, const ParticleSpec& p) {
  const double g = c.gravity.norm();
  if (g == 0.0) return 0.0;
  const Vec2 dir = c.gravity / g;
  const double r = p.diameter / 2;
  double h = std::numeric_limits<double>::infinity();
  if (!c.domain.periodic_x) {
    if (dir.x() < 0) h = std::min(h, (p.position.x() - r) / -dir.x());
    if (dir.x() > 0) h = std::min(h, (c.domain.width - p.position.x() - r) / dir.x());
  }
  if (!c.domain.periodic_y) {
    if (dir.y() < 0) h = std::min(h, (p.position.y() - r) / -dir.y());
    if (dir.y() > 0) h = std::min(h, (c.domain.height - p.position.y() - r) / dir.y());
  }
  return std::isfinite(h) ? std::max(0.0, h) : 0.0;
}

}  // namespace

// The U_0 that "auto" stands for (see the file comment).  Throws InputError if it cannot be
// estimated.
double estimate_impact_velocity(const CaseSpec& c) {
  double u0 = 0.0;
  const double g = c.gravity.norm();
  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    const auto& p = c.particles[i];
    for (std::size_t j = 0; j < i; ++j) u0 = std::max(u0, (p.velocity - c.particles[j].velocity).norm());
    if (!p.fixed) u0 = std::max(u0, std::sqrt(p.velocity.squaredNorm() + 2.0 * g * fall_height(c, p)));
  }
  if (u0 == 0.0 && g > 0.0) {
    double r_min = std::numeric_limits<double>::infinity();
    for (const auto& p : c.particles) r_min = std::min(r_min, p.diameter / 2);
    u0 = std::sqrt(g * c.contact.delta_max_over_radius * r_min);
  }
  if (!(u0 > 0.0))
    throw InputError("contact.impact_velocity",
                     "\"auto\" cannot estimate an impact speed (nothing moves and no gravity); give a number > 0");
  return u0;
}

namespace {

dem::ContactParameters contact_parameters(const CaseSpec& c) {
  dem::ContactParameters p;
  p.delta_max_over_radius = c.contact.delta_max_over_radius;
  p.restitution = c.contact.restitution;
  p.friction = c.contact.friction;
  p.impact_velocity = c.contact.impact_velocity ? *c.contact.impact_velocity : estimate_impact_velocity(c);
  p.tangential_stiffness_ratio = c.contact.tangential_stiffness_ratio;
  p.tangential_damping = c.contact.tangential_damping;
  return p;
}

dem::ContactModel make_model(const CaseSpec& c) {
  try {
    return dem::ContactModel(contact_parameters(c));
  } catch (const dem::ParameterError& e) {
    throw InputError(e.key(), "is " + format_number(e.value()) + ", allowed " + e.allowed());
  }
}

dem::Box make_box(const CaseSpec& c) {
  return dem::Box::closed(c.domain.width, c.domain.height, c.domain.periodic_x, c.domain.periodic_y);
}

json body_json(int body) {
  return dem::is_wall(body) ? json(dem::body_name(body)) : json(body);
}

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::uint64_t pair_key(int a, int b) {
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b + 4);
}

// Unit normal from a disk into a wall and the tangent e_z × n (contact_kernel.hpp convention).
Vec2 wall_normal(int body) {
  switch (dem::wall_of(body)) {
    case dem::Wall::left: return Vec2(-1, 0);
    case dem::Wall::right: return Vec2(1, 0);
    case dem::Wall::bottom: return Vec2(0, -1);
    case dem::Wall::top: return Vec2(0, 1);
  }
  return Vec2::Zero();
}

}  // namespace

namespace {

// The case's disks in the DEM system, each inside the box and none overlapping another deeper
// than the calibrated maximum of that pair; gravity as an external load.
void add_particles(const CaseSpec& c, const dem::ContactModel& model, dem::System& sys) {
  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    const auto& ps = c.particles[i];
    const std::string key = "particles." + std::to_string(i);
    const double r = ps.diameter / 2;
    const double m = particle_mass(ps);
    if (!(m > 0.0) || !std::isfinite(m)) throw InputError(key + ".mass", "is " + format_number(m) + ", allowed > 0");
    // The disk itself, not only its centre, must lie in the box (up to the tolerated overlap).
    const double tol = model.max_overlap(r);
    const auto outside = [&](double lo_gap, double hi_gap) { return lo_gap < -tol || hi_gap < -tol; };
    if ((!c.domain.periodic_x && outside(ps.position.x() - r, c.domain.width - ps.position.x() - r)) ||
        (!c.domain.periodic_y && outside(ps.position.y() - r, c.domain.height - ps.position.y() - r)))
      throw InputError(key + ".position", "puts the disk outside the domain [0, " + format_number(c.domain.width) + "] x [0, " +
                                              format_number(c.domain.height) + "] by more than delta_max = " + format_number(tol));
    dem::ParticleSpec s;
    s.position = ps.position;
    s.velocity = ps.velocity;
    s.angular_velocity = ps.angular_velocity;
    s.radius = r;
    s.mass = m;
    s.prescribed = ps.fixed;
    sys.add_particle(s);
  }
  for (int i = 0; i < sys.particles().size(); ++i)
    for (int j = 0; j < i; ++j) {
      const double d = sys.overlap(j, i);
      const double limit = sys.max_overlap_target(j, i);
      if (d > limit * (1 + 1e-12))
        throw InputError("particles." + std::to_string(i) + ".position",
                         "overlaps particles." + std::to_string(j) + " by " + format_number(d) +
                             " (allowed: at most the calibrated delta_max = " + format_number(limit) + "; touching is fine)");
    }
  auto& P = sys.particles();
  for (int i = 0; i < P.size(); ++i) sys.set_external_load(i, P.mass[i] * c.gravity, 0.0);
}

class DemSimulation : public Simulation {
 public:
  DemSimulation(const CaseSpec& c, dem::System& sys, double dt) : c_(c), sys_(sys), dt_(dt) {}
  void advance(long step) override {
    sys_.step(dt_);
    check(step);
  }
  double time(long) const override { return sys_.time(); }

 private:
  void check(long step) const {
    const auto& P = sys_.particles();
    for (int i = 0; i < P.size(); ++i) {
      const double sp = std::hypot(P.u[i], P.v[i]);
      if (!std::isfinite(sp) || !std::isfinite(P.omega[i]) || !std::isfinite(P.x[i]) || !std::isfinite(P.y[i]))
        throw Divergence(step, sys_.time(), "particle " + std::to_string(i) + " has a non-finite state");
      const double r = P.radius[i];
      if ((!c_.domain.periodic_x && (P.x[i] < -r || P.x[i] > c_.domain.width + r)) ||
          (!c_.domain.periodic_y && (P.y[i] < -r || P.y[i] > c_.domain.height + r)))
        throw Divergence(step, sys_.time(),
                         "particle " + std::to_string(i) + " left the domain; likely cause: the impact is much faster "
                         "than contact.impact_velocity, so the contacts are too soft or under-resolved");
    }
  }
  const CaseSpec& c_;
  dem::System& sys_;
  double dt_;
};

// Rows: t and the particle columns while running; the overlap columns, once it is known which
// pairs touched, at the end (every particle pair of small systems and every pair that touched).
class DryRows {
 public:
  explicit DryRows(const dem::System& sys) : sys_(sys) {}
  void record() {
    const auto& P = sys_.particles();
    std::vector<double> row{sys_.time()};
    for (int i = 0; i < P.size(); ++i) row.insert(row.end(), {P.x[i], P.y[i], P.u[i], P.v[i], P.omega[i], 0.0, 0.0});
    std::map<std::uint64_t, double> ov;
    for (const auto& o : sys_.overlaps()) {
      ov[pair_key(o.body_a, o.body_b)] = o.overlap;
      touched_.insert(pair_key(o.body_a, o.body_b));
    }
    rows_.push_back(std::move(row));
    overlaps_.push_back(std::move(ov));
  }
  TimeSeries finish() {
    const int n = sys_.particles().size();
    if (n <= 10)
      for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j) touched_.insert(pair_key(i, j));
    TimeSeries ts;
    ts.columns.push_back("t");
    for (int i = 0; i < n; ++i)
      for (const char* q : {"x_", "y_", "u_", "v_", "omega_", "fx_", "fy_"}) ts.columns.push_back(q + std::to_string(i));
    const std::vector<std::uint64_t> keys(touched_.begin(), touched_.end());
    for (auto k : keys) {
      const int a = static_cast<int>(k >> 32), b = static_cast<int>(k & 0xffffffffu) - 4;
      ts.columns.push_back("overlap_" + std::to_string(a) + "_" + dem::body_name(b));
    }
    for (std::size_t r = 0; r < rows_.size(); ++r)
      for (auto k : keys) {
        auto it = overlaps_[r].find(k);
        rows_[r].push_back(it == overlaps_[r].end() ? 0.0 : it->second);
      }
    ts.rows = std::move(rows_);
    return ts;
  }

 private:
  const dem::System& sys_;
  std::vector<std::vector<double>> rows_;
  std::vector<std::map<std::uint64_t, double>> overlaps_;
  std::set<std::uint64_t> touched_;
};

// Analysis "rolling": the first zero of the contact-point slip of particle 0 on the bottom
// wall, and the mean velocities over the last fifth of the run.
class RollingProbe : public Observer {
 public:
  RollingProbe(const CaseSpec& c, const dem::System& sys) : c_(c), sys_(sys) { probe(); }
  void after_step(long, long) override { probe(); }
  void add_metrics(json& metrics) const;

 private:
  void probe();
  const CaseSpec& c_;
  const dem::System& sys_;
  double slip_prev = nan, t_prev = 0.0, u_prev = 0.0, w_prev = 0.0;
  double t_roll = nan, u_roll = nan, w_roll = nan;
  double u_sum = 0.0, w_sum = 0.0;
  long n_sum = 0;
};

const int bottom_wall = dem::wall_body(dem::Wall::bottom);

void RollingProbe::probe() {
  const auto& P = sys_.particles();
  const double d = sys_.overlap(0, bottom_wall);
  const double slip = P.u[0] + P.omega[0] * (P.radius[0] - 0.5 * d);
  if (std::isnan(t_roll) && !std::isnan(slip_prev) && slip_prev != 0.0 && slip * slip_prev <= 0.0) {
    // First zero of the contact-point slip (either sign), linearly interpolated within the step.
    const double s = slip_prev / (slip_prev - slip);
    t_roll = t_prev + s * (sys_.time() - t_prev);
    u_roll = u_prev + s * (P.u[0] - u_prev);
    w_roll = w_prev + s * (P.omega[0] - w_prev);
  }
  // Mean over the last fifth of the run: the stuck tangential spring (γ_t = 0) keeps oscillating
  // about the rolling state with amplitude μ g/ω_t, which the rigid-disk solution does not have.
  if (sys_.time() >= 0.8 * c_.run.end_time && !std::isnan(t_roll)) {
    u_sum += P.u[0];
    w_sum += P.omega[0];
    ++n_sum;
  }
  slip_prev = slip;
  t_prev = sys_.time();
  u_prev = P.u[0];
  w_prev = P.omega[0];
}

void RollingProbe::add_metrics(json& metrics) const {
  const auto& P = sys_.particles();
  metrics["rolling_time"] = t_roll;
  metrics["velocity_at_rolling"] = u_roll;
  metrics["angular_velocity_at_rolling"] = w_roll;
  metrics["velocity_after"] = P.u[0];
  metrics["angular_velocity_after"] = P.omega[0];
  metrics["mean_velocity_after"] = n_sum ? u_sum / n_sum : nan;
  metrics["mean_angular_velocity_after"] = n_sum ? w_sum / n_sum : nan;
  metrics["slip_after"] = P.u[0] + P.omega[0] * (P.radius[0] - 0.5 * sys_.overlap(0, bottom_wall));
}

// Analysis "oblique": how many of the steps in contact with a wall ended sliding (Eq. 26), and
// the velocities after the first wall contact in its (n, t) frame.
class ObliqueProbe : public Observer {
 public:
  explicit ObliqueProbe(const dem::System& sys) : sys_(sys) {}
  void after_step(long, long) override {
    for (const auto& k : sys_.contacts())
      if (k.body_a == 0 && dem::is_wall(k.body_b)) {
        ++contact_steps_;
        if (k.sliding) ++sliding_steps_;
      }
  }
  void add_metrics(const std::vector<dem::ContactRecord>& log, json& metrics) const {
    const auto& P = sys_.particles();
    const dem::ContactRecord* r = nullptr;
    for (const auto& rec : log)
      if (rec.body_a == 0 && dem::is_wall(rec.body_b) && (!r || rec.first_time < r->first_time)) r = &rec;
    if (!r) return;
    const Vec2 nn = wall_normal(r->body_b), tt(-nn.y(), nn.x());
    const Vec2 u(P.u[0], P.v[0]);
    metrics["wall"] = dem::body_name(r->body_b);
    metrics["normal_velocity_after"] = u.dot(nn);  // negative: leaving the wall
    metrics["tangential_velocity_after"] = u.dot(tt);
    metrics["angular_velocity_after"] = P.omega[0];
    metrics["restitution"] = number_or_null(r->restitution);
    metrics["contact_time"] = r->duration;
    metrics["collision_complete"] = !r->ongoing && r->count == 1;
    metrics["sliding_fraction"] = contact_steps_ ? static_cast<double>(sliding_steps_) / contact_steps_ : nan;
  }

 private:
  const dem::System& sys_;
  long contact_steps_ = 0, sliding_steps_ = 0;
};

// Eq. 31 with the calibration of the case (computed independently of solver/dem) and the
// measured approach speed, started at the interpolated first touch; the analytical overlap as
// the series column overlap_0_1_eq31.
void add_head_on_overlap(const dem::System& sys, const dem::ContactRecord& r, TimeSeries& series, json& metrics) {
  const dem::ContactParameters& cp = sys.model().parameters();
  metrics["contact_time"] = r.duration;
  metrics["max_overlap"] = r.max_overlap;
  metrics["max_overlap_over_radius"] = r.max_overlap_over_radius;
  const double r_eq = sys.equivalent_radius(0, 1);
  analytic::SpringDashpot eq =
      analytic::SpringDashpot::calibrated(cp.delta_max_over_radius * r_eq, cp.restitution, cp.impact_velocity);
  eq.u0 = r.normal_velocity_before;
  const double delta_max = eq.max_overlap();
  metrics["contact_time_analytic"] = eq.contact_time();
  metrics["contact_time_relative_error"] = std::abs(r.duration - eq.contact_time()) / eq.contact_time();
  metrics["max_overlap_analytic"] = delta_max;
  metrics["time_of_max_analytic"] = eq.time_of_max();
  auto& cols = series.columns;
  cols.push_back("overlap_0_1_eq31");
  double dev = 0.0, t_peak = nan, peak = 0.0;
  const std::size_t ov_col = std::find(cols.begin(), cols.end(), "overlap_0_1") - cols.begin();
  for (auto& row : series.rows) {
    const double tau = row[0] - r.first_time;
    const double an = (tau > 0 && tau < eq.contact_time()) ? eq.overlap(tau) : 0.0;
    row.push_back(an);
    dev = std::max(dev, std::abs(row[ov_col] - an));
    if (row[ov_col] > peak) {
      peak = row[ov_col];
      t_peak = tau;
    }
  }
  metrics["overlap_max_deviation_over_delta_max"] = dev / delta_max;
  metrics["time_of_max_overlap"] = t_peak;
}

// Analysis "head_on": velocities, restitution and energy after the collision of two disks, the
// contact time and overlap against Eq. 31, and the overlap history beside the analytical one
// (a column added to the series).
void add_head_on_metrics(const CaseSpec& c, const dem::System& sys, const std::vector<dem::ContactRecord>& log,
                         double ke0, TimeSeries& series, json& metrics) {
  const auto& P = sys.particles();
  if (P.size() != 2)
    throw InputError("run.analysis", "\"head_on\" needs exactly two particles, the case has " + std::to_string(P.size()));
  const dem::ContactParameters& cp = sys.model().parameters();
  const dem::ContactRecord* r = nullptr;
  for (const auto& rec : log)
    if (rec.body_a == 0 && rec.body_b == 1) r = &rec;
  const double ke1 = dem::kinetic_energy(P);
  const double v1 = c.particles[0].velocity.x(), v2 = c.particles[1].velocity.x();
  const double v1a = P.u[0], v2a = P.u[1];
  const double e_calib = cp.restitution;
  const analytic::HeadOnImpact law{P.mass[0], P.mass[1], v1, v2, e_calib};
  metrics["velocity_1_after"] = v1a;
  metrics["velocity_2_after"] = v2a;
  // (V'_2 − V'_1)/(V_1 − V_2): the paper's restitution column (Tables 1–2).
  metrics["restitution"] = (v2a - v1a) / (v1 - v2);
  metrics["energy_loss"] = ke0 > 0 ? (ke0 - ke1) / ke0 : nan;
  metrics["energy_error"] = ke0 > 0 ? std::abs(ke1 - ke0) / ke0 : nan;
  metrics["restitution_error"] = std::abs((v2a - v1a) / (v1 - v2) - e_calib);
  metrics["velocity_2_after_relative_error"] = std::abs(v2a - law.u2_after()) / std::abs(law.u2_after());
  metrics["energy_loss_error"] = std::abs((ke0 - ke1) / ke0 - law.relative_energy_loss());
  metrics["collision_complete"] = r && !r->ongoing && r->count == 1;
  if (r) add_head_on_overlap(sys, *r, series, metrics);
}

json pair_summary(const dem::System& sys, int a, int b) {
  const auto k = sys.coefficients(a, b);
  return {{"k_n", k.k_n}, {"gamma_n", k.gamma_n}, {"k_t", k.k_t}, {"m_eff", k.m_eff},
          {"contact_duration", sys.contact_duration(a, b)}, {"max_overlap_target", sys.max_overlap_target(a, b)}};
}

json dem_summary(const CaseSpec& c, const dem::System& sys, double dt, long steps) {
  const dem::ContactModel& model = sys.model();
  const dem::ContactParameters& cp = model.parameters();
  const double tc = sys.shortest_contact_duration();
  json d = {{"dt", dt},
            {"steps", steps},
            {"steps_per_contact", tc / dt},
            {"contact_duration", tc},
            {"impact_velocity", cp.impact_velocity},
            {"impact_velocity_estimated", !c.contact.impact_velocity.has_value()},
            {"damping_ratio", model.damping_ratio()},
            {"warnings", model.warnings()}};
  if (tc / dt < 10.0)  // METHOD.md §4: the paper asks 10-50 steps per contact at least
    d["warnings"].push_back("run.dt = " + format_number(dt) + " resolves the shortest contact (T_c = " + format_number(tc) + ") with " +
                            format_number(tc / dt) + " steps, fewer than the 10 the paper asks");
  if (sys.particles().size() >= 2) d["pair_0_1"] = pair_summary(sys, 0, 1);
  d["pair_0_wall"] = pair_summary(sys, 0, bottom_wall);
  return d;
}

json dry_particles(const dem::System& sys, const std::vector<double>& max_speed) {
  const auto& P = sys.particles();
  json particles = json::array();
  for (int i = 0; i < P.size(); ++i)
    particles.push_back({{"final_position", {P.x[i], P.y[i]}},
                         {"final_velocity", {P.u[i], P.v[i]}},
                         {"final_angular_velocity", P.omega[i]},
                         {"max_speed", max_speed[i]},
                         {"max_reynolds", nullptr},         // no fluid
                         {"terminal_velocity", nullptr}});  // no settling in a dry case
  return particles;
}

json dry_contacts(const std::vector<dem::ContactRecord>& log) {
  json contacts = json::array();
  for (const auto& r : log)
    contacts.push_back({{"bodies", {body_json(r.body_a), body_json(r.body_b)}},
                        {"first_time", number_or_null(r.first_time)},
                        {"last_time", number_or_null(r.last_time)},
                        {"duration", r.duration},
                        {"count", r.count},
                        {"max_overlap", r.max_overlap},
                        {"max_overlap_over_radius", r.max_overlap_over_radius},
                        {"normal_velocity_before", number_or_null(r.normal_velocity_before)},
                        {"normal_velocity_after", number_or_null(r.normal_velocity_after)},
                        {"restitution", number_or_null(r.restitution)},
                        {"ongoing", r.ongoing}});
  return contacts;
}

// The DEM step (run.dt or from the shortest contact) and the step count to run.end_time.
std::pair<double, long> dem_steps(const CaseSpec& c, const dem::System& sys) {
  const double dt = c.run.dt ? *c.run.dt : sys.time_step(c.run.steps_per_contact);
  const double steps_d = std::ceil(c.run.end_time / dt * (1.0 - 1e-12));
  if (steps_d > 2e9)
    throw InputError("run.end_time", "needs " + format_number(steps_d) + " DEM steps of " + format_number(dt) + ", allowed at most 2e9");
  return {dt, std::max(1L, static_cast<long>(steps_d))};
}

}  // namespace

RunOutput run_dry(const CaseSpec& c, Progress& progress) {
  if (c.particles.empty()) throw InputError("particles", "a dry case needs at least one particle");
  require_analyses(c, {"head_on", "rolling", "oblique"}, "a dry case");
  require_one_of(c, {"head_on", "rolling", "oblique"});
  dem::ContactModel model = make_model(c);
  dem::System sys(model, make_box(c));
  add_particles(c, model, sys);
  const auto& P = sys.particles();
  const auto [dt, steps] = dem_steps(c, sys);
  const long output_every =
      c.run.output_interval > 0 ? std::max(1L, static_cast<long>(std::llround(c.run.output_interval / dt))) : 1;

  DryRows rows(sys);
  std::vector<double> max_speed(P.size(), 0.0);
  const double ke0 = dem::kinetic_energy(P);
  rows.record();
  std::optional<RollingProbe> rolling;
  if (c.has_analysis("rolling")) rolling.emplace(c, sys);
  ObliqueProbe oblique(sys);
  DemSimulation sim(c, sys, dt);
  EachStep speeds([&](long) {
    for (int i = 0; i < P.size(); ++i) max_speed[i] = std::max(max_speed[i], std::hypot(P.u[i], P.v[i]));
  });
  Every series(output_every, [&](long) { rows.record(); });
  ProgressObserver shown(progress, sim);
  std::vector<Observer*> observers{&speeds};
  if (rolling) observers.push_back(&*rolling);
  if (c.has_analysis("oblique")) observers.push_back(&oblique);
  observers.insert(observers.end(), {&series, &shown});
  run_time_loop(sim, 1, steps, observers);

  RunOutput out;
  out.series = rows.finish();
  json& sum = out.summary;
  sum["lattice"] = {{"dt", dt}, {"steps", steps}};
  sum["dem"] = dem_summary(c, sys, dt, steps);
  sum["particles"] = dry_particles(sys, max_speed);
  const auto log = sys.contact_log();
  sum["contacts"] = dry_contacts(log);
  json metrics = json::object();
  metrics["end_time"] = sys.time();
  const double ke1 = dem::kinetic_energy(P);
  metrics["kinetic_energy_before"] = ke0;
  metrics["kinetic_energy_after"] = ke1;
  if (ke0 > 0) metrics["relative_energy_change"] = (ke1 - ke0) / ke0;
  if (c.has_analysis("head_on")) add_head_on_metrics(c, sys, log, ke0, out.series, metrics);
  if (rolling) rolling->add_metrics(metrics);
  if (c.has_analysis("oblique")) oblique.add_metrics(log, metrics);
  sum["metrics"] = metrics;
  return out;
}

// ----- analytical references of the dry benchmarks ---------------------------------------------

namespace {

double num_at(const json& c, const std::string& path, double fallback = nan) {
  const json* v = find_path(c, path);
  return v && v->is_number() ? v->get<double>() : fallback;
}

// The calibrated normal contact of the pair (0, 1), or of particle 0 and a wall if there is one
// particle, with the case's δ_max/R, e_n and U_0 ("auto" resolved as the run resolves it).
analytic::SpringDashpot case_contact(const json& doc, double* r_eq_out = nullptr) {
  const CaseSpec c = parse_case(doc);
  const double r0 = c.particles.at(0).diameter / 2;
  const double r_eq = c.particles.size() >= 2 ? std::min(r0, c.particles[1].diameter / 2) : r0;
  const double u0 = c.contact.impact_velocity ? *c.contact.impact_velocity : estimate_impact_velocity(c);
  if (r_eq_out) *r_eq_out = r_eq;
  return analytic::SpringDashpot::calibrated(c.contact.delta_max_over_radius * r_eq, c.contact.restitution, u0);
}

double case_mass(const json& doc, int i) {
  const std::string p = "particles." + std::to_string(i);
  const double m = num_at(doc, p + ".mass");
  if (!std::isnan(m)) return m;
  const double r = num_at(doc, p + ".diameter") / 2;
  return num_at(doc, p + ".density") * std::numbers::pi * r * r;
}

analytic::HeadOnImpact head_on(const json& doc) {
  return {case_mass(doc, 0), case_mass(doc, 1), num_at(doc, "particles.0.velocity.0"),
          num_at(doc, "particles.1.velocity.0"), num_at(doc, "contact.restitution", 1.0)};
}

// Particle 0 against the bottom wall: u_n = −v, u_t = u (n = (0, −1), t = (1, 0)).
analytic::ObliqueImpact oblique(const json& doc) {
  analytic::ObliqueImpact im;
  im.u_n = -num_at(doc, "particles.0.velocity.1");
  im.u_t = num_at(doc, "particles.0.velocity.0");
  im.omega = num_at(doc, "particles.0.angular_velocity", 0.0);
  im.radius = num_at(doc, "particles.0.diameter") / 2;
  im.inertia_ratio = 0.5;
  im.e = num_at(doc, "contact.restitution", 1.0);
  im.mu = num_at(doc, "contact.friction", 0.0);
  return im;
}

analytic::StickingImpact sticking(const json& doc) {
  analytic::StickingImpact st;
  st.impact = oblique(doc);
  analytic::SpringDashpot c = case_contact(doc);
  st.omega0 = c.omega0;
  st.gamma_n = c.gamma;
  st.stiffness_ratio = num_at(doc, "contact.tangential_stiffness_ratio", 1.0);
  st.gamma_t = num_at(doc, "contact.tangential_damping", 0.0);
  return st;
}

analytic::SlidingToRolling rolling_disk(const json& doc) {
  analytic::SlidingToRolling s;
  s.u0 = num_at(doc, "particles.0.velocity.0");
  s.omega0 = num_at(doc, "particles.0.angular_velocity", 0.0);
  s.radius = num_at(doc, "particles.0.diameter") / 2;
  s.mu = num_at(doc, "contact.friction", 0.0);
  s.g = std::hypot(num_at(doc, "gravity.0", 0.0), num_at(doc, "gravity.1", 0.0));
  s.inertia_ratio = 0.5;
  return s;
}

}  // namespace

void register_collision_references(std::map<std::string, std::pair<AnalyticFunction, std::string>>& reg) {
  const std::string impact = "rigid-body impact law, paper Eqs. 41-43";
  reg["head_on_restitution"] = {[](const json& d) { return num_at(d, "contact.restitution", 1.0); },
                                "e_n of the case, " + impact};
  reg["head_on_velocity_1_after"] = {[](const json& d) { return head_on(d).u1_after(); }, "V'_1x, " + impact};
  reg["head_on_velocity_2_after"] = {[](const json& d) { return head_on(d).u2_after(); }, "V'_2x, " + impact};
  reg["head_on_energy_loss"] = {[](const json& d) { return head_on(d).relative_energy_loss(); },
                                "(1 - e_n^2)/2, " + impact};
  reg["calibrated_contact_time"] = {[](const json& d) { return case_contact(d).contact_time(); },
                                    "T_c = pi/omega_d, Eq. 32 with the calibration of paper 2.4"};
  reg["calibrated_time_of_max"] = {[](const json& d) { return case_contact(d).time_of_max(); },
                                   "T_max, Eq. 33 with the calibration of paper 2.4"};
  reg["calibrated_max_overlap_over_radius"] = {
      [](const json& d) {
        double r_eq = 1.0;
        analytic::SpringDashpot c = case_contact(d, &r_eq);
        c.u0 = std::abs(num_at(d, "particles.0.velocity.0") - num_at(d, "particles.1.velocity.0", 0.0));
        return c.max_overlap() / r_eq;
      },
      "delta_max/R of Eq. 34 at the approach speed (the calibration target when U_0 = V_1x)"};
  reg["rolling_time"] = {[](const json& d) { return rolling_disk(d).rolling_time(); },
                         "t = |u_0 + omega_0 R|/(3 mu g): rigid disk sliding on a wall, Coulomb friction"};
  reg["rolling_velocity"] = {[](const json& d) { return rolling_disk(d).rolling_velocity(); },
                             "u(t_roll) = u_0 - sgn(s_0) mu g t_roll (2 u_0/3 without spin): rigid disk, Coulomb friction"};
  reg["rolling_angular_velocity"] = {[](const json& d) { return rolling_disk(d).rolling_angular_velocity(); },
                                     "omega(t_roll) = -u(t_roll)/R: rigid disk, Coulomb friction"};
  reg["oblique_normal_velocity_after"] = {[](const json& d) { return oblique(d).normal_velocity_after(); },
                                          "-e_n u_n, impact law"};
  reg["oblique_sliding_tangential_velocity_after"] = {
      [](const json& d) { return oblique(d).sliding_tangential_velocity_after(); },
      "u_t - mu (1 + e_n) u_n, gross-sliding impulse (Stronge 2000 ch. 5)"};
  reg["oblique_sliding_angular_velocity_after"] = {
      [](const json& d) { return oblique(d).sliding_angular_velocity_after(); },
      "omega - 2 mu (1 + e_n) u_n / R, gross-sliding impulse (Stronge 2000 ch. 5)"};
  reg["oblique_sticking_tangential_velocity_after"] = {
      [](const json& d) { return sticking(d).tangential_velocity_after(); },
      "stuck tangential spring-dashpot (METHOD 4, Eqs. 22-25), closed form"};
  reg["oblique_sticking_angular_velocity_after"] = {
      [](const json& d) { return sticking(d).angular_velocity_after(); },
      "stuck tangential spring-dashpot (METHOD 4, Eqs. 22-25), closed form"};
  reg["oblique_sticking_friction_needed"] = {[](const json& d) { return sticking(d).friction_needed(); },
                                             "max k_t|eps|/(k_n delta) of the stuck contact"};
}

}  // namespace ibdem
