// Fixed and prescribed bodies in a flow (BENCHMARKS.md B3 circular_couette, B4 cylinder_drag).
// Physical inputs are converted once through LatticeUnits; the core runs in lattice units; every
// metric is converted back.
//
// Why B3 drives the immersed boundary itself instead of going through CoupledSolver: the
// coupled step leaves out the markers of a body that lie inside another body (the overlap zone
// of a contact, paper §2.5 step 1), so the whole inner circle of a Couette cell would be left
// out, and it offers no hook to add a second forcing before the lattice step.  The Couette cell
// therefore calls ib::DirectForcing on the markers of both circles at once (so that
// multi-direct forcing corrects them together) and steps the lattice; this is the same sequence
// as METHOD.md §5 steps 1-3 without the particle update, which a body of prescribed motion does
// not need.

#include "verification/run/obstacle_run.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <functional>
#include <numbers>
#include <optional>

#include <Eigen/Dense>

#include "solver/coupling/coupled_solver.hpp"
#include "solver/dem/contact_model.hpp"
#include "solver/dem/lubrication.hpp"
#include "solver/ib/direct_forcing.hpp"
#include "solver/ib/markers.hpp"
#include "solver/lbm/lattice.hpp"
#include "solver/parallel/block_runs.hpp"
#include "verification/analytic/couette.hpp"
#include "verification/analytic/periodic_array.hpp"
#include "verification/run/block_loop.hpp"
#include "verification/run/checkpoint.hpp"
#include "verification/run/control_surface.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/fluid_setup.hpp"
#include "verification/run/json_io.hpp"
#include "verification/run/lattice_loop.hpp"
#include "verification/run/loop.hpp"
#include "verification/run/observers.hpp"
#include "verification/run/progress.hpp"
#include "verification/run/surface_pressure.hpp"
#include "verification/run/vtk.hpp"

namespace ibdem {

namespace {



lbm::BoundaryKind kind_of(const std::string& s) {
  if (s == "periodic") return lbm::BoundaryKind::periodic;
  if (s == "velocity_inlet") return lbm::BoundaryKind::velocity_inlet;
  if (s == "pressure_outlet") return lbm::BoundaryKind::pressure_outlet;
  return lbm::BoundaryKind::wall;
}

lbm::BoundarySpec boundary_spec(const BoundariesSpec& b) {
  lbm::BoundarySpec s;
  s.left = kind_of(b.left);
  s.right = kind_of(b.right);
  s.bottom = kind_of(b.bottom);
  s.top = kind_of(b.top);
  return s;
}

constexpr lbm::Side all_sides[] = {lbm::Side::left, lbm::Side::right, lbm::Side::bottom, lbm::Side::top};

// Mean over the side of the inlet profile, as a fraction of its peak: 2/3 for the parabola.
double mean_over_max(const InletSpec& in) { return in.type == "parabolic" ? 2.0 / 3.0 : 1.0; }

// Inflow factor of a smooth start: sin^2(pi t / (2 T)) for t < T, then 1 (no jump in the
// velocity or its rate at either end, so the start sends no pressure pulse down the channel).
double ramp(double t, double t_ramp) {
  if (t_ramp <= 0.0 || t >= t_ramp) return 1.0;
  const double s = std::sin(0.5 * std::numbers::pi * t / t_ramp);
  return s * s;
}

// Sets the velocity of every velocity_inlet side: normal to the side, inwards, `scale` times the
// profile (lattice units).
void set_inflow(lbm::Lattice& lat, const InletSpec& in, double u_max_lu, double scale) {
  const Grid& g = lat.grid();
  for (lbm::Side side : all_sides) {
    const lbm::BoundarySpec s = lat.sides();
    if (s.of(side) != lbm::BoundaryKind::velocity_inlet) continue;
    const bool vertical = side == lbm::Side::left || side == lbm::Side::right;
    const double length = vertical ? g.ny : g.nx;
    const double sign = (side == lbm::Side::left || side == lbm::Side::bottom) ? 1.0 : -1.0;
    lat.set_inlet_velocity(side, [&](double s_lu) {
      const double shape = in.type == "parabolic" ? 4.0 * s_lu * (length - s_lu) / (length * length) : 1.0;
      const double un = sign * scale * u_max_lu * shape;
      return vertical ? Vec2(un, 0.0) : Vec2(0.0, un);
    });
  }
}

void set_outflow(lbm::Lattice& lat, double rho_lu) {
  for (lbm::Side side : all_sides)
    if (lat.sides().of(side) == lbm::BoundaryKind::pressure_outlet) lat.set_outlet_density(side, rho_lu);
}

// Bilinear interpolation of a lattice field (f(i, j) at node (i, j)) at lattice coordinates
// (X, Y); nodes sit at i + 1/2.
template <class Field>
double bilinear(const Grid& g, const Field& f, double X, double Y) {
  const double fx = std::clamp(X - 0.5, 0.0, g.nx - 1.000001), fy = std::clamp(Y - 0.5, 0.0, g.ny - 1.000001);
  const int i = static_cast<int>(fx), j = static_cast<int>(fy);
  const double a = fx - i, b = fy - j;
  return (1 - a) * (1 - b) * f(i, j) + a * (1 - b) * f(i + 1, j) + (1 - a) * b * f(i, j + 1) + a * b * f(i + 1, j + 1);
}



int marker_count(const ParticleSpec& p, const LatticeUnits& u, std::size_t i) {
  const double d_lu = u.length_to_lu(p.diameter);
  if (d_lu < 4.0)
    throw InputError("particles." + std::to_string(i) + ".diameter",
                     "is " + format_number(d_lu) + " lattice spacings, allowed >= 4 (refine domain.cells_across_width)");
  // Marker spacing about one lattice spacing (METHOD.md §2).
  const int n = p.markers > 0 ? p.markers : static_cast<int>(std::lround(std::numbers::pi * d_lu));
  const double spacing = std::numbers::pi * d_lu / n;
  if (spacing < 0.25 || spacing > 4.0)
    throw InputError("particles." + std::to_string(i) + ".markers",
                     "gives a marker spacing of " + format_number(spacing) + " lattice spacings, allowed [0.25, 4]");
  return n;
}

void check_tau(const FluidSpec& f) {
  check_immersed_body_tau(f, "cases with immersed bodies");
}

json particle_summary(const LatticeUnits& u, const ParticleSpec& p, int markers) {
  json pj;
  pj["final_position"] = {p.position.x(), p.position.y()};
  pj["final_velocity"] = {p.velocity.x(), p.velocity.y()};
  pj["final_angular_velocity"] = p.angular_velocity;
  pj["max_speed"] = p.velocity.norm();
  pj["max_reynolds"] = nullptr;
  pj["terminal_velocity"] = nullptr;
  pj["markers"] = markers;
  pj["diameter_lu"] = u.length_to_lu(p.diameter);
  pj["marker_spacing_lu"] = std::numbers::pi * u.length_to_lu(p.diameter) / markers;
  return pj;
}

// One fixed disk, held by the coupled solver (which computes its hydrodynamic load), in the
// case's lattice; the DEM only holds the body (infinite mass, no motion), so contacts cannot
// occur, but the system needs a calibrated model: U_0 defaults to `velocity_scale`.
struct FixedBody {
  coupling::CoupledSolver solver;
  coupling::BodySpec spec;
};

FixedBody fixed_body_solver(const CaseSpec& c, const LatticeUnits& u, lbm::Lattice lat, double velocity_scale) {
  const Grid& g = lat.grid();
  const ParticleSpec& body = c.particles[0];
  const dem::ContactModel model =
      lattice_contact_model(c.contact, u, c.contact.impact_velocity ? *c.contact.impact_velocity : velocity_scale);
  dem::Box box = dem::Box::closed(g.nx, g.ny, g.periodic_x, g.periodic_y);
  const auto& bs = c.domain.boundaries;
  box.wall_left = bs.left == "wall";
  box.wall_right = bs.right == "wall";
  box.wall_bottom = bs.bottom == "wall";
  box.wall_top = bs.top == "wall";
  coupling::CouplingOptions opt;
  opt.forcing = forcing_options(c);
  opt.marker_retraction = c.ib.retraction;
  opt.steps_per_contact = c.run.steps_per_contact;
  FixedBody fb{coupling::CoupledSolver(std::move(lat), dem::System(model, box), opt), {}};
  fb.spec.position = Vec2(u.length_to_lu(body.position.x()), u.length_to_lu(body.position.y()));
  fb.spec.radius = u.length_to_lu(body.diameter / 2);
  fb.spec.density = body.density.value_or(c.fluid->density) / c.fluid->density;
  fb.spec.markers = marker_count(body, u, 0);
  fb.spec.motion = coupling::Motion::fixed;
  fb.solver.add_body(fb.spec);
  return fb;
}


// The coupled solver with held bodies; `before_step(step)` (if set) runs before each step (the
// inflow ramp).
using HeldBodiesSimulation = LatticeSimulation<coupling::CoupledSolver>;

// The loop of a held-body run from step `first`: on one process run_time_loop as it was; on several
// (verification/run/block_loop.hpp) the observers on rank 0, after `gather` (the blocks into the
// whole lattice) at the steps where they read it: every `every`-th, every health check, every
// checkpoint (every `every_checkpoint`-th, 0: none), the last.
void run_held_loop(Simulation& sim, long first, long steps, long every, long every_checkpoint,
                   std::function<void()> gather, std::vector<Observer*> observers) {
  if (parallel::size() == 1) {
    run_time_loop(sim, first, steps, observers);
    return;
  }
  const auto gather_at = [every, every_checkpoint](long step, long last) {
    return observers_read_lattice(step, last, every) || (every_checkpoint > 0 && step % every_checkpoint == 0);
  };
  RootObservers on_root(std::move(gather), gather_at, std::move(observers));
  run_time_loop(sim, first, steps, {&on_root});
}

// Checkpoint of a held-body run on the coupled solver (B5's array): section "ibdem::run_held",
// the case, the last completed step, the solver (lattice, DEM, coupling state) and the series rows.
constexpr const char* held_run_section = "ibdem::run_held";
constexpr int held_run_version = 1;

void save_held_run(const CaseSpec& c, const coupling::CoupledSolver& solver, const RunOutput& out,
                   const std::filesystem::path& file, long step) {
  Archive ar = checkpoint_start(c, held_run_section, held_run_version, step);
  solver.save(ar);
  put_rows(ar, out.series);
  write_file_atomic(file, ar.finish());
}

void load_held_run(Reader& in, long steps, coupling::CoupledSolver& solver, RunOutput& out) {
  solver.load(in);
  get_rows(in, steps, out.series);
  in.expect_end();
}

// ---------------------------------------------------------------------------------------------
// B5: a fixed disk in a square periodic cell, the fluid driven through the array by the body
// force fluid.body_force (x component). Steady Stokes flow: the superficial velocity U (flux
// per unit width through the cell's edge, the column of nodes farthest from the disk) against
// Sangani & Acrivos's drag law gives the radius at which the disk acts hydrodynamically.

RunOutput run_periodic_array(const CaseSpec& c, Progress& progress, const Checkpointing& ckpt) {
  const FluidSpec& f = *c.fluid;
  check_tau(f);
  if (c.particles.size() != 1 || !c.particles[0].fixed)
    throw InputError("particles", "\"periodic_array\" needs exactly one particle with \"fixed\": true");
  if (!c.domain.periodic_x || !c.domain.periodic_y || c.domain.width != c.domain.height)
    throw InputError("domain", "\"periodic_array\" needs a square cell periodic along both axes");
  if (!(f.body_force.x() > 0.0) || f.body_force.y() != 0.0)
    throw InputError("fluid.body_force", "\"periodic_array\" needs a body force [> 0, 0]");
  const FluidSetup s = make_fluid_setup(c);
  const LatticeUnits& u = s.units;
  const Grid& g = s.grid;
  ResumePoint resume;  // the case compared with the checkpoint's before anything is built
  if (ckpt.resume) open_checkpoint(c, ckpt, s.steps, held_run_section, held_run_version, resume);
  const double cell = c.domain.width, a = c.particles[0].diameter / 2;
  const double load = f.density * f.body_force.x() * cell * cell;  // per cell and unit depth
  const double k_exact = analytic::square_array_resistance(std::numbers::pi * a * a / (cell * cell));
  const double u_expected = load * k_exact / (4.0 * std::numbers::pi * f.density * f.kinematic_viscosity);
  check_mach(c, u, u_expected, "expected superficial velocity");

  lbm::Lattice lat = make_lattice(s, boundary_spec(c.domain.boundaries));
  lat.initialise_uniform(1.0, 0.0, 0.0);
  lat.set_body_force_density(u.acceleration_to_lu(f.body_force.x()), 0.0);
  FixedBody fb = fixed_body_solver(c, u, std::move(lat), u_expected);
  const int edge = static_cast<int>(std::lround(u.length_to_lu(c.particles[0].position.x() + 0.5 * cell))) % g.nx;
  auto superficial_velocity = [&]() {
    double q = 0.0;
    for (int y = 0; y < g.ny; ++y) q += fb.solver.lattice().velocity(edge, y).x();
    return u.velocity_to_phys(q / g.ny);
  };

  RunOutput out;
  out.series.columns = {"t", "superficial_velocity", "ib_max_slip"};
  resume_or_start(ckpt, resume, [&](Reader& in) { load_held_run(in, s.steps, fb.solver, out); }, [] {});
  if (parallel::size() > 1)
    fb.solver.distribute(case_decomposition(g, c.run.decomposition), parallel::rank(), c.run.halo_overlap);
  HeldBodiesSimulation sim(fb.solver, u);
  LatticeHealth health(fb.solver.lattice(), u, c.run.mach_limit);
  Every rows(s.output_every, [&](long step) {
    out.series.rows.push_back({u.time_to_phys(static_cast<double>(step)), superficial_velocity(),
                               u.velocity_to_phys(fb.solver.diagnostics().max_slip)});
  });
  StopAtStep stop_hook;
  const long every_checkpoint = checkpoint_every(ckpt, u);
  Checkpointer checkpoints([&](long step) { save_held_run(c, fb.solver, out, ckpt.file, step); }, ckpt.file,
                           every_checkpoint, u);
  ProgressObserver shown(progress, sim);
  run_held_loop(sim, resume.step + 1, s.steps, s.output_every, every_checkpoint, [&] { fb.solver.gather_lattice(); },
                {&health, &rows, &stop_hook, &checkpoints, &shown});
  if (fb.solver.distributed()) add_block_performance(*fb.solver.blocks(), out.summary["performance"]);
  const double U = superficial_velocity();
  const double k_measured = 4.0 * std::numbers::pi * f.density * f.kinematic_viscosity * U / load;
  const double change = change_over_last_tenth(out.series.rows, 1);  // of U

  json& sum = out.summary;
  sum["lattice"] = lattice_summary(s, s.steps);
  sum["lattice"].update(ib_summary(c));
  sum["particles"] = json::array({particle_summary(u, c.particles[0], fb.spec.markers)});
  sum["contacts"] = json::array();
  json m = json::object();
  m["superficial_velocity"] = U;
  m["superficial_velocity_analytic"] = u_expected;
  m["resistance_measured"] = k_measured;
  m["resistance_analytic"] = k_exact;
  double a_eff = NAN;
  try {
    a_eff = analytic::square_array_radius(k_measured, cell);
  } catch (const std::domain_error&) {
  }
  m["effective_radius_shift"] = (a_eff - a) / u.dx();
  m["superficial_velocity_change_last_tenth"] = change;
  m["reynolds"] = U * 2.0 * a / f.kinematic_viscosity;
  m["solid_fraction"] = std::numbers::pi * a * a / (cell * cell);
  m["radius_cells"] = u.length_to_lu(a);
  m["max_mach"] = lattice_mach(fb.solver.lattice());
  m["end_time"] = u.time_to_phys(static_cast<double>(s.steps));
  sum["metrics"] = m;
  return out;
}

// ---------------------------------------------------------------------------------------------
// B4: one fixed disk in a channel (Schäfer & Turek 1996, 2D-1).

struct PressureDifferences {
  double extrapolated = 0.0, alternative = 0.0, at_surface_nodes = 0.0;
  PressureDifferences& operator+=(const PressureDifferences& o) {
    extrapolated += o.extrapolated;
    alternative += o.alternative;
    at_surface_nodes += o.at_surface_nodes;
    return *this;
  }
};

// Pressure difference between the front and the rear of the disk on its horizontal axis
// (Schäfer & Turek: p(0.15, 0.2) - p(0.25, 0.2) for the disk of radius 0.05 at (0.2, 0.2)).
// The density inside the kernel's band is a blend of the flow outside and the fluid at rest
// inside the body, so the surface pressure is extrapolated along the normal (here the x axis)
// from the nodes outside the band (extrapolate_to_surface).  The band's outer edge: markers at
// R - r_d, support half-width w, so w - r_d beyond the surface.  Extrapolated to r = R, where
// Schäfer & Turek define Delta p and where the body is (not to the wider effective surface of
// the diffuse interface: that error belongs to the method, and the retraction addresses it).
// Primary: quadratic through the three nearest node columns outside the band; alternative:
// the same one column further out, so their difference shows the extrapolation's own error.
// Reads a few nodes only, so it is cheap enough to average over each window like c_D (a single
// sample would carry the channel's acoustic ringing, ~0.5 % of Delta p at the end of a run).
PressureDifferences pressure_difference(const lbm::Lattice& lat, const LatticeUnits& u, const coupling::BodySpec& b,
                                        double band) {
  const Grid& g = lat.grid();
  const auto density = [&](int i, int j) { return lat.density(i, j); };
  const double cx = b.position.x(), cy = b.position.y(), r_lu = b.radius;
  auto dp = [&](int skip) {
    return u.pressure_to_phys(d2q9::cs2 * (extrapolate_to_surface(g, density, cx, cy, r_lu, -1, band, 2, skip) -
                                           extrapolate_to_surface(g, density, cx, cy, r_lu, +1, band, 2, skip)));
  };
  const double at_nodes = bilinear(g, density, cx - r_lu, cy) - bilinear(g, density, cx + r_lu, cy);
  return PressureDifferences{dp(0), dp(1), u.pressure_to_phys(d2q9::cs2 * at_nodes)};
}

// The control-surface load (control_surface.hpp) of a body: the load from a momentum balance
// instead of the sum of the IB forces; the two agree to the integration error of the surface if
// the IB force sum is the fluid's load.
Vec2 body_control_surface_load(const lbm::Lattice& lat, const coupling::BodySpec& b, double half_side, double tau) {
  const auto pop = [&](int q, int x, int y) { return lat.population(q, x, y); };
  return control_surface_load(pop, b.position.x(), b.position.y(), half_side, tau);
}

// The control-surface loads of two squares (1.5 and 2 radii from the centre: their difference is
// the integration error), window-averaged as c_D is.
struct ControlSurfaceLoads {
  Vec2 near{0.0, 0.0}, far{0.0, 0.0};
  ControlSurfaceLoads& operator+=(const ControlSurfaceLoads& o) {
    near += o.near;
    far += o.far;
    return *this;
  }
};

ControlSurfaceLoads control_surface_loads(const lbm::Lattice& lat, const coupling::BodySpec& b, double tau) {
  return {body_control_surface_load(lat, b, 1.5 * b.radius, tau), body_control_surface_load(lat, b, 2.0 * b.radius, tau)};
}

// Steady state: the mean of c_D over consecutive windows, compared window to window after the
// ramp, the change scaled to one convective time D / U_mean; steady once two successive
// changes are below run.steady_tolerance.  The inlet (a velocity condition) and the outlet (a
// pressure condition) both reflect sound, so the start-up leaves the channel ringing in its
// quarter-wave mode, period P = 4 L / c_s, which only the wall boundary layers damp (decay
// times of ~10 s here); a window of one period P cancels it in the mean, while a window of
// D / U_mean (shorter than P at these Mach numbers) would read the ringing as unsteadiness.
struct DragWindows {
  long window = 1, ramp_steps = 0;
  double per_convective_time = 1.0;
  std::optional<double> tolerance;
  double sum_cd = 0.0, sum_cl = 0.0, prev_mean = NAN, last_change = NAN;
  PressureDifferences sum_dp;
  ControlSurfaceLoads sum_cs;
  double mean_cd = NAN, mean_cl = NAN;
  PressureDifferences mean_dp{NAN, NAN, NAN};
  ControlSurfaceLoads mean_cs{Vec2(NAN, NAN), Vec2(NAN, NAN)};
  long in_window = 0;
  int calm = 0;

  bool steady() const { return calm >= 2; }
  // The sums and means so far (a checkpoint); the window and tolerance come from the case.
  std::vector<double> state() const {
    return {sum_cd, sum_cl, prev_mean, last_change, sum_dp.extrapolated, sum_dp.alternative, sum_dp.at_surface_nodes,
            sum_cs.near.x(), sum_cs.near.y(), sum_cs.far.x(), sum_cs.far.y(), mean_cd, mean_cl, mean_dp.extrapolated,
            mean_dp.alternative, mean_dp.at_surface_nodes, mean_cs.near.x(), mean_cs.near.y(), mean_cs.far.x(),
            mean_cs.far.y(), static_cast<double>(in_window), static_cast<double>(calm)};
  }
  void set_state(const std::vector<double>& v) {
    sum_cd = v[0], sum_cl = v[1], prev_mean = v[2], last_change = v[3];
    sum_dp = {v[4], v[5], v[6]};
    sum_cs = {Vec2(v[7], v[8]), Vec2(v[9], v[10])};
    mean_cd = v[11], mean_cl = v[12];
    mean_dp = {v[13], v[14], v[15]};
    mean_cs = {Vec2(v[16], v[17]), Vec2(v[18], v[19])};
    in_window = static_cast<long>(v[20]), calm = static_cast<int>(v[21]);
  }
  static constexpr std::size_t state_size = 22;
  void add(double cd, double cl, const PressureDifferences& dp, const ControlSurfaceLoads& cs) {
    sum_cd += cd;
    sum_cl += cl;
    sum_dp += dp;
    sum_cs += cs;
    if (++in_window < window) return;
    mean_cd = sum_cd / window;
    mean_cl = sum_cl / window;
    mean_dp = {sum_dp.extrapolated / window, sum_dp.alternative / window, sum_dp.at_surface_nodes / window};
    mean_cs = {sum_cs.near / static_cast<double>(window), sum_cs.far / static_cast<double>(window)};
    sum_dp = {};
    sum_cs = {};
    if (!std::isnan(prev_mean)) {
      last_change = std::abs(mean_cd - prev_mean) / std::abs(mean_cd) * per_convective_time;
      calm = (tolerance && last_change < *tolerance) ? calm + 1 : 0;
    }
    prev_mean = mean_cd;
    sum_cd = sum_cl = 0.0;
    in_window = 0;
  }
};

DragWindows drag_windows(const CaseSpec& c, const FluidSetup& s, double t_conv) {
  const LatticeUnits& u = s.units;
  const auto& bs = c.domain.boundaries;
  const bool along_x = bs.left == "velocity_inlet" || bs.right == "velocity_inlet";
  const double period_lu = 4.0 * (along_x ? s.grid.nx : s.grid.ny) / std::sqrt(d2q9::cs2);
  DragWindows w;
  const long conv_steps = std::max(1L, static_cast<long>(std::llround(t_conv / u.dt())));
  w.window = std::max(conv_steps, static_cast<long>(std::llround(period_lu)));
  w.per_convective_time = static_cast<double>(conv_steps) / w.window;
  w.ramp_steps = static_cast<long>(std::ceil(c.fluid->inlet->ramp_time / u.dt()));
  w.tolerance = c.run.steady_tolerance;
  return w;
}

// The drag run's state: the solver with its body, the coefficients of the last step, the
// windows, the slip statistics.
struct DragRun {
  const CaseSpec& c;
  const FluidSetup& s;
  coupling::CoupledSolver& solver;
  const coupling::BodySpec& body;
  double coef, band, u_mean, t_conv;
  DragWindows windows;
  double cd = 0.0, cl = 0.0;
  double max_mach = 0.0, max_slip = 0.0, rms_slip_sum = 0.0;
  long steps_done = 0;
  RunOutput out;

  void after_step(long step) {
    const LatticeUnits& u = s.units;
    steps_done = step;
    const auto& h = solver.loads()[0];
    cd = coef * u.force_to_phys(h.force.x());
    cl = coef * u.force_to_phys(h.force.y());
    const auto& d = solver.diagnostics();
    max_slip = std::max(max_slip, d.max_slip);
    rms_slip_sum += d.rms_slip;
  }
  void average(long step) {
    if (step > windows.ramp_steps)
      windows.add(cd, cl, pressure_difference(solver.lattice(), s.units, body, band),
                  control_surface_loads(solver.lattice(), body, c.fluid->tau));
  }
  // Checkpoint (OUT/checkpoint.bin): section "ibdem::run_cylinder_drag", the case, the step, the
  // solver (lattice and body), the last coefficients and slip statistics, the windows, the rows.
  static constexpr const char* section = "ibdem::run_cylinder_drag";
  static constexpr int version = 1;
  void save(const std::filesystem::path& file, long step) const {
    Archive ar = checkpoint_start(c, section, version, step);
    solver.save(ar);
    ar.put(std::vector<double>{cd, cl, max_mach, max_slip, rms_slip_sum});
    ar.put(static_cast<std::int64_t>(steps_done));
    ar.put(windows.state());
    put_rows(ar, out.series);
    write_file_atomic(file, ar.finish());
  }
  void load(Reader& in, long steps) {
    solver.load(in);
    const std::vector<double> v = in.get_doubles(5);
    cd = v[0], cl = v[1], max_mach = v[2], max_slip = v[3], rms_slip_sum = v[4];
    steps_done = static_cast<long>(in.get_int64());
    windows.set_state(in.get_doubles(DragWindows::state_size));
    get_rows(in, steps, out.series);
    in.expect_end();
  }
  void record(long step) {
    const LatticeUnits& u = s.units;
    const double t = u.time_to_phys(static_cast<double>(step));
    const auto& h = solver.loads()[0];
    const ParticleSpec& p = c.particles[0];
    out.series.rows.push_back({t, p.position.x(), p.position.y(), 0.0, 0.0, 0.0, u.force_to_phys(h.force.x()),
                               u.force_to_phys(h.force.y()), cd, cl,
                               pressure_difference(solver.lattice(), u, body, band).extrapolated,
                               u.velocity_to_phys(solver.diagnostics().max_slip),
                               ramp(t, c.fluid->inlet->ramp_time)});
  }
};

// Rows every output_every steps, at the last step and at the steady step.
class DragRows : public Observer {
 public:
  DragRows(DragRun& run, long every) : run_(run), every_(every) {}
  void after_step(long step, long last) override {
    if (step % every_ == 0 || step == last || run_.windows.steady()) run_.record(step);
  }
  bool wants_stop() const override { return run_.windows.steady(); }

 private:
  DragRun& run_;
  long every_;
};

// The last state (steady, or at end_time) as a VTK snapshot for the wake figure and for
// ParaView: density, pressure relative to the outlet, velocity and vorticity.
void add_final_field(const lbm::Lattice& lat, const LatticeUnits& u, double time, double rho_out, RunOutput& out) {
  std::vector<double> rho;
  vtk::Image im = fluid_image(lat, u, time, &rho);
  vtk::Field pressure{"pressure", 1, std::vector<double>(rho.size())};
  for (std::size_t i = 0; i < rho.size(); ++i) pressure.values[i] = u.pressure_to_phys(d2q9::cs2 * (rho[i] - rho_out));
  im.fields.insert(im.fields.begin() + 1, std::move(pressure));
  out.files.emplace_back("fields/field_0000.vti", vtk::image_data(im));
  out.files.emplace_back("fields/fields.pvd", vtk::collection({{im.time, "field_0000.vti"}}));
}

// The drag run's loop; on several processes the observers on rank 0 read the whole lattice where
// it is gathered (output steps, health checks, the last step) and, after the ramp, the nodes about
// the body that the windows' pressure difference and control surfaces read (a box of 2 radii
// and 4 nodes about the centre), gathered at every step.
void run_drag_loop(DragRun& run, Simulation& sim, std::vector<Observer*> observers, long first, long every_checkpoint) {
  const long steps = run.s.steps, every = run.s.output_every;
  if (!run.solver.distributed()) {
    run_time_loop(sim, first, steps, observers);
    return;
  }
  const Grid& g = run.s.grid;
  const double reach = 2.0 * run.body.radius + 4.0;
  const std::array<int, 2> lo{std::max(0, static_cast<int>(std::floor(run.body.position.x() - reach))),
                              std::max(0, static_cast<int>(std::floor(run.body.position.y() - reach)))};
  const std::array<int, 2> hi{std::min(g.nx, static_cast<int>(std::ceil(run.body.position.x() + reach)) + 1),
                              std::min(g.ny, static_cast<int>(std::ceil(run.body.position.y() + reach)) + 1)};
  bool whole = false;
  const auto gather_at = [&](long step, long last) {
    whole = observers_read_lattice(step, last, every) || (every_checkpoint > 0 && step % every_checkpoint == 0);
    return whole || step > run.windows.ramp_steps;
  };
  const auto gather = [&] {
    if (whole) run.solver.gather_lattice();
    else run.solver.gather_lattice(lo, hi);
  };
  RootObservers on_root(gather, gather_at, std::move(observers), [&] { run.solver.gather_lattice(); });
  run_time_loop(sim, first, steps, {&on_root});
}

json drag_metrics(const DragRun& r, double u_max_lu) {
  const LatticeUnits& u = r.s.units;
  const DragWindows& w = r.windows;
  const ParticleSpec& body = r.c.particles[0];
  json m = json::object();
  m["drag_coefficient"] = w.mean_cd;
  m["lift_coefficient"] = w.mean_cl;
  m["pressure_difference"] = w.mean_dp.extrapolated;
  m["pressure_difference_alt"] = w.mean_dp.alternative;
  m["pressure_difference_at_surface_nodes"] = w.mean_dp.at_surface_nodes;
  // The same coefficients from the momentum balance over two control surfaces (the loads in
  // lattice units, coef per physical force).
  const auto coefficient = [&](double f_lu) { return r.coef * u.force_to_phys(f_lu); };
  m["drag_coefficient_control_surface"] = coefficient(w.mean_cs.near.x());
  m["lift_coefficient_control_surface"] = coefficient(w.mean_cs.near.y());
  m["drag_coefficient_control_surface_far"] = coefficient(w.mean_cs.far.x());
  m["lift_coefficient_control_surface_far"] = coefficient(w.mean_cs.far.y());
  m["drag_coefficient_last_step"] = r.cd;
  m["drag_change_per_convective_time"] = std::isnan(w.last_change) ? json(nullptr) : json(w.last_change);
  m["steady"] = w.steady() ? 1 : 0;
  const double t_end = u.time_to_phys(static_cast<double>(r.steps_done));
  m["steady_time"] = w.steady() ? json(t_end) : json(nullptr);
  m["steady_convective_times"] = w.steady() ? json(t_end / r.t_conv) : json(nullptr);
  m["end_time"] = t_end;
  m["convective_time"] = r.t_conv;
  m["averaging_window"] = u.time_to_phys(static_cast<double>(w.window));
  m["reynolds"] = r.u_mean * body.diameter / r.c.fluid->kinematic_viscosity;
  m["mean_velocity"] = r.u_mean;
  m["cells_per_diameter"] = u.length_to_lu(body.diameter);
  m["inlet_mach"] = u_max_lu / std::sqrt(d2q9::cs2);
  m["inlet_mach_squared"] = u_max_lu * u_max_lu / d2q9::cs2;
  m["max_mach"] = r.max_mach;
  m["ib_max_slip"] = u.velocity_to_phys(r.max_slip);
  m["ib_final_max_slip_over_mean_velocity"] = u.velocity_to_phys(r.solver.diagnostics().max_slip) / r.u_mean;
  m["ib_final_rms_slip_over_mean_velocity"] = u.velocity_to_phys(r.solver.diagnostics().rms_slip) / r.u_mean;
  m["ib_mean_rms_slip"] = u.velocity_to_phys(r.rms_slip_sum / std::max(1L, r.steps_done));
  return m;
}

void check_drag_case(const CaseSpec& c) {
  check_tau(*c.fluid);
  if (c.particles.size() != 1 || !(c.particles[0].fixed || c.particles[0].prescribed))
    throw InputError("particles", "\"cylinder_drag\" needs exactly one particle with \"fixed\": true");
  if (!c.fluid->inlet) throw InputError("fluid.inlet", "\"cylinder_drag\" needs a velocity_inlet side and fluid.inlet");
}

RunOutput run_cylinder_drag(const CaseSpec& c, Progress& progress, const Checkpointing& ckpt) {
  check_drag_case(c);
  const FluidSpec& f = *c.fluid;
  const InletSpec& in = *f.inlet;
  const FluidSetup s = make_fluid_setup(c);
  const LatticeUnits& u = s.units;
  ResumePoint resume;  // the case compared with the checkpoint's before anything is built
  if (ckpt.resume) open_checkpoint(c, ckpt, s.steps, DragRun::section, DragRun::version, resume);
  check_mach(c, u, in.max_velocity, "inlet peak velocity");
  const double u_mean = mean_over_max(in) * in.max_velocity;
  const double t_conv = c.particles[0].diameter / u_mean;  // convective time D / U_mean

  lbm::Lattice lat = make_lattice(s, boundary_spec(c.domain.boundaries));
  lat.initialise_uniform(1.0, 0.0, 0.0);
  const double rho_out = u.density_to_lu(f.outlet_density ? *f.outlet_density : f.density);
  set_outflow(lat, rho_out);
  const double u_max_lu = u.velocity_to_lu(in.max_velocity);
  set_inflow(lat, in, u_max_lu, ramp(0.0, in.ramp_time));
  FixedBody fb = fixed_body_solver(c, u, std::move(lat), in.max_velocity);

  // Coefficients from the hydrodynamic load (per unit depth): c = 2 F / (rho U_mean^2 D).
  const double coef = 2.0 / (f.density * u_mean * u_mean * c.particles[0].diameter);
  const double band = ib::half_width(forcing_options(c).transfer.kernel) - c.ib.retraction;
  DragRun run{c, s, fb.solver, fb.spec, coef, band, u_mean, t_conv, drag_windows(c, s, t_conv)};
  run.out.series.columns = {"t",    "x_0",  "y_0", "u_0", "v_0", "omega_0", "fx_0", "fy_0", "drag_coefficient",
                            "lift_coefficient", "pressure_difference", "ib_max_slip", "inflow_factor"};
  resume_or_start(ckpt, resume, [&](Reader& in) { run.load(in, s.steps); }, [&] { run.record(0); });

  if (parallel::size() > 1)
    fb.solver.distribute(case_decomposition(s.grid, c.run.decomposition), parallel::rank(), c.run.halo_overlap);
  HeldBodiesSimulation sim(fb.solver, u, [&](long step) {
    const double factor = ramp(u.time_to_phys(static_cast<double>(step)), in.ramp_time);
    if (step <= run.windows.ramp_steps + 1) {
      set_inflow(fb.solver.lattice(), in, u_max_lu, factor);
      fb.solver.boundary_values_changed();
    }
  });
  EachStep loads([&](long step) { run.after_step(step); });
  LatticeHealth health(fb.solver.lattice(), u, c.run.mach_limit,
                       [&] { run.max_mach = std::max(run.max_mach, lattice_mach(fb.solver.lattice())); });
  EachStep windows([&](long step) { run.average(step); });
  DragRows rows(run, s.output_every);
  StopAtStep stop_hook;
  const long every_checkpoint = checkpoint_every(ckpt, u);
  Checkpointer checkpoints([&](long step) { run.save(ckpt.file, step); }, ckpt.file, every_checkpoint, u);
  ProgressObserver shown(progress, sim);
  const auto loop_start = std::chrono::steady_clock::now();
  run_drag_loop(run, sim, {&loads, &health, &windows, &rows, &stop_hook, &checkpoints, &shown}, resume.step + 1,
                every_checkpoint);
  const double loop_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
  fb.solver.gather_lattice();  // on blocks, the whole state for the final field (collective)
  if (fb.solver.distributed()) add_block_performance(*fb.solver.blocks(), run.out.summary["performance"]);
  add_final_field(fb.solver.lattice(), u, u.time_to_phys(static_cast<double>(run.steps_done)), rho_out, run.out);

  json& sum = run.out.summary;
  sum["lattice"] = lattice_summary(s, run.steps_done);
  sum["lattice"].update(ib_summary(c));
  sum["particles"] = json::array({particle_summary(u, c.particles[0], fb.spec.markers)});
  sum["contacts"] = json::array();
  const coupling::Timings& tm = fb.solver.timings();
  sum["timing"] = {{"loop_seconds", loop_seconds},
                   {"lattice_share", loop_seconds > 0 ? tm.lattice / loop_seconds : 0.0},
                   {"ib_share", loop_seconds > 0 ? tm.ib / loop_seconds : 0.0}};
  sum["metrics"] = drag_metrics(run, u_max_lu);
  sum["warnings"] = json::array();
  return std::move(run.out);
}

// ---------------------------------------------------------------------------------------------
// B3: circular Couette flow between two immersed circles.

// Where the two circles act hydrodynamically (BENCHMARKS.md B5). Beyond the kernel's reach from
// both circles the steady flow is the unforced Couette solution u_theta = A r + B / r of circles
// at the effective radii R1', R2', whatever the interface does: fit A and B to the nodes there
// (least squares), then u_theta(R1') = omega1 R1' and u_theta(R2') = omega2 R2' give
// R1'^2 = B / (omega1 - A) and R2'^2 = B / (omega2 - A). The torque on the inner circle,
// -4 pi rho nu B, gives B independently: R1' again from it and the fitted A.
struct EffectiveRadii {
  double inner_shift = NAN;         // (R1' - R1) / dx from the profile
  double inner_shift_torque = NAN;  // (R1' - R1) / dx from the torque and the fitted A
  double outer_shift = NAN;         // (R2 - R2') / dx from the profile
  int nodes = 0;
};

EffectiveRadii effective_radii(const lbm::Lattice& lat, const LatticeUnits& u, const analytic::CircularCouette& exact,
                               const Vec2& centre, double support, double torque, double dynamic_viscosity) {
  const Grid& g = lat.grid();
  std::vector<std::array<double, 2>> rows;
  std::vector<double> rhs;
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x) {
      const Vec2 d(u.length_to_phys(Grid::node_position(x)) - centre.x(),
                   u.length_to_phys(Grid::node_position(y)) - centre.y());
      const double r = d.norm();
      if (r <= exact.r1 + support || r >= exact.r2 - support) continue;
      const Vec2 v = lat.velocity(x, y);
      rows.push_back({r, 1.0 / r});
      rhs.push_back(u.velocity_to_phys((-v.x() * d.y() + v.y() * d.x()) / r));
    }
  EffectiveRadii e;
  e.nodes = static_cast<int>(rows.size());
  if (e.nodes < 2) return e;
  Eigen::MatrixXd a(e.nodes, 2);
  Eigen::VectorXd b(e.nodes);
  for (int i = 0; i < e.nodes; ++i) {
    a(i, 0) = rows[i][0];
    a(i, 1) = rows[i][1];
    b(i) = rhs[i];
  }
  const Eigen::Vector2d ab = a.colPivHouseholderQr().solve(b);
  const double dx = u.dx();
  auto radius = [](double bb, double omega, double aa) { return std::sqrt(bb / (omega - aa)); };
  e.inner_shift = (radius(ab(1), exact.omega1, ab(0)) - exact.r1) / dx;
  e.outer_shift = (exact.r2 - radius(ab(1), exact.omega2, ab(0))) / dx;
  const double b_torque = -torque / (4.0 * std::numbers::pi * dynamic_viscosity);
  e.inner_shift_torque = (radius(b_torque, exact.omega1, ab(0)) - exact.r1) / dx;
  return e;
}

struct CouetteCircles {
  const ParticleSpec& inner;
  const ParticleSpec& outer;
  bool first_inner;  // particles.0 is the inner circle
};

CouetteCircles check_couette_case(const CaseSpec& c) {
  check_tau(*c.fluid);
  if (c.particles.size() != 2)
    throw InputError("particles", "\"circular_couette\" needs exactly two particles: the inner and the outer circle");
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& p = c.particles[i];
    const std::string key = "particles." + std::to_string(i);
    if (!(p.fixed || p.prescribed)) throw InputError(key + ".fixed", "both circles must be fixed or prescribed");
    if (p.velocity.norm() != 0.0) throw InputError(key + ".velocity", "must be [0, 0]: the circles only turn");
  }
  const bool first_inner = c.particles[0].diameter < c.particles[1].diameter;
  CouetteCircles cc{c.particles[first_inner ? 0 : 1], c.particles[first_inner ? 1 : 0], first_inner};
  if ((cc.inner.position - cc.outer.position).norm() > 1e-9 * cc.outer.diameter)
    throw InputError("particles.1.position", "the two circles must be concentric");
  if (cc.inner.diameter >= cc.outer.diameter)
    throw InputError("particles.1.diameter", "the circles must have different diameters");
  return cc;
}

// Markers held in the lattice (their velocities given), forced on the nodes of a box about them,
// and the force density handed to the lattice (METHOD.md §5 steps 1-2).
struct HeldMarkers {
  ib::Markers markers;
  ib::DirectForcing forcing;
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;  // the nodes the forcing can read or write
  std::vector<double> rho, ux, uy, fx, fy;
  ib::ForcingResult last;
  parallel::RunBuffers exchange;  // apply() on blocks

  HeldMarkers(const CaseSpec& c, const Grid& g) : forcing(g, forcing_options(c)) {
    const std::size_t n = g.cells();
    rho.assign(n, 1.0);
    ux.assign(n, 0.0);
    uy.assign(n, 0.0);
    fx.assign(n, 0.0);
    fy.assign(n, 0.0);
  }

  // The box: a circle of `radius` about `centre` (lattice units) plus the kernel's reach.
  void cover(const Grid& g, const Vec2& centre, double radius) {
    const double reach = radius + std::ceil(ib::half_width(forcing.options().transfer.kernel)) + 2;
    x0 = std::max(0, static_cast<int>(std::floor(centre.x() - reach)));
    x1 = std::min(g.nx - 1, static_cast<int>(std::ceil(centre.x() + reach)));
    y0 = std::max(0, static_cast<int>(std::floor(centre.y() - reach)));
    y1 = std::min(g.ny - 1, static_cast<int>(std::ceil(centre.y() + reach)));
  }
  // rho and u^nof on the box from the blocks (apply()).
  void read_blocks(const parallel::BlockLattice<lbm::Lattice>& blocks, const Grid& g);

  // The forcing, the fluid read from `L`, or on several processes from `blocks` (their own nodes
  // of the box, gathered on every rank; collective); the force into L's force density.
  void apply(lbm::Lattice& L, const parallel::BlockLattice<lbm::Lattice>* blocks = nullptr) {
    const Grid& g = L.grid();
    L.clear_force_density();
    if (blocks) read_blocks(*blocks, g);
    else
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const std::size_t i = g.index(x, y);
          rho[i] = L.density(x, y);
          const Vec2 v = L.unforced_velocity(x, y);
          ux[i] = v.x();
          uy[i] = v.y();
        }
    last = forcing.apply(markers, rho, ux, uy, fx, fy);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const std::size_t i = g.index(x, y);
        if (fx[i] != 0.0 || fy[i] != 0.0) L.add_force_density(x, y, fx[i], fy[i]);
        fx[i] = fy[i] = 0.0;
      }
  }
};

void HeldMarkers::read_blocks(const parallel::BlockLattice<lbm::Lattice>& blocks, const Grid& g) {
  const lbm::Lattice& b = blocks.block();
  const auto extent = [&](std::size_t k) {
    const int y = y0 + static_cast<int>(k);
    return parallel::RunExtent{y, 0, x0, x1, g.index(x0, y)};
  };
  const auto compute = [&b](int ly, int, int lx0, int width, double* out) {
    for (int i = 0; i < width; ++i) {
      out[i] = b.density(lx0 + i, ly);
      const Vec2 v = b.unforced_velocity(lx0 + i, ly);
      out[width + i] = v.x();
      out[2 * width + i] = v.y();
    }
  };
  const auto store = [this](std::size_t e, int width, const double* m) {
    const auto at = static_cast<std::ptrdiff_t>(e);
    std::copy(m, m + width, rho.begin() + at);
    std::copy(m + width, m + 2 * width, ux.begin() + at);
    std::copy(m + 2 * width, m + 3 * width, uy.begin() + at);
  };
  parallel::all_gather_runs(blocks, static_cast<std::size_t>(y1 - y0 + 1), 3, extent, compute, store, exchange);
}

// The markers of both circles, forced together (so that multi-direct forcing corrects them
// together).
struct CouetteForcing : HeldMarkers {
  int n_inner = 0, n_outer = 0;

  CouetteForcing(const CaseSpec& c, const CouetteCircles& cc, const LatticeUnits& u, const Grid& g)
      : HeldMarkers(c, g) {
    const Vec2 centre(u.length_to_lu(cc.inner.position.x()), u.length_to_lu(cc.inner.position.y()));
    n_inner = marker_count(cc.inner, u, cc.first_inner ? 0 : 1);
    n_outer = marker_count(cc.outer, u, cc.first_inner ? 1 : 0);
    ib::RigidMotion mi, mo;
    mi.position = mo.position = centre;
    mi.angular_velocity = u.angular_velocity_to_lu(cc.inner.angular_velocity);
    mo.angular_velocity = u.angular_velocity_to_lu(cc.outer.angular_velocity);
    // A retraction moves each circle of markers into its solid: the inner one inwards, the outer
    // one (whose solid lies outside it) outwards.
    ib::add_disk_markers(markers, 0, u.length_to_lu(cc.inner.diameter / 2) - c.ib.retraction, n_inner, mi);
    ib::add_disk_markers(markers, 1, u.length_to_lu(cc.outer.diameter / 2) + c.ib.retraction, n_outer, mo);
    cover(g, centre, u.length_to_lu(cc.outer.diameter / 2));
  }
};

// Errors of the velocity field against u_theta = A r + B / r over the nodes of the gap
// r1 <= r <= r2 ("gap"), and over the nodes more than the kernel's reach from either circle
// ("core", where the diffuse interface does not act directly).
struct GapErrors {
  double l2 = 0.0, linf = 0.0, l2_core = 0.0;
};

GapErrors gap_errors(const lbm::Lattice& lat, const LatticeUnits& u, const analytic::CircularCouette& exact,
                     const Vec2& centre, double support, double u_wall) {
  const Grid& g = lat.grid();
  GapErrors e;
  double num = 0, den = 0, num_c = 0, den_c = 0;
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x) {
      const Vec2 d(u.length_to_phys(Grid::node_position(x)) - centre.x(),
                   u.length_to_phys(Grid::node_position(y)) - centre.y());
      const double r = d.norm();
      if (r < exact.r1 || r > exact.r2) continue;
      const Vec2 ex = exact.velocity(d);
      const Vec2 v = lat.velocity(x, y);
      const Vec2 err = Vec2(u.velocity_to_phys(v.x()), u.velocity_to_phys(v.y())) - ex;
      num += err.squaredNorm();
      den += ex.squaredNorm();
      e.linf = std::max(e.linf, err.norm());
      if (r > exact.r1 + support && r < exact.r2 - support) {
        num_c += err.squaredNorm();
        den_c += ex.squaredNorm();
      }
    }
  e.l2 = den > 0 ? std::sqrt(num / den) : NAN;
  e.l2_core = den_c > 0 ? std::sqrt(num_c / den_c) : NAN;
  e.linf /= u_wall;
  return e;
}

// Azimuthal profile: node values binned by radius (bins one lattice spacing wide); abs_error is
// the bin's mean of |u_theta - u_theta_exact(r)| node by node (the error across the gap, where
// the band of the kernel's support next to each circle shows as the O(h) part).
std::string azimuthal_profile_csv(const CaseSpec& c, const lbm::Lattice& lat, const LatticeUnits& u,
                                  const analytic::CircularCouette& exact, const Vec2& centre) {
  const Grid& g = lat.grid();
  const double r_max = std::min({centre.x(), c.domain.width - centre.x(), centre.y(), c.domain.height - centre.y()});
  const int bins = std::max(1, static_cast<int>(std::floor(r_max / u.dx())));
  std::vector<double> sum_r(bins, 0.0), sum_u(bins, 0.0), sum_err(bins, 0.0);
  std::vector<int> count(bins, 0);
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x) {
      const Vec2 d(u.length_to_phys(Grid::node_position(x)) - centre.x(),
                   u.length_to_phys(Grid::node_position(y)) - centre.y());
      const double r = d.norm();
      const int k = static_cast<int>(r / u.dx());
      if (k >= bins || r == 0.0) continue;
      const Vec2 v = lat.velocity(x, y);
      const double u_theta = u.velocity_to_phys(-v.x() * d.y() / r + v.y() * d.x() / r);
      sum_r[k] += r;
      sum_u[k] += u_theta;
      sum_err[k] += std::abs(u_theta - exact.azimuthal_velocity(r));
      ++count[k];
    }
  std::string csv = "r,u_theta,u_theta_exact,nodes,abs_error\n";
  for (int k = 0; k < bins; ++k) {
    if (!count[k]) continue;
    const double r = sum_r[k] / count[k];
    char line[200];
    std::snprintf(line, sizeof line, "%.9g,%.9g,%.9g,%d,%.9g\n", r, sum_u[k] / count[k], exact.azimuthal_velocity(r),
                  count[k], sum_err[k] / count[k]);
    csv += line;
  }
  return csv;
}

struct CouetteResult {
  GapErrors errors;
  EffectiveRadii radii;
  double change = NAN, torque = NAN, slip_scale = 1.0, u_wall = 0.0, support = 0.0;
};

json couette_metrics(const CaseSpec& c, const lbm::Lattice& lat, const LatticeUnits& u,
                     const analytic::CircularCouette& exact, const CouetteForcing& fc, const CouetteResult& r) {
  const FluidSpec& f = *c.fluid;
  json m = json::object();
  m["l2_error_velocity"] = r.errors.l2;
  m["l2_error_velocity_core"] = r.errors.l2_core;
  m["max_error_velocity_over_wall_speed"] = r.errors.linf;
  m["l2_error_change_last_tenth"] = r.change;
  m["ib_max_slip_over_wall_speed"] = fc.last.max_slip / r.slip_scale;
  m["ib_rms_slip_over_wall_speed"] = fc.last.rms_slip / r.slip_scale;
  m["inner_torque"] = r.torque;
  m["inner_torque_analytic"] = exact.inner_torque(f.density, f.kinematic_viscosity);
  // Hydrodynamic radii of the two circles (lattice spacings beyond the true surface, > 0 when a
  // circle acts larger than it is, i.e. reaches further into the gap).
  m["effective_radius_shift_inner"] = r.radii.inner_shift;
  m["effective_radius_shift_inner_torque"] = r.radii.inner_shift_torque;
  m["effective_radius_shift_outer"] = r.radii.outer_shift;
  m["profile_fit_nodes"] = r.radii.nodes;
  m["gap_cells"] = u.length_to_lu(exact.r2 - exact.r1);
  // The bands of the gap within the kernel's support of either circle, which l2_error_velocity_core
  // leaves out (the shading of the error-across-the-gap figure).
  m["support_band_inner"] = {exact.r1, exact.r1 + r.support};
  m["support_band_outer"] = {exact.r2 - r.support, exact.r2};
  m["reynolds"] = r.u_wall * (exact.r2 - exact.r1) / f.kinematic_viscosity;
  m["max_mach"] = lattice_mach(lat);
  return m;
}

RunOutput run_circular_couette(const CaseSpec& c, Progress& progress, const Checkpointing& checkpoints) {
  const CouetteCircles cc = check_couette_case(c);
  const ParticleSpec& inner = cc.inner;
  const ParticleSpec& outer = cc.outer;
  const FluidSpec& f = *c.fluid;
  const FluidSetup s = make_fluid_setup(c);
  const LatticeUnits& u = s.units;
  const analytic::CircularCouette exact{inner.diameter / 2, outer.diameter / 2, inner.angular_velocity,
                                        outer.angular_velocity};
  CouetteResult res;
  res.u_wall = std::max(std::abs(inner.angular_velocity) * inner.diameter / 2,
                        std::abs(outer.angular_velocity) * outer.diameter / 2);
  check_mach(c, u, res.u_wall, "cylinder surface velocity");
  if (!(res.u_wall > 0.0)) throw InputError("particles.0.angular_velocity", "one of the circles must turn (non-zero)");

  lbm::Lattice lat = make_lattice(s, boundary_spec(c.domain.boundaries));
  lat.initialise_uniform(1.0, 0.0, 0.0);
  set_outflow(lat, u.density_to_lu(f.outlet_density ? *f.outlet_density : f.density));
  if (f.inlet) set_inflow(lat, *f.inlet, u.velocity_to_lu(f.inlet->max_velocity), 1.0);
  CouetteForcing fc(c, cc, u, s.grid);
  const double support = u.length_to_phys(ib::half_width(fc.forcing.options().transfer.kernel));
  res.support = support;

  RunOutput out;
  out.series.columns = {"t", "l2_error_velocity", "ib_max_slip", "ib_rms_slip", "inner_torque"};
  res.slip_scale = u.velocity_to_lu(res.u_wall);
  // The fluid's torque on the inner circle: minus the markers' torque on the fluid (steady, so
  // the rate of the enclosed fluid's angular momentum is zero).
  auto torque_on_inner = [&]() {
    const int owner = 0;
    return owner < static_cast<int>(fc.last.torque_on_fluid.size()) ? -u.torque_to_phys(fc.last.torque_on_fluid[owner])
                                                                    : NAN;
  };
  auto record = [&](long step) {
    const GapErrors e = gap_errors(lat, u, exact, inner.position, support, res.u_wall);
    out.series.rows.push_back({u.time_to_phys(static_cast<double>(step)), e.l2, fc.last.max_slip / res.slip_scale,
                               fc.last.rms_slip / res.slip_scale, torque_on_inner()});
  };
  // The rows of the output steps but the first and the last, each with the velocity of its state's
  // own IB force, as the markers see it; the last one after the loop.
  auto row = [&](long step) {
    if (step == 0 || step == s.steps) return;
    fc.apply(lat);
    record(step);
  };
  run_lattice_loop(
      c, s, lat, progress, row, out, [&](long, const auto* blocks) { fc.apply(lat, blocks); },
      LoopState{&checkpoints, {}, {}});
  // Final state: force once more without stepping, so that the measured velocity
  // (sum e_i f_i + f / 2) / rho carries the IB force of the populations it is computed from.
  fc.apply(lat);
  record(s.steps);
  res.errors = gap_errors(lat, u, exact, inner.position, support, res.u_wall);
  out.files.emplace_back("profile.csv", azimuthal_profile_csv(c, lat, u, exact, inner.position));
  res.torque = torque_on_inner();
  res.radii = effective_radii(lat, u, exact, inner.position, support, res.torque, f.density * f.kinematic_viscosity);
  // Transient left at the end: change of the L2 error over the last tenth of the run.
  res.change = change_over_last_tenth(out.series.rows, 1);

  json& sum = out.summary;
  sum["lattice"] = lattice_summary(s, s.steps);
  sum["lattice"].update(ib_summary(c));
  sum["particles"] = json::array({particle_summary(u, c.particles[0], cc.first_inner ? fc.n_inner : fc.n_outer),
                                  particle_summary(u, c.particles[1], cc.first_inner ? fc.n_outer : fc.n_inner)});
  sum["contacts"] = json::array();
  sum["metrics"] = couette_metrics(c, lat, u, exact, fc, res);
  sum["metrics"]["end_time"] = u.time_to_phys(static_cast<double>(s.steps));
  return out;
}

// ---------------------------------------------------------------------------------------------
// S3 in the plane: a disk held at the distance h of its centre from the wall y = 0 while its
// markers move towards the wall at U, until steady (the quasi-static approach, as S3's sphere).
// Its drag per unit depth over mu U; with contact.lubrication the correction of the cylinder's
// film (solver/dem/lubrication.hpp) is added, as the DEM adds it to a moving disk's load.  No
// analytic answer: the benchmark judges it against the same case at a finer lattice.

double check_disk_wall_case(const CaseSpec& c) {
  check_tau(*c.fluid);
  if (c.particles.size() != 1 || !c.particles[0].prescribed)
    throw InputError("particles", "\"disk_wall\" needs exactly one particle with \"prescribed\": true");
  const ParticleSpec& p = c.particles[0];
  if (p.velocity.x() != 0.0 || !(p.velocity.y() < 0.0) || p.angular_velocity != 0.0)
    throw InputError("particles.0.velocity", "\"disk_wall\" moves the disk towards the wall y = 0: give [0, < 0] and no "
                                             "angular velocity");
  if (c.domain.boundaries.bottom != "wall")
    throw InputError("domain.boundaries.bottom", "\"disk_wall\" needs the wall y = 0 (bottom: wall)");
  if (!(p.position.y() > p.diameter / 2))
    throw InputError("particles.0.position", "the disk must lie above the wall y = 0 (y > diameter / 2)");
  return -p.velocity.y();
}

RunOutput run_disk_wall(const CaseSpec& c, Progress& progress, const Checkpointing& checkpoints) {
  const double speed = check_disk_wall_case(c);
  const ParticleSpec& p = c.particles[0];
  const FluidSetup s = make_fluid_setup(c);
  const LatticeUnits& u = s.units;
  check_mach(c, u, speed, "disk speed");
  lbm::Lattice lat = make_lattice(s, boundary_spec(c.domain.boundaries));
  lat.initialise_uniform(1.0, 0.0, 0.0);
  const double a = u.length_to_lu(p.diameter / 2), U = u.velocity_to_lu(speed);
  ib::RigidMotion body;
  body.position = Vec2(u.length_to_lu(p.position.x()), u.length_to_lu(p.position.y()));
  body.velocity = Vec2(0.0, -U);
  HeldMarkers held(c, s.grid);
  const int count = marker_count(p, u, 0);
  ib::add_disk_markers(held.markers, 0, a - c.ib.retraction, count, body);
  held.cover(s.grid, body.position, a);
  const double scale = u.viscosity_lu() * U;  // mu U per unit depth, rho_f = 1 on the lattice
  const double gap = body.position.y() - a;
  const double correction = -dem::lubrication_force(lattice_lubrication(c.contact, u), 2, a, gap, U) / scale;
  auto resolved = [&] { return held.last.force_on_fluid.empty() ? 0.0 : -held.last.force_on_fluid[0].y() / scale; };

  RunOutput out;
  out.series.columns = {"t", "drag_resolved", "ib_max_slip"};
  auto record = [&](long step) {
    out.series.rows.push_back({u.time_to_phys(static_cast<double>(step)), resolved(), held.last.max_slip / U});
  };
  run_lattice_loop(
      c, s, lat, progress, record, out, [&](long, const auto* blocks) { held.apply(lat, blocks); },
      LoopState{&checkpoints, {}, {}});
  json m = json::object();
  m["h_over_a"] = body.position.y() / a;
  m["gap_cells"] = gap;
  m["drag"] = resolved() + correction;
  m["drag_resolved"] = resolved();
  m["drag_correction"] = correction;
  m["lubrication"] = c.contact.lubrication;
  m["drag_change_last_tenth"] = change_over_last_tenth(out.series.rows, 1);
  m["radius_cells"] = a;
  m["markers"] = count;
  m["reynolds"] = speed * p.diameter / c.fluid->kinematic_viscosity;
  m["ib_max_slip_over_speed"] = held.last.max_slip / U;
  m["end_time"] = u.time_to_phys(static_cast<double>(s.steps));
  out.summary["lattice"].update(ib_summary(c));
  out.summary["particles"] = json::array({particle_summary(u, p, count)});
  out.summary["metrics"] = m;
  return out;
}

}  // namespace

RunOutput run_obstacle(const CaseSpec& c, Progress& progress, const Checkpointing& checkpoints) {
  if (c.has_analysis("cylinder_drag")) return run_cylinder_drag(c, progress, checkpoints);
  if (c.has_analysis("circular_couette")) return run_circular_couette(c, progress, checkpoints);
  if (c.has_analysis("periodic_array")) return run_periodic_array(c, progress, checkpoints);
  if (c.has_analysis("disk_wall")) return run_disk_wall(c, progress, checkpoints);
  throw InputError("run.analysis", "\"" + (c.analysis.empty() ? std::string("none") : c.analysis.front()) + "\" is not a fixed-body flow");
}

}  // namespace ibdem
