// A sphere settling under gravity through a box (BENCHMARKS.md S6, the first moving sphere).
//
// Periodic along every axis (a cube): a settling simple cubic array.  The fluid carries a uniform
// upward force density that balances the sphere's buoyant weight, (m - rho_f V) g / L^3, the mean
// pressure gradient of the array, so that the box's momentum stays bounded.  In the sphere's frame
// the fluid flows through the array with the superficial velocity U_rel = Q - U_p (Q the mean
// velocity through a plane across gravity half a cell from the sphere), and the steady drag
// (m - rho_f V) g against 6 pi mu a U_rel is the array's K(c) (Hasimoto 1959; Sangani & Acrivos
// 1982; Zick & Homsy 1982).
//
// With walls (halfway bounce-back on the lattice, the box's walls in the DEM at the faces of the
// outer nodes): the sphere settles through fluid at rest, lands on the wall below it and comes to
// rest there on the contact law; no force on the fluid.
//
// Several spheres (S7): in a box with walls, their drafting, kissing and tumbling (with the
// analysis "dkt", verification/run/two_disk_metrics.hpp); in a periodic cube, the array of the
// group, a pair in line against Stimson & Jeffery (1926).  All markers force the fluid in one pass
// on one patch about every sphere, and the DEM carries the spheres' contacts with each other.
//
// Each step follows METHOD.md §5: moments on a patch about the
// spheres (their insides included), direct forcing, the hydrodynamic load -sum F ds plus the rate of
// the fluid momentum inside the sphere (§3, solid fractions of solver/ib/solid_fraction.hpp), the
// sphere advanced by the DEM for spheres (dem::SphereSystem, I = 2 m R^2 / 5, velocity Verlet
// with the load held over the fluid step, sub-cycled when a contact can start within it, METHOD.md
// §4) and the markers moved; then the lattice step with the force density handed to it (the loop's,
// run_lattice_loop: the body's part runs before it, and the lattice steps once per fluid step).
// The DEM's update needs only the load, so it may come before the lattice's step.  The disks'
// coupling with vectors of three.  Lattice units inside; the case's physical units in and out.
//
// The torque's internal-fluid term is the rigid-body value (rho_f / rho_p) I d omega / dt, not
// the lattice's sum alpha rho (x - X_p) x u (it needs rho_p / rho_f above about 1.2, Uhlmann 2005);
// the force keeps the lattice sum, as METHOD.md §3 asks.  Until the lattice stepped once per fluid
// step here (it stepped twice: the fluid saw markers at velocity U that moved U / 2 a step, a drag
// that fell with the sphere's cell Reynolds number U dx / nu, 10 % at 1.9, and an explicit coupling
// unstable below 12 cells per diameter at density ratio 2 and at ten Cate's 1.17), the lattice
// sum of the torque grew 17 % a step at 6-9 cells of radius; that is not measured again.
// Measured on the landing (12 cells per diameter, density ratio 2; the benchmark's notes): kernels
// renormalised at a wall let a resting sphere's lateral velocity grow where truncated ones do not.

#include <array>
#include <chrono>
#include <cmath>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "solver/core/parallel.hpp"
#include "solver/core/units.hpp"
#include "solver/coupling/contact_watch.hpp"
#include "solver/dem/system.hpp"
#include "solver/ib/direct_forcing.hpp"
#include "solver/ib/markers.hpp"
#include "solver/ib/solid_fraction.hpp"
#include "solver/lbm/lattice.hpp"
#include "verification/analytic/brenner.hpp"
#include "verification/analytic/periodic_array.hpp"
#include "verification/analytic/periodic_stokeslet.hpp"
#include "verification/analytic/terminal_velocity.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/fluid_setup.hpp"
#include "verification/run/lattice_loop.hpp"
#include "verification/run/runner.hpp"
#include "verification/run/sphere_patch.hpp"

namespace ibdem {

namespace {

// The axis gravity acts along (the case must have one).
int gravity_axis(const CaseSpec& c) {
  const double g[3] = {c.gravity.x(), c.gravity.y(), c.gravity_z};
  int axis = -1;
  for (int a = 0; a < 3; ++a)
    if (g[a] != 0.0) axis = axis < 0 ? a : 3;
  if (axis < 0 || axis > 2)
    throw InputError("gravity", "\"settling_sphere\" needs gravity along one axis, e.g. [0, 0, -9.81]");
  return axis;
}

// The buoyant weight (m - rho_f V) |g| of particle p (physical; negative if it is lighter than the
// fluid), gravity along `axis`.
double buoyant_weight(const CaseSpec& c, const ParticleSpec& p, int axis) {
  const FluidSpec& f = *c.fluid;
  const double a = p.diameter / 2, ratio = p.density.value_or(f.density) / f.density;
  const double g_phys = std::abs(axis == 0 ? c.gravity.x() : (axis == 1 ? c.gravity.y() : c.gravity_z));
  return (ratio - 1.0) * f.density * (4.0 * std::numbers::pi * a * a * a / 3.0) * g_phys;
}

// The Stokes settling velocity |buoyant weight| / (6 pi mu a) of particle p (physical).
double stokes_velocity(const CaseSpec& c, const ParticleSpec& p, int axis) {
  const double mu = c.fluid->density * c.fluid->kinematic_viscosity;
  return std::abs(buoyant_weight(c, p, axis)) / (6.0 * std::numbers::pi * mu * (p.diameter / 2));
}

void check_settling_case(const CaseSpec& c) {
  const DomainSpec& d = c.domain;
  const bool periodic = d.periodic_x && d.periodic_y && d.periodic_z;
  if (c.particles.empty()) throw InputError("particles", "\"settling_sphere\" needs at least one particle");
  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    const ParticleSpec& p = c.particles[i];
    const std::string key = "particles." + std::to_string(i);
    if (p.fixed || p.prescribed)
      throw InputError(key, "\"settling_sphere\" moves every particle freely: give it no fixed or prescribed motion");
    if (p.density.value_or(c.fluid->density) == c.fluid->density)
      throw InputError(key + ".density", "must differ from the fluid's for the sphere to settle");
  }
  if (periodic && (d.width != d.height || d.width != d.depth))
    throw InputError("domain", "\"settling_sphere\" in a box periodic along all three axes needs a cube (the array's "
                               "cell); or give the box walls");
  if (c.fluid->body_force.norm() != 0.0 || c.fluid->body_force_z != 0.0)
    throw InputError("fluid.body_force", "\"settling_sphere\" sets the fluid's force itself (the balance of the "
                                         "sphere's buoyant weight); give none");
  gravity_axis(c);
}

// The sphere's size in lattice units.
struct Sphere {
  double radius = 0.0, mass = 0.0, inertia = 0.0, volume = 0.0;
};

ib::RigidMotion3 motion_of(const dem::SphereSystem& dem, int i) {
  const dem::Particles3& p = dem.particles();
  return {p.position(i), p.orientation(i), p.velocity(i), p.angular_velocity(i)};
}

// The fluid momentum inside the sphere on the lattice: sum alpha rho u over the cells it covers,
// with u of patch entry e velocity(e).
template <class Velocity>
Vec3 inside_fluid(const Patch& p, const Vec3& centre, double radius, Velocity&& velocity) {
  Vec3 momentum = Vec3::Zero();
  ib::for_each_sphere_cell(p.grid, centre, radius, [&](std::size_t n, double alpha, const Vec3&) {
    const std::uint32_t e = p.slot[n];
    if (e == Patch::none) throw std::logic_error("settling sphere: a covered cell lies outside the patch");
    momentum += alpha * p.rho[e] * velocity(e);
  });
  return momentum;
}
// The unforced velocity u^nof of the patch, and the velocity the forcing leaves, u^nof + f_ib / (2 rho).
Vec3 unforced(const Patch& p, std::uint32_t e) { return Vec3(p.u[0][e], p.u[1][e], p.u[2][e]); }
Vec3 forced(const Patch& p, std::uint32_t e) {
  return Vec3(p.u[0][e] + 0.5 * p.f[0][e] / p.rho[e], p.u[1][e] + 0.5 * p.f[1][e] / p.rho[e],
              p.u[2][e] + 0.5 * p.f[2][e] / p.rho[e]);
}

// Vectors of three in a checkpoint.
void put_vectors(Archive& ar, const std::vector<Vec3>& v) {
  std::vector<double> flat;
  for (const Vec3& x : v) flat.insert(flat.end(), {x.x(), x.y(), x.z()});
  ar.put(flat);
}
std::vector<Vec3> get_vectors(Reader& in, std::size_t n) {
  const std::vector<double> flat = in.get_doubles(3 * n);
  std::vector<Vec3> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = Vec3(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
  return v;
}

// Wall time of the body's part of the steps, and of its parts (the names of the coupled runs of
// disks: patch, moments, forcing with the mask, loads with the fluid inside, hand-over; the DEM).
struct BodyClock {
  enum Part { patch, moments, forcing, loads, hand_over, dem, parts };
  double seconds = 0.0;
  long steps = 0;
  std::array<double, parts> part_seconds{};
  template <class Step>
  void time(Step&& step) {
    const auto t0 = std::chrono::steady_clock::now();
    step();
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++steps;
  }
  template <class Work>
  void time(Part p, Work&& work) {
    const auto t0 = std::chrono::steady_clock::now();
    work();
    part_seconds[p] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
};

// performance.timing of a run with one body: the body's part of a step (IB and DEM) and the
// lattice's (the rest of performance.step_seconds), and what one marker costs in lattice node
// updates, (body / markers) over (lattice / nodes), as the coupled runs of disks report it; the
// IB's parts and the DEM's share of the body's part.
void add_body_timing(json& perf, const BodyClock& clock, std::size_t markers, std::size_t nodes) {
  const double per_step = clock.steps > 0 ? 1.0 / static_cast<double>(clock.steps) : 0.0;
  const double body = clock.seconds * per_step;
  const double lattice = perf.value("step_seconds", 0.0) - body;
  const auto part = [&](BodyClock::Part p) { return clock.part_seconds[p] * per_step; };
  json timing;
  timing["per_step_seconds"] = {{"ib_dem", body}, {"ib", body - part(BodyClock::dem)}, {"dem", part(BodyClock::dem)},
                                {"lattice", lattice}};
  timing["ib_parts_per_step_seconds"] = {{"patch", part(BodyClock::patch)},
                                         {"moments", part(BodyClock::moments)},
                                         {"forcing", part(BodyClock::forcing)},
                                         {"loads", part(BodyClock::loads)},
                                         {"hand_over", part(BodyClock::hand_over)}};
  timing["markers"] = markers;
  timing["node_updates_per_marker"] =
      markers > 0 && lattice > 0.0 ? (body / static_cast<double>(markers)) / (lattice / static_cast<double>(nodes)) : 0.0;
  perf["timing"] = timing;
}

// Spheres moving through the lattice (METHOD.md §5 steps 1-3, 5 and 6 before the lattice's step
// 4; contacts with each other and with the box's walls through the DEM).  All markers force the
// fluid in one pass on one patch about every sphere, as the disks' coupled solver does; markers
// inside another sphere (a pair in contact) are left out (paper §2.5 step 1).
class SettlingSpheres {
 public:
  SettlingSpheres(const Grid& g, const ib::ForcingOptions& o, dem::SphereSystem dem, std::vector<Sphere> s,
                  double retraction, const Vec3& gravity, int steps_per_contact)
      : dem_(std::move(dem)), spheres_(std::move(s)), forcing_(g, o), patch_(g), grid_(g), gravity_(gravity),
        kernel_(o.transfer.kernel), substeps_(dem_.substeps(1.0, steps_per_contact)),
        balls_(spheres_.size()), previous_(spheres_.size(), Vec3::Zero()), previous_omega_(spheres_.size(), Vec3::Zero()),
        fluid_force_(spheres_.size(), Vec3::Zero()) {
    for (std::size_t i = 0; i < spheres_.size(); ++i) {
      balls_[i].shells = {spheres_[i].radius - retraction};
      balls_[i].cover = spheres_[i].radius + 0.5 * std::sqrt(3.0);  // the cells inside_fluid reads
      ib::add_sphere_markers(markers_, static_cast<int>(i), balls_[i].shells[0], 1.0, motion_of(dem_, static_cast<int>(i)));
    }
  }

  // Everything of a fluid step but the lattice's own step, which follows with the force handed to
  // it; timed.
  // The fluid from `blocks` on several processes (verification/run/lattice_loop.hpp).
  void before_lattice_step(lbm::Lattice3& lat, const parallel::BlockLattice<lbm::Lattice3>* blocks) {
    clock_.time([&] { step_body(lat, blocks); });
  }
  const BodyClock& clock() const { return clock_; }
  const dem::SphereSystem& dem() const { return dem_; }
  std::size_t markers() const { return markers_.size(); }
  const ib::ForcingResult& last() const { return last_; }
  int last_substeps() const { return last_substeps_; }
  // The hydrodynamic force on sphere i over the last step (lattice units).
  const Vec3& fluid_force(int i) const { return fluid_force_[i]; }

  // What a checkpoint keeps: the DEM, the fluid momentum inside each sphere and its angular
  // velocity at the last step (the internal-fluid terms' previous values) and the loads; the
  // markers follow the DEM as at the end of a step.
  void save(Archive& ar) const {
    ar.section("ibdem::settling_spheres", 1);
    dem_.save(ar);
    ar.put(first_);
    for (const auto* v : {&previous_, &previous_omega_, &fluid_force_}) put_vectors(ar, *v);
  }
  void load(Reader& in) {
    in.section("ibdem::settling_spheres", 1);
    dem_.load(in);
    first_ = in.get_bool();
    for (auto* v : {&previous_, &previous_omega_, &fluid_force_}) *v = get_vectors(in, spheres_.size());
    for (int i = 0; i < count(); ++i) ib::move_markers(markers_, i, motion_of(dem_, i));
  }

 private:
  int count() const { return static_cast<int>(spheres_.size()); }

  // The patch about every sphere, its moments and the forcing of all markers on them.
  void force_fluid(lbm::Lattice3& lat, const parallel::BlockLattice<lbm::Lattice3>* blocks) {
    const dem::Particles3& p = dem_.particles();
    clock_.time(BodyClock::patch, [&] {
      lat.clear_force_density();
      for (int i = 0; i < count(); ++i) balls_[i].centre = p.position(i);
      patch_.build(balls_, kernel_);
    });
    clock_.time(BodyClock::moments, [&] { patch_.read_moments(lat, blocks); });
    if (first_)
      for (int i = 0; i < count(); ++i)
        previous_[i] = inside_fluid(patch_, p.position(i), spheres_[i].radius,
                                    [this](std::uint32_t e) { return unforced(patch_, e); });
    first_ = false;
    clock_.time(BodyClock::forcing, [&] {
      if (count() > 1) mask_markers();
      last_ = patch_.force(forcing_, markers_);
    });
  }

  void mask_markers() {
    std::vector<ib::Sphere> bodies(spheres_.size());
    for (int i = 0; i < count(); ++i) bodies[i] = {dem_.particles().position(i), spheres_[i].radius};
    ib::mask_markers_inside_spheres(markers_, bodies, grid_);
  }

  // Each sphere's load from its markers and the fluid inside it (with the velocity the forcing
  // leaves, u^nof + f_ib / (2 rho)), held over the fluid step (dt = 1); the lattice's step follows
  // (run_lattice_loop), with the force density handed over after this.
  void set_loads() {
    const dem::Particles3& p = dem_.particles();
    // The fluid inside each sphere with the velocity formed at its cells, spheres independent
    // (the threads change no bit).
    now_.resize(spheres_.size());
#pragma omp parallel for schedule(static) if (count() > 1)
    for (int i = 0; i < count(); ++i)
      now_[i] = inside_fluid(patch_, p.position(i), spheres_[i].radius,
                             [this](std::uint32_t e) { return forced(patch_, e); });
    for (int i = 0; i < count(); ++i) {
      const Sphere& s = spheres_[i];
      const Vec3& now = now_[i];
      fluid_force_[i] = -last_.force_on_fluid_3d[i] + (now - previous_[i]);
      const double fluid_inertia = s.inertia * s.volume / s.mass;  // (rho_f / rho_p) I
      const Vec3 torque = -last_.torque_on_fluid_3d[i] + fluid_inertia * (p.angular_velocity(i) - previous_omega_[i]);
      previous_[i] = now;
      previous_omega_[i] = p.angular_velocity(i);
      dem_.set_external_load(i, fluid_force_[i] + (s.mass - s.volume) * gravity_, torque);
    }
  }

  void step_body(lbm::Lattice3& lat, const parallel::BlockLattice<lbm::Lattice3>* blocks) {
    force_fluid(lat, blocks);
    clock_.time(BodyClock::loads, [&] { set_loads(); });
    clock_.time(BodyClock::hand_over, [&] { patch_.hand_force(lat); });
    clock_.time(BodyClock::dem, [&] {
      // Sub-steps only if a contact can start in the fluid step.
      const dem::Particles3& p = dem_.particles();
      const bool contact =
          dem_.active_contacts() > 0 || coupling::surfaces_may_meet(p, dem_.box(), dem_.lubrication_reach());
      last_substeps_ = contact ? substeps_ : 1;
      for (int k = 0; k < last_substeps_; ++k) dem_.step(1.0 / last_substeps_);
      for (int i = 0; i < count(); ++i) ib::move_markers(markers_, i, motion_of(dem_, i));
    });
  }

  BodyClock clock_;
  dem::SphereSystem dem_;
  std::vector<Sphere> spheres_;
  ib::DirectForcing forcing_;
  ib::Markers markers_;
  Patch patch_;
  Grid grid_;
  Vec3 gravity_;
  ib::Kernel kernel_;
  int substeps_ = 1, last_substeps_ = 1;
  bool first_ = true;
  std::vector<Patch::Ball> balls_;
  std::vector<Vec3> previous_, previous_omega_, fluid_force_;
  std::vector<Vec3> now_;  // the fluid momentum inside each sphere this step
  ib::ForcingResult last_;
};

// The case's spheres in lattice units (particle i's density, the fluid's if it has none).
std::vector<Sphere> lattice_spheres(const CaseSpec& c, const LatticeUnits& u) {
  std::vector<Sphere> out;
  for (const ParticleSpec& p : c.particles) {
    Sphere sp;
    sp.radius = u.length_to_lu(p.diameter / 2);
    sp.volume = 4.0 * std::numbers::pi * sp.radius * sp.radius * sp.radius / 3.0;
    sp.mass = p.density.value_or(c.fluid->density) / c.fluid->density * sp.volume;
    sp.inertia = 0.4 * sp.mass * sp.radius * sp.radius;
    out.push_back(sp);
  }
  return out;
}

// The case's spheres in the DEM of the lattice's box (walls at the faces of the outer nodes).
dem::SphereSystem sphere_dem(const CaseSpec& c, const LatticeUnits& u, const Grid& g, const std::vector<Sphere>& s,
                             double u0_phys) {
  dem::SphereSystem dem(lattice_contact_model(c.contact, u, u0_phys),
                        dem::Box3::closed(g.nx, g.ny, g.nz, g.periodic_x, g.periodic_y, g.periodic_z));
  dem.set_lubrication(lattice_lubrication(c.contact, u));
  for (std::size_t i = 0; i < s.size(); ++i) {
    const ParticleSpec& p = c.particles[i];
    dem::SphereSpec b;
    b.position = Vec3(u.length_to_lu(p.position.x()), u.length_to_lu(p.position.y()), u.length_to_lu(p.position_z));
    b.velocity = Vec3(u.velocity_to_lu(p.velocity.x()), u.velocity_to_lu(p.velocity.y()), u.velocity_to_lu(p.velocity_z));
    b.radius = s[i].radius;
    b.mass = s[i].mass;
    b.inertia = s[i].inertia;
    dem.add_particle(b);
  }
  return dem;
}

// In a box with walls the sphere settles alone at finite Re: the speed it can reach by Schiller &
// Naumann's drag, for its Mach number (the Stokes speed overestimates it 2.6 times at Re = 32).
double box_speed(double buoyant_weight, double mu, double nu, double radius) {
  return analytic::schiller_naumann_terminal_velocity(buoyant_weight, mu, nu, 2.0 * radius);
}

// A box periodic along every axis (the settling array) or one with walls (the sphere lands).
bool periodic_box(const CaseSpec& c) { return c.domain.periodic_x && c.domain.periodic_y && c.domain.periodic_z; }

// The array's drag of the periodic box: the superficial velocity through the plane across gravity
// half a cell from the sphere, and K against Sangani & Acrivos' dilute expansion.
void add_array_metrics(double rel, double drag, double fraction, double k_scale, json& m) {
  m["relative_velocity"] = rel;
  m["drag"] = drag;
  m["drag_dilute_expansion"] = fraction <= 0.25 ? json(k_scale) : json(nullptr);
  m["drag_error_dilute_expansion"] = fraction <= 0.25 ? json(std::abs(drag / k_scale - 1.0)) : json(nullptr);
  m["solid_fraction"] = fraction;
}

// The landing in a box with walls: the wall the sphere touched first, its largest overlap against
// the calibrated delta_max of the pair, and the overlap it rests at against the static one,
// (m - rho_f V) |g| / k_n (the fluid carries no gravity, so at rest no hydrodynamic force is left).
void add_landing_metrics(const dem::SphereSystem& dem, double buoyant_weight_lu, double speed_max_lu, json& m) {
  const std::vector<dem::ContactRecord> log = dem.contact_log();
  const dem::ContactRecord* first = nullptr;
  for (const auto& r : log)
    if (r.body_a == 0 && dem::is_wall(r.body_b) && (!first || r.first_time < first->first_time)) first = &r;
  m["contact_duration_steps"] = dem.contact_duration(0, dem::wall_body(dem::Wall::back));  // T_c in fluid steps
  m["landed"] = first != nullptr;
  if (!first) return;
  const int wall = first->body_b;
  const double resting = dem.overlap(0, wall), target = dem.max_overlap_target(0, wall);
  const double static_overlap = buoyant_weight_lu / dem.coefficients(0, wall).k_n;
  m["wall"] = dem::body_name(wall);
  m["contact_episodes"] = first->count;
  m["max_overlap_over_radius"] = first->max_overlap_over_radius;
  m["max_overlap_over_target"] = first->max_overlap / target;
  m["resting_overlap_over_static"] = resting / static_overlap;
  m["final_speed_over_max"] = dem.particles().velocity(0).norm() / speed_max_lu;
}

// Several spheres in a box: each sphere's state and hydrodynamic force, and the overlap of every
// contact pair (the spheres' pairs and each sphere with each wall of the box), as the plane's
// coupled runs write them (INTERFACE.md "timeseries.csv").
class SpheresSeries {
 public:
  SpheresSeries(const SettlingSpheres& body, const LatticeUnits& u) : body_(body), u_(u) {
    const int n = body.dem().particles().size();
    for (int a = 0; a < n; ++a) {
      for (int b = a + 1; b < n; ++b) pairs_.emplace_back(a, b);
      for (int w = 0; w < 6; ++w)
        if (body.dem().box().has_wall(static_cast<dem::Wall>(w))) pairs_.emplace_back(a, dem::wall_body(static_cast<dem::Wall>(w)));
    }
  }
  std::vector<std::string> columns() const {
    std::vector<std::string> cols = {"t"};
    for (int a = 0; a < body_.dem().particles().size(); ++a)
      for (const char* q : {"x", "y", "z", "u", "v", "w", "omega_x", "omega_y", "omega_z", "fx", "fy", "fz"})
        cols.push_back(std::string(q) + "_" + std::to_string(a));
    for (const auto& [a, b] : pairs_) cols.push_back("overlap_" + std::to_string(a) + "_" + dem::body_name(b));
    cols.insert(cols.end(), {"ib_max_slip", "dem_substeps"});
    return cols;
  }
  std::vector<double> row(long step) const {
    const dem::Particles3& p = body_.dem().particles();
    std::vector<double> r{u_.time_to_phys(static_cast<double>(step))};
    for (int a = 0; a < p.size(); ++a) {
      const Vec3 x = p.position(a), v = p.velocity(a), w = p.angular_velocity(a), f = body_.fluid_force(a);
      for (int k = 0; k < 3; ++k) r.push_back(u_.length_to_phys(x[k]));
      for (int k = 0; k < 3; ++k) r.push_back(u_.velocity_to_phys(v[k]));
      for (int k = 0; k < 3; ++k) r.push_back(u_.angular_velocity_to_phys(w[k]));
      for (int k = 0; k < 3; ++k) r.push_back(u_.force_3d_to_phys(f[k]));
    }
    for (const auto& [a, b] : pairs_) r.push_back(u_.length_to_phys(body_.dem().overlap(a, b)));
    r.push_back(u_.velocity_to_phys(body_.last().max_slip));
    r.push_back(static_cast<double>(body_.last_substeps()));
    return r;
  }

 private:
  const SettlingSpheres& body_;
  const LatticeUnits& u_;
  std::vector<std::pair<int, int>> pairs_;
};

// What the steps of several spheres leave: each sphere's largest settling speed and speed.
struct SpheresTrack {
  std::vector<double> settling_max, speed_max;

  void save(Archive& ar) const { ar.put(settling_max), ar.put(speed_max); }
  void load(Reader& in, std::size_t n) { settling_max = in.get_doubles(n), speed_max = in.get_doubles(n); }

  void update(const dem::Particles3& p, int axis, double sign) {
    settling_max.resize(p.size(), 0.0);
    speed_max.resize(p.size(), 0.0);
    for (int i = 0; i < p.size(); ++i) {
      settling_max[i] = std::max(settling_max[i], sign * p.velocity(i)[axis]);
      speed_max[i] = std::max(speed_max[i], p.velocity(i).norm());
    }
  }
};

// The metrics of several spheres (physical units); with the analysis "dkt" the events of the
// pair follow from the series (verification/run/two_disk_metrics.hpp).
json spheres_metrics(const SettlingSpheres& body, const SpheresTrack& t, const LatticeUnits& u, int axis, double sign) {
  const dem::Particles3& p = body.dem().particles();
  json m = json::object();
  m["spheres"] = p.size();
  json settling = json::array(), top = json::array();
  for (int i = 0; i < p.size(); ++i) {
    settling.push_back(sign * u.velocity_to_phys(p.velocity(i)[axis]));
    top.push_back(u.velocity_to_phys(t.settling_max[i]));
  }
  m["settling_velocity"] = settling;
  m["max_settling_velocity"] = top;
  m["ib_max_slip"] = u.velocity_to_phys(body.last().max_slip);
  m["markers"] = body.markers();
  return m;
}

// Two equal spheres one above the other in a periodic cube, in Stokes flow (S7's array of pairs):
// each settles relative to the fluid's mean flux at U_st times periodic_pair_mobility (Stimson &
// Jeffery's pair, its own images as one sphere's, the other's images by Hasimoto's periodic
// Stokeslet; verification/analytic/periodic_stokeslet.hpp), U_st = (m - rho_f V) g / (6 pi mu a).
// mobility_over_theory is the pair's mean relative velocity over that; hydrodynamic_radius the
// radius for which the same theory gives the measured velocity, to be compared with the single
// sphere's (run_one_settling_sphere): the scheme's sphere settles as a larger one, and the pair's
// interaction is right where both runs give it the same radius.  Null unless the pair is equal,
// aligned with gravity and the cell a cube.
void add_pair_array_metrics(const CaseSpec& c, const LatticeUnits& u, const lbm::Lattice3& lat,
                            const dem::Particles3& q, int axis, double sign, json& m) {
  const Grid& g = lat.grid();
  Vec3 d = q.position(1) - q.position(0);
  const int n[3] = {g.nx, g.ny, g.nz};
  for (int k = 0; k < 3; ++k) d[k] -= n[k] * std::round(d[k] / n[k]);
  const double flux = plane_flux(lat, axis, q.position(0) + 0.5 * d);
  json rel = json::array();
  double mean = 0.0;
  for (int i = 0; i < q.size(); ++i) {
    const double r = sign * u.velocity_to_phys(q.velocity(i)[axis] - flux);
    rel.push_back(r);
    mean += r / q.size();
  }
  m["relative_velocity"] = rel;
  m["mobility_over_theory"] = nullptr;
  m["hydrodynamic_radius"] = nullptr;
  if (q.size() != 2) return;
  const ParticleSpec &p = c.particles[0], &o = c.particles[1];
  const Vec3 start(o.position.x() - p.position.x(), o.position.y() - p.position.y(), o.position_z - p.position_z);
  Vec3 lateral = start;  // released one above the other
  lateral[axis] = 0.0;
  const double a = p.diameter / 2, cell = c.domain.width, l = u.length_to_phys(d.norm());
  const double fraction = 4.0 * std::numbers::pi * a * a * a / (3.0 * std::pow(cell, 3));
  if (p.diameter != o.diameter || p.density != o.density || lateral.norm() > 1e-12 * start.norm() || fraction > 0.25 ||
      g.nx != g.ny || g.ny != g.nz || !(l > 2.0 * a))
    return;
  const double stokes = stokes_velocity(c, p, axis), theory = analytic::periodic_pair_mobility(a, l, cell);
  const double lambda = analytic::stimson_jeffery_correction(l / a);
  m["separation_over_radius"] = l / a;
  m["stimson_jeffery_lambda"] = lambda;
  m["lambda_measured"] = 1.0 / (mean / stokes + 1.0 / lambda - theory);
  m["mobility_over_theory"] = mean / (stokes * theory);
  try {
    m["hydrodynamic_radius"] = analytic::periodic_pair_hydrodynamic_radius(mean / stokes, a, l, cell) / a;
  } catch (const std::domain_error&) {
  }
}

// Several free spheres in a box with walls.
RunOutput run_settling_spheres(const CaseSpec& c, Progress& progress, const Checkpointing& checkpoints) {
  const int axis = gravity_axis(c);
  const FluidSpec& f = *c.fluid;
  const FluidSetup s = make_fluid_setup(c);
  const LatticeUnits& u = s.units;
  const double mu = f.density * f.kinematic_viscosity;
  double speed = 0.0, stokes = 0.0;  // the largest of the spheres' expected settling speeds
  for (const ParticleSpec& p : c.particles) {
    speed = std::max(speed, box_speed(std::abs(buoyant_weight(c, p, axis)), mu, f.kinematic_viscosity, p.diameter / 2));
    stokes = std::max(stokes, stokes_velocity(c, p, axis));
  }
  const bool periodic = periodic_box(c);  // an array of the case's group of spheres, in Stokes flow
  check_mach(c, u, periodic ? stokes : speed, "expected settling velocity");
  const std::vector<Sphere> spheres = lattice_spheres(c, u);
  const Vec3 g_lu(u.acceleration_to_lu(c.gravity.x()), u.acceleration_to_lu(c.gravity.y()),
                  u.acceleration_to_lu(c.gravity_z));
  const Grid& g = s.grid;
  lbm::Lattice3 lat = make_lattice<lbm::Lattice3>(s, lbm::BoundarySpec::from_grid(g));
  if (periodic) {  // the fluid carries the spheres' buoyant weight, as for one sphere
    double load = 0.0;
    for (const Sphere& sp : spheres) load += sp.mass - sp.volume;
    lat.set_body_force_density(-load * g_lu / static_cast<double>(g.cells()));
  }
  const double u0_phys = c.contact.impact_velocity ? *c.contact.impact_velocity : stokes;
  SettlingSpheres body(g, forcing_options(c), sphere_dem(c, u, g, spheres, u0_phys), spheres, c.ib.retraction, g_lu,
                       c.run.steps_per_contact);
  const double sign = g_lu[axis] > 0.0 ? 1.0 : -1.0;  // settling speeds counted along gravity
  const SpheresSeries series(body, u);
  SpheresTrack track;
  RunOutput out;
  out.series.columns = series.columns();
  auto record = [&](long step) { out.series.rows.push_back(series.row(step)); };
  const std::size_t n = spheres.size();
  const LoopState state{&checkpoints, [&](Archive& ar) { body.save(ar), track.save(ar); },
                        [&](Reader& in) { body.load(in), track.load(in, n); }};
  run_lattice_loop(
      c, s, lat, progress, record, out,
      [&](long, const auto* blocks) {
        body.before_lattice_step(lat, blocks);
        track.update(body.dem().particles(), axis, sign);
      },
      state);
  add_body_timing(out.summary["performance"], body.clock(), body.markers(), g.cells());
  json m = spheres_metrics(body, track, u, axis, sign);
  if (periodic) add_pair_array_metrics(c, u, lat, body.dem().particles(), axis, sign, m);
  m["end_time"] = u.time_to_phys(static_cast<double>(s.steps));
  out.summary["lattice"].update(ib_summary(c));
  const dem::Particles3& q = body.dem().particles();
  out.summary["particles"] = json::array();
  for (int i = 0; i < q.size(); ++i) {
    const ParticleSpec& p = c.particles[i];
    const json at = {u.length_to_phys(q.x[i]), u.length_to_phys(q.y[i]), u.length_to_phys(q.z[i])};
    out.summary["particles"].push_back({{"diameter", p.diameter},
                                        {"density", p.density.value_or(f.density)},
                                        {"position", at},
                                        {"markers", body.markers() / q.size()},
                                        {"max_reynolds", u.velocity_to_phys(track.speed_max[i]) * p.diameter / f.kinematic_viscosity}});
  }
  out.summary["contacts"] = contacts_summary(u, body.dem().contact_log());
  out.summary["metrics"] = m;
  return out;
}

// One sphere a cell of the periodic cube settling at `over_theory` times U_st / K(c) (k_scale =
// K(c)): that ratio, and the radius over a for which the lattice of such spheres settles so
// (periodic_stokeslet.hpp), null if the cell is not a cube or no radius gives it.
void add_mobility(double over_theory, double k_scale, const CellSphere& one, const Grid& g, json& m) {
  m["mobility_over_theory"] = over_theory;
  m["hydrodynamic_radius"] = nullptr;
  if (g.nx != g.ny || g.ny != g.nz) return;
  try {
    m["hydrodynamic_radius"] =
        analytic::periodic_sphere_hydrodynamic_radius(over_theory / k_scale, one.radius, one.cell) / one.radius;
  } catch (const std::domain_error&) {
  }
}

// |v| across `axis` over |v| along it.
double lateral_ratio(Vec3 v, int axis) {
  const double along = std::abs(v[axis]);
  v[axis] = 0.0;
  return v.norm() / along;
}

// One free sphere: the settling array (periodic cube) or the landing (walls).
RunOutput run_one_settling_sphere(const CaseSpec& c, Progress& progress, const Checkpointing& checkpoints) {
  const int axis = gravity_axis(c);
  const bool periodic = periodic_box(c);
  const FluidSpec& f = *c.fluid;
  const FluidSetup s = make_fluid_setup(c);
  const LatticeUnits& u = s.units;
  const CellSphere one = cell_sphere(c, u);
  const ParticleSpec& p = *one.particle;
  const double a = one.radius, fraction = periodic ? one.fraction : NAN;
  const double ratio = p.density.value_or(f.density) / f.density;
  const double weight = buoyant_weight(c, p, axis);
  const double mu = f.density * f.kinematic_viscosity;
  const double k_scale = periodic && fraction <= 0.25 ? analytic::simple_cubic_resistance(fraction) : 1.0;
  const double u_expected = std::abs(weight) / (6.0 * std::numbers::pi * mu * a * k_scale);
  check_mach(c, u, periodic ? u_expected : box_speed(std::abs(weight), mu, f.kinematic_viscosity, a),
             "expected settling velocity");

  const std::vector<Sphere> spheres = lattice_spheres(c, u);
  const Sphere& sp = spheres[0];
  const Vec3 g_lu(u.acceleration_to_lu(c.gravity.x()), u.acceleration_to_lu(c.gravity.y()),
                  u.acceleration_to_lu(c.gravity_z));
  const Grid& g = s.grid;
  lbm::Lattice3 lat = make_lattice<lbm::Lattice3>(s, lbm::BoundarySpec::from_grid(g));
  if (periodic) lat.set_body_force_density(-(sp.mass - sp.volume) * g_lu / static_cast<double>(g.cells()));
  const double u0_phys = c.contact.impact_velocity ? *c.contact.impact_velocity : u_expected;
  SettlingSpheres body(g, forcing_options(c), sphere_dem(c, u, g, spheres, u0_phys), spheres, c.ib.retraction, g_lu,
                       c.run.steps_per_contact);
  const dem::Particles3& q = body.dem().particles();

  const double sign = g_lu[axis] > 0.0 ? 1.0 : -1.0;  // settling speeds counted along gravity
  auto relative = [&] {  // U_p - Q along gravity, physical
    return sign * u.velocity_to_phys(q.velocity(0)[axis] - plane_flux(lat, axis, q.position(0)));
  };
  auto drag = [&](double rel) { return std::abs(weight) / (6.0 * std::numbers::pi * mu * a * rel); };
  RunOutput out;
  out.series.columns = {"t", "x", "y", "z", "u", "v", "w", "relative_velocity", "drag", "ib_max_slip", "dem_substeps"};
  double speed_max = 0.0, settling_max = 0.0;
  auto record = [&](long step) {
    const double rel = relative();
    out.series.rows.push_back({u.time_to_phys(static_cast<double>(step)), u.length_to_phys(q.x[0]),
                               u.length_to_phys(q.y[0]), u.length_to_phys(q.z[0]), u.velocity_to_phys(q.u[0]),
                               u.velocity_to_phys(q.v[0]), u.velocity_to_phys(q.w[0]), rel, rel > 0.0 ? drag(rel) : NAN,
                               u.velocity_to_phys(body.last().max_slip), static_cast<double>(body.last_substeps())});
  };
  const LoopState state{&checkpoints, [&](Archive& ar) { body.save(ar), ar.put(speed_max), ar.put(settling_max); },
                        [&](Reader& in) { body.load(in), speed_max = in.get_double(), settling_max = in.get_double(); }};
  run_lattice_loop(
      c, s, lat, progress, record, out,
      [&](long, const auto* blocks) {
        body.before_lattice_step(lat, blocks);
        speed_max = std::max(speed_max, q.velocity(0).norm());
        settling_max = std::max(settling_max, sign * q.velocity(0)[axis]);
      },
      state);
  add_body_timing(out.summary["performance"], body.clock(), body.markers(), g.cells());

  const double rel = relative();
  json m = json::object();
  m["settling_velocity"] = sign * u.velocity_to_phys(q.velocity(0)[axis]);
  m["max_settling_velocity"] = u.velocity_to_phys(settling_max);
  if (periodic) add_array_metrics(rel, drag(rel), fraction, k_scale, m), add_mobility(rel / u_expected, k_scale, one, g, m);
  else add_landing_metrics(body.dem(), (sp.mass - sp.volume) * g_lu.norm(), speed_max, m);
  m["drag_change_last_tenth"] = change_over_last_tenth(out.series.rows, 8);
  m["lateral_velocity_ratio"] = lateral_ratio(q.velocity(0), axis);
  m["angular_velocity"] = u.angular_velocity_to_phys(q.angular_velocity(0).norm());
  m["radius_cells"] = sp.radius;
  m["markers"] = body.markers();
  m["density_ratio"] = ratio;
  m["reynolds"] = (periodic ? rel : u.velocity_to_phys(settling_max)) * p.diameter / f.kinematic_viscosity;
  m["ib_max_slip"] = u.velocity_to_phys(body.last().max_slip);
  m["end_time"] = u.time_to_phys(static_cast<double>(s.steps));
  out.summary["lattice"].update(ib_summary(c));
  const json at = {u.length_to_phys(q.x[0]), u.length_to_phys(q.y[0]), u.length_to_phys(q.z[0])};
  out.summary["particles"] = json::array(
      {{{"diameter", p.diameter}, {"density", ratio * f.density}, {"position", at}, {"markers", body.markers()}}});
  out.summary["metrics"] = m;
  return out;
}

}  // namespace

RunOutput run_settling_sphere(const CaseSpec& c, Progress& progress, const Checkpointing& checkpoints) {
  check_settling_case(c);
  if (c.particles.size() > 1) return run_settling_spheres(c, progress, checkpoints);
  return run_one_settling_sphere(c, progress, checkpoints);
}

}  // namespace ibdem
