// Dry DEM runs: particles and walls without fluid (BENCHMARKS.md A1–A6, and S5 for spheres in a
// box, domain.dimension 3).  The case is in its own units (the paper's dry tests are in "lattice
// units", M = 20, R = 10) and is handed to the DEM unchanged: a dry case has no lattice to
// convert to.  One run for both dimensions, over dem::System or dem::SphereSystem.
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
#include <tuple>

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


// The given mass, or the density times the area (disk, per unit depth) or the volume (sphere).
double particle_mass(const ParticleSpec& p, int dimension) {
  const double r = p.diameter / 2;
  if (p.mass) return *p.mass;
  return dimension == 3 ? *p.density * 4.0 / 3.0 * std::numbers::pi * r * r * r : *p.density * std::numbers::pi * r * r;
}

// |U_i − U_j| of the case's initial velocities (z components in a box).
double closing_speed(const ParticleSpec& p, const ParticleSpec& q) {
  const Vec2 d = p.velocity - q.velocity;
  if (!p.velocity_has_z && !q.velocity_has_z) return d.norm();
  const double dz = p.velocity_z - q.velocity_z;
  return std::sqrt(d.squaredNorm() + dz * dz);
}

double initial_speed_squared(const ParticleSpec& p) {
  return p.velocity.squaredNorm() + (p.velocity_has_z ? p.velocity_z * p.velocity_z : 0.0);
}

// |g| of the case (its z component in a box).
double gravity_magnitude(const CaseSpec& c) {
  return c.domain.dimension == 3 ? std::sqrt(c.gravity.squaredNorm() + c.gravity_z * c.gravity_z) : c.gravity.norm();
}

// Distance particle p can fall along gravity before touching a wall (infinite if none).
double fall_height(const CaseSpec& c, const ParticleSpec& p) {
  const double g = gravity_magnitude(c);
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
  if (c.domain.dimension == 3 && !c.domain.periodic_z) {
    const double dz = c.gravity_z / g;
    if (dz < 0) h = std::min(h, (p.position_z - r) / -dz);
    if (dz > 0) h = std::min(h, (c.domain.depth - p.position_z - r) / dz);
  }
  return std::isfinite(h) ? std::max(0.0, h) : 0.0;
}

}  // namespace

// The U_0 that "auto" stands for (see the file comment).  Throws InputError if it cannot be
// estimated.
double estimate_impact_velocity(const CaseSpec& c) {
  double u0 = 0.0;
  const double g = gravity_magnitude(c);
  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    const auto& p = c.particles[i];
    for (std::size_t j = 0; j < i; ++j) u0 = std::max(u0, closing_speed(p, c.particles[j]));
    if (!p.fixed) u0 = std::max(u0, std::sqrt(initial_speed_squared(p) + 2.0 * g * fall_height(c, p)));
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

dem::Box make_box(const CaseSpec& c, dem::Disks) {
  return dem::Box::closed(c.domain.width, c.domain.height, c.domain.periodic_x, c.domain.periodic_y);
}
dem::Box3 make_box(const CaseSpec& c, dem::Spheres) {
  return dem::Box3::closed(c.domain.width, c.domain.height, c.domain.depth, c.domain.periodic_x, c.domain.periodic_y,
                           c.domain.periodic_z);
}

json body_json(int body) {
  return dem::is_wall(body) ? json(dem::body_name(body)) : json(body);
}

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::uint64_t pair_key(int a, int b) {
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b + 4);
}

// The case's particle as the DEM's body: a disk, or a sphere spinning about z.
dem::ParticleSpec body_spec(const ParticleSpec& ps, double r, double m, dem::Disks) {
  dem::ParticleSpec s;
  s.position = ps.position;
  s.velocity = ps.velocity;
  s.angular_velocity = ps.angular_velocity;
  s.radius = r;
  s.mass = m;
  s.prescribed = ps.fixed;
  return s;
}
dem::SphereSpec body_spec(const ParticleSpec& ps, double r, double m, dem::Spheres) {
  dem::SphereSpec s;
  s.position = Vec3(ps.position.x(), ps.position.y(), ps.position_z);
  s.velocity = Vec3(ps.velocity.x(), ps.velocity.y(), ps.velocity_z);
  s.angular_velocity = Vec3(0.0, 0.0, ps.angular_velocity);
  s.radius = r;
  s.mass = m;
  s.prescribed = ps.fixed;
  return s;
}

Vec2 gravity_of(const CaseSpec& c, dem::Disks) { return c.gravity; }
Vec3 gravity_of(const CaseSpec& c, dem::Spheres) { return Vec3(c.gravity.x(), c.gravity.y(), c.gravity_z); }

}  // namespace

namespace {

// The case's bodies in the DEM system, each inside the box and none overlapping another deeper
// than the calibrated maximum of that pair; gravity as an external load.
template <class D>
void add_particles(const CaseSpec& c, const dem::ContactModel& model, dem::BasicSystem<D>& sys) {
  const bool box = D::dim == 3;
  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    const auto& ps = c.particles[i];
    const std::string key = "particles." + std::to_string(i);
    const double r = ps.diameter / 2;
    const double m = particle_mass(ps, D::dim);
    if (!(m > 0.0) || !std::isfinite(m)) throw InputError(key + ".mass", "is " + format_number(m) + ", allowed > 0");
    // The body itself, not only its centre, must lie in the box (up to the tolerated overlap).
    const double tol = model.max_overlap(r);
    const auto outside = [&](double lo_gap, double hi_gap) { return lo_gap < -tol || hi_gap < -tol; };
    if ((!c.domain.periodic_x && outside(ps.position.x() - r, c.domain.width - ps.position.x() - r)) ||
        (!c.domain.periodic_y && outside(ps.position.y() - r, c.domain.height - ps.position.y() - r)) ||
        (box && !c.domain.periodic_z && outside(ps.position_z - r, c.domain.depth - ps.position_z - r)))
      throw InputError(key + ".position", std::string("puts the ") + (box ? "sphere" : "disk") + " outside the domain [0, " +
                                              format_number(c.domain.width) + "] x [0, " + format_number(c.domain.height) + "]" +
                                              (box ? " x [0, " + format_number(c.domain.depth) + "]" : std::string()) +
                                              " by more than delta_max = " + format_number(tol));
    sys.add_particle(body_spec(ps, r, m, D{}));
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
  const typename D::Vec g = gravity_of(c, D{});
  for (int i = 0; i < P.size(); ++i) sys.set_external_load(i, P.mass[i] * g, dem::zero_value<typename D::Spin>());
}

// Every component of a body's state is finite.
template <class D>
bool finite_state(const typename D::Particles& P, int i) {
  for (const auto* a : D::position(P))
    if (!std::isfinite((*a)[i])) return false;
  for (const auto* a : D::velocity(P))
    if (!std::isfinite((*a)[i])) return false;
  for (const auto* a : D::spin(P))
    if (!std::isfinite((*a)[i])) return false;
  return true;
}

template <class D>
class DemSimulation : public Simulation {
 public:
  DemSimulation(const CaseSpec& c, dem::BasicSystem<D>& sys, double dt) : c_(c), sys_(sys), dt_(dt) {}
  void advance(long step) override {
    sys_.step(dt_);
    check(step);
  }
  double time(long) const override { return sys_.time(); }

 private:
  void check(long step) const {
    const auto& P = sys_.particles();
    const auto x = D::position(P);
    for (int i = 0; i < P.size(); ++i) {
      if (!finite_state<D>(P, i))
        throw Divergence(step, sys_.time(), "particle " + std::to_string(i) + " has a non-finite state");
      const double r = P.radius[i];
      for (int k = 0; k < D::dim; ++k)
        if (!D::periodic(sys_.box(), k) && ((*x[k])[i] < -r || (*x[k])[i] > D::length(sys_.box(), k) + r))
          throw Divergence(step, sys_.time(),
                           "particle " + std::to_string(i) + " left the domain; likely cause: the impact is much faster "
                           "than contact.impact_velocity, so the contacts are too soft or under-resolved");
    }
  }
  const CaseSpec& c_;
  dem::BasicSystem<D>& sys_;
  double dt_;
};

// The series' particle columns and their values (the disks' fx, fy columns are kept as zeros).
std::vector<const char*> particle_columns(dem::Disks) { return {"x_", "y_", "u_", "v_", "omega_", "fx_", "fy_"}; }
std::vector<const char*> particle_columns(dem::Spheres) {
  return {"x_", "y_", "z_", "u_", "v_", "w_", "omega_x_", "omega_y_", "omega_z_"};
}
void append_state(const dem::Particles& P, int i, std::vector<double>& row) {
  row.insert(row.end(), {P.x[i], P.y[i], P.u[i], P.v[i], P.omega[i], 0.0, 0.0});
}
void append_state(const dem::Particles3& P, int i, std::vector<double>& row) {
  row.insert(row.end(), {P.x[i], P.y[i], P.z[i], P.u[i], P.v[i], P.w[i], P.omega_x[i], P.omega_y[i], P.omega_z[i]});
}
double speed(const dem::Particles& P, int i) { return std::hypot(P.u[i], P.v[i]); }
double speed(const dem::Particles3& P, int i) { return P.velocity(i).norm(); }

// Rows: t and the particle columns while running; the overlap columns, once it is known which
// pairs touched, at the end (every particle pair of small systems and every pair that touched).
template <class D>
class DryRows {
 public:
  explicit DryRows(const dem::BasicSystem<D>& sys) : sys_(sys) {}
  void record() {
    const auto& P = sys_.particles();
    std::vector<double> row{sys_.time()};
    for (int i = 0; i < P.size(); ++i) append_state(P, i, row);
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
      for (const char* q : particle_columns(D{})) ts.columns.push_back(q + std::to_string(i));
    const std::vector<std::uint64_t> keys(touched_.begin(), touched_.end());
    for (auto k : keys) {
      const int a = static_cast<int>(k >> 32), b = static_cast<int>(static_cast<std::uint32_t>(k & 0xffffffffu)) - 4;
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
  const dem::BasicSystem<D>& sys_;
  std::vector<std::vector<double>> rows_;
  std::vector<std::map<std::uint64_t, double>> overlaps_;
  std::set<std::uint64_t> touched_;
};

// The frame in which the dry analyses measure a body against a wall: the wall normal n (from the
// body into the wall), the tangent t and the spin axis n × t.  In the plane t = e_z × n and the
// spin is about e_z.  In a box t is the direction of the initial velocity's part along the wall
// (e_z × n, or e_x, if it has none), so that an impact or a slide off the axes is measured along
// its own direction.
struct WallFrame2 {
  Vec2 n, t;
  double normal(const dem::Particles& P, int i) const { return Vec2(P.u[i], P.v[i]).dot(n); }
  double tangential(const dem::Particles& P, int i) const { return Vec2(P.u[i], P.v[i]).dot(t); }
  double spin(const dem::Particles& P, int i) const { return P.omega[i]; }
};
struct WallFrame3 {
  Vec3 n, t, axis;
  double normal(const dem::Particles3& P, int i) const { return P.velocity(i).dot(n); }
  double tangential(const dem::Particles3& P, int i) const { return P.velocity(i).dot(t); }
  double spin(const dem::Particles3& P, int i) const { return P.angular_velocity(i).dot(axis); }
};

WallFrame2 wall_frame(int wall, const dem::Particles&, int) {
  const Vec2 n = dem::wall_normal<dem::Disks>(dem::wall_of(wall));
  return {n, Vec2(-n.y(), n.x())};
}
WallFrame3 wall_frame(int wall, const dem::Particles3& P, int i) {
  const Vec3 n = dem::wall_normal<dem::Spheres>(dem::wall_of(wall));
  Vec3 t = P.velocity(i) - P.velocity(i).dot(n) * n;
  if (!(t.norm() > 0.0)) t = Vec3::UnitZ().cross(n);
  if (!(t.norm() > 0.0)) t = Vec3::UnitX();
  t.normalize();
  return {n, t, n.cross(t)};
}
template <class D>
using WallFrame = std::conditional_t<D::dim == 2, WallFrame2, WallFrame3>;

const int bottom_wall = dem::wall_body(dem::Wall::bottom);

// Analysis "rolling": the first zero of the contact-point slip of particle 0 on the bottom
// wall, and the mean velocities over the last fifth of the run.
template <class D>
class RollingProbe : public Observer {
 public:
  RollingProbe(const CaseSpec& c, const dem::BasicSystem<D>& sys)
      : c_(c), sys_(sys), frame_(wall_frame(bottom_wall, sys.particles(), 0)) {
    probe();
  }
  void after_step(long, long) override { probe(); }
  void add_metrics(json& metrics) const;

 private:
  void probe();
  double slip() const {
    const auto& P = sys_.particles();
    return frame_.tangential(P, 0) + frame_.spin(P, 0) * (P.radius[0] - 0.5 * sys_.overlap(0, bottom_wall));
  }
  const CaseSpec& c_;
  const dem::BasicSystem<D>& sys_;
  WallFrame<D> frame_;
  double slip_prev = nan, t_prev = 0.0, u_prev = 0.0, w_prev = 0.0;
  double t_roll = nan, u_roll = nan, w_roll = nan;
  double u_sum = 0.0, w_sum = 0.0;
  long n_sum = 0;
};

template <class D>
void RollingProbe<D>::probe() {
  const auto& P = sys_.particles();
  const double s = slip(), u = frame_.tangential(P, 0), w = frame_.spin(P, 0);
  if (std::isnan(t_roll) && !std::isnan(slip_prev) && slip_prev != 0.0 && s * slip_prev <= 0.0) {
    // First zero of the contact-point slip (either sign), linearly interpolated within the step.
    const double f = slip_prev / (slip_prev - s);
    t_roll = t_prev + f * (sys_.time() - t_prev);
    u_roll = u_prev + f * (u - u_prev);
    w_roll = w_prev + f * (w - w_prev);
  }
  // Mean over the last fifth of the run: the stuck tangential spring (γ_t = 0) keeps oscillating
  // about the rolling state with amplitude μ g/ω_t, which the rigid-body solution does not have.
  if (sys_.time() >= 0.8 * c_.run.end_time && !std::isnan(t_roll)) {
    u_sum += u;
    w_sum += w;
    ++n_sum;
  }
  slip_prev = s;
  t_prev = sys_.time();
  u_prev = u;
  w_prev = w;
}

template <class D>
void RollingProbe<D>::add_metrics(json& metrics) const {
  const auto& P = sys_.particles();
  metrics["rolling_time"] = t_roll;
  metrics["velocity_at_rolling"] = u_roll;
  metrics["angular_velocity_at_rolling"] = w_roll;
  metrics["velocity_after"] = frame_.tangential(P, 0);
  metrics["angular_velocity_after"] = frame_.spin(P, 0);
  metrics["mean_velocity_after"] = n_sum ? u_sum / n_sum : nan;
  metrics["mean_angular_velocity_after"] = n_sum ? w_sum / n_sum : nan;
  metrics["slip_after"] = slip();
}

// Analysis "oblique": how many of the steps in contact with a wall ended sliding (Eq. 26), and
// the velocities after the first wall contact in its (n, t) frame (t from the initial velocity).
template <class D>
class ObliqueProbe : public Observer {
 public:
  explicit ObliqueProbe(const dem::BasicSystem<D>& sys) : sys_(sys), initial_(sys.particles()) {}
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
    const WallFrame<D> f = wall_frame(r->body_b, initial_, 0);
    metrics["wall"] = dem::body_name(r->body_b);
    metrics["normal_velocity_after"] = f.normal(P, 0);  // negative: leaving the wall
    metrics["tangential_velocity_after"] = f.tangential(P, 0);
    metrics["angular_velocity_after"] = f.spin(P, 0);
    metrics["restitution"] = number_or_null(r->restitution);
    metrics["contact_time"] = r->duration;
    metrics["collision_complete"] = !r->ongoing && r->count == 1;
    metrics["sliding_fraction"] = contact_steps_ ? static_cast<double>(sliding_steps_) / contact_steps_ : nan;
  }

 private:
  const dem::BasicSystem<D>& sys_;
  typename D::Particles initial_;
  long contact_steps_ = 0, sliding_steps_ = 0;
};

// Eq. 31 with the calibration of the case (computed independently of solver/dem) and the
// measured approach speed, started at the interpolated first touch; the analytical overlap as
// the series column overlap_0_1_eq31.
template <class S>
void add_head_on_overlap(const S& sys, const dem::ContactRecord& r, TimeSeries& series, json& metrics) {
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
template <class S>
void add_head_on_metrics(const CaseSpec& c, const S& sys, const std::vector<dem::ContactRecord>& log,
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

template <class S>
json pair_summary(const S& sys, int a, int b) {
  const auto k = sys.coefficients(a, b);
  return {{"k_n", k.k_n}, {"gamma_n", k.gamma_n}, {"k_t", k.k_t}, {"m_eff", k.m_eff},
          {"contact_duration", sys.contact_duration(a, b)}, {"max_overlap_target", sys.max_overlap_target(a, b)}};
}

template <class S>
json dem_summary(const CaseSpec& c, const S& sys, double dt, long steps) {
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

// The final state: in a box the 3-vectors, the angular velocity as [x, y, z].
json final_state(const dem::Particles& P, int i) {
  return {{"final_position", {P.x[i], P.y[i]}}, {"final_velocity", {P.u[i], P.v[i]}}, {"final_angular_velocity", P.omega[i]}};
}
json final_state(const dem::Particles3& P, int i) {
  return {{"final_position", {P.x[i], P.y[i], P.z[i]}},
          {"final_velocity", {P.u[i], P.v[i], P.w[i]}},
          {"final_angular_velocity", {P.omega_x[i], P.omega_y[i], P.omega_z[i]}}};
}

template <class S>
json dry_particles(const S& sys, const std::vector<double>& max_speed) {
  const auto& P = sys.particles();
  json particles = json::array();
  for (int i = 0; i < P.size(); ++i) {
    json pj = final_state(P, i);
    pj["max_speed"] = max_speed[i];
    pj["max_reynolds"] = nullptr;       // no fluid
    pj["terminal_velocity"] = nullptr;  // no settling in a dry case
    particles.push_back(std::move(pj));
  }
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
template <class S>
std::pair<double, long> dem_steps(const CaseSpec& c, const S& sys) {
  const double dt = c.run.dt ? *c.run.dt : sys.time_step(c.run.steps_per_contact);
  const double steps_d = std::ceil(c.run.end_time / dt * (1.0 - 1e-12));
  if (steps_d > 2e9)
    throw InputError("run.end_time", "needs " + format_number(steps_d) + " DEM steps of " + format_number(dt) + ", allowed at most 2e9");
  return {dt, std::max(1L, static_cast<long>(steps_d))};
}

template <class D>
RunOutput run_dry_bodies(const CaseSpec& c, Progress& progress) {
  dem::ContactModel model = make_model(c);
  dem::BasicSystem<D> sys(model, make_box(c, D{}));
  add_particles(c, model, sys);
  const auto& P = sys.particles();
  const auto [dt, steps] = dem_steps(c, sys);
  const long output_every =
      c.run.output_interval > 0 ? std::max(1L, static_cast<long>(std::llround(c.run.output_interval / dt))) : 1;

  DryRows<D> rows(sys);
  std::vector<double> max_speed(P.size(), 0.0);
  const double ke0 = dem::kinetic_energy(P);
  rows.record();
  std::optional<RollingProbe<D>> rolling;
  if (c.has_analysis("rolling")) rolling.emplace(c, sys);
  ObliqueProbe<D> oblique(sys);
  DemSimulation<D> sim(c, sys, dt);
  EachStep speeds([&](long) {
    for (int i = 0; i < P.size(); ++i) max_speed[i] = std::max(max_speed[i], speed(P, i));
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

}  // namespace

RunOutput run_dry(const CaseSpec& c, Progress& progress) {
  if (c.particles.empty()) throw InputError("particles", "a dry case needs at least one particle");
  require_analyses(c, {"head_on", "rolling", "oblique"}, "a dry case");
  require_one_of(c, {"head_on", "rolling", "oblique"});
  return c.domain.dimension == 3 ? run_dry_bodies<dem::Spheres>(c, progress) : run_dry_bodies<dem::Disks>(c, progress);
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

// A dry box (domain.dimension 3): spheres, I = 2 m R²/5; else disks, I = m R²/2.
bool in_box(const json& doc) { return num_at(doc, "domain.dimension", 2.0) == 3.0; }
double inertia_ratio(const json& doc) { return in_box(doc) ? 0.4 : 0.5; }

double case_mass(const json& doc, int i) {
  const std::string p = "particles." + std::to_string(i);
  const double m = num_at(doc, p + ".mass");
  if (!std::isnan(m)) return m;
  const double r = num_at(doc, p + ".diameter") / 2;
  const double rho = num_at(doc, p + ".density");
  return in_box(doc) ? rho * 4.0 / 3.0 * std::numbers::pi * r * r * r : rho * std::numbers::pi * r * r;
}

// Particle 0's speed along the bottom wall and its spin about the axis n × t (n = −e_y), with t
// along that velocity in a box (the dry run's wall frame); in the plane u_x and ω.
std::pair<double, double> along_bottom_wall(const json& doc) {
  const double ux = num_at(doc, "particles.0.velocity.0"), omega = num_at(doc, "particles.0.angular_velocity", 0.0);
  if (!in_box(doc)) return {ux, omega};
  const double uz = num_at(doc, "particles.0.velocity.2", 0.0), u = std::hypot(ux, uz);
  const double t_x = u > 0.0 ? ux / u : 1.0;  // (n × t)·e_z = t_x
  return {u, omega * t_x};
}

analytic::HeadOnImpact head_on(const json& doc) {
  return {case_mass(doc, 0), case_mass(doc, 1), num_at(doc, "particles.0.velocity.0"),
          num_at(doc, "particles.1.velocity.0"), num_at(doc, "contact.restitution", 1.0)};
}

// Particle 0 against the bottom wall: u_n = −v, u_t = u (n = (0, −1), t = (1, 0); in a box t
// along the velocity's part in the x-z plane).
analytic::ObliqueImpact oblique(const json& doc) {
  analytic::ObliqueImpact im;
  im.u_n = -num_at(doc, "particles.0.velocity.1");
  std::tie(im.u_t, im.omega) = along_bottom_wall(doc);
  im.radius = num_at(doc, "particles.0.diameter") / 2;
  im.inertia_ratio = inertia_ratio(doc);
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
  std::tie(s.u0, s.omega0) = along_bottom_wall(doc);
  s.radius = num_at(doc, "particles.0.diameter") / 2;
  s.mu = num_at(doc, "contact.friction", 0.0);
  s.g = in_box(doc) ? std::hypot(num_at(doc, "gravity.0", 0.0), num_at(doc, "gravity.1", 0.0), num_at(doc, "gravity.2", 0.0))
                    : std::hypot(num_at(doc, "gravity.0", 0.0), num_at(doc, "gravity.1", 0.0));
  s.inertia_ratio = inertia_ratio(doc);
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
                         "t = |u_0 + omega_0 R|/((1 + m R^2/I) mu g), 3 mu g for a disk, 7 mu g/2 for a sphere: rigid body sliding on a wall, Coulomb friction"};
  reg["rolling_velocity"] = {[](const json& d) { return rolling_disk(d).rolling_velocity(); },
                             "u(t_roll) = u_0 - sgn(s_0) mu g t_roll (without spin 2 u_0/3 for a disk, 5 u_0/7 for a sphere): rigid body, Coulomb friction"};
  reg["rolling_angular_velocity"] = {[](const json& d) { return rolling_disk(d).rolling_angular_velocity(); },
                                     "omega(t_roll) = -u(t_roll)/R: rigid body, Coulomb friction"};
  reg["oblique_normal_velocity_after"] = {[](const json& d) { return oblique(d).normal_velocity_after(); },
                                          "-e_n u_n, impact law"};
  reg["oblique_sliding_tangential_velocity_after"] = {
      [](const json& d) { return oblique(d).sliding_tangential_velocity_after(); },
      "u_t - mu (1 + e_n) u_n, gross-sliding impulse (Stronge 2000 ch. 5)"};
  reg["oblique_sliding_angular_velocity_after"] = {
      [](const json& d) { return oblique(d).sliding_angular_velocity_after(); },
      "omega - mu (1 + e_n) u_n / (j R), j = I/(m R^2) (1/2 disk, 2/5 sphere), gross-sliding impulse (Stronge 2000 ch. 5)"};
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
