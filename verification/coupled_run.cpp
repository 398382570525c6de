// Coupled runs: fluid with immersed disks (METHOD.md §5, paper §2.5). The case's physical
// inputs are converted once through LatticeUnits; solver/coupling does the step in lattice
// units; everything written out is converted back.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <set>

#include "solver/coupling/coupled_solver.hpp"
#include "solver/dem/contact_model.hpp"
#include "solver/ib/solid_fraction.hpp"
#include "solver/lbm/lattice.hpp"
#include "verification/errors.hpp"
#include "verification/fluid_setup.hpp"
#include "verification/progress.hpp"
#include "verification/runner.hpp"
#include "verification/vtk.hpp"

namespace ibdem {

namespace {

using Clock = std::chrono::steady_clock;

// Marker spacing pi D / N_L in lattice spacings: the usual rule is about one spacing; far below
// it markers crowd the same nodes (the forcing system becomes ill conditioned), far above it
// fluid leaks between markers (METHOD.md §2).
constexpr double spacing_warn_lo = 0.5, spacing_warn_hi = 2.0;
constexpr double spacing_refuse_lo = 0.25, spacing_refuse_hi = 4.0;
// BGK relaxation times accepted for coupled runs: below 0.51 BGK is at the edge of stability
// for the particle Reynolds numbers of these cases; above 2 the viscosity-dependent wall slip
// of halfway bounce-back and of the diffuse direct forcing (both grow with tau) dominate.
constexpr double tau_lo = 0.51, tau_hi = 2.0;

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Settling speed scale of a disk from a drag balance with C_D = 1 per unit depth:
// (rho_p - rho_f) pi D^2/4 g = 1/2 rho_f U^2 D  ->  U = sqrt(pi/2 |rho_p/rho_f - 1| g D).
// At the Reynolds numbers of these cases C_D exceeds 1, so this errs high (a safe Mach bound).
double settling_speed_estimate(double density_ratio, double gravity, double diameter) {
  return std::sqrt(0.5 * std::numbers::pi * std::abs(density_ratio - 1.0) * gravity * diameter);
}

// The settling speed once it has levelled off (INTERFACE.md "terminal_velocity").  The speed
// of a disk resolved by a few tens of spacings fluctuates by about a per cent as it crosses the
// grid, so it is first smoothed by a centred moving average over `window` (5 % of the run: many
// grid-crossing periods, short against the approach to the terminal speed).  The terminal
// velocity is the peak of the smoothed speed, accepted only on a plateau: the smoothed speed
// stays within `band` of its peak for at least `min_fraction` of the time it took to get there,
// and either falls away before the end (the bottom wall) or is still level at the end.
struct Terminal {
  std::optional<double> speed;
  double t_peak = 0.0;
  double plateau_start = 0.0, plateau_end = 0.0;
  double plateau_mean = 0.0;
};

Terminal terminal_speed(const std::vector<double>& t, const std::vector<double>& s, double band = 0.01,
                        double min_fraction = 0.2) {
  Terminal r;
  const std::size_t n = s.size();
  if (n < 5) return r;
  const double window = 0.05 * (t.back() - t.front());
  const double dt = (t.back() - t.front()) / static_cast<double>(n - 1);
  const std::size_t half = std::max<std::size_t>(1, static_cast<std::size_t>(0.5 * window / dt));
  std::vector<double> prefix(n + 1, 0.0), sm(n);
  for (std::size_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + s[i];
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = i >= half ? i - half : 0, hi = std::min(n - 1, i + half);
    sm[i] = (prefix[hi + 1] - prefix[lo]) / static_cast<double>(hi - lo + 1);
  }
  const std::size_t k = static_cast<std::size_t>(std::max_element(sm.begin(), sm.end()) - sm.begin());
  const double peak = sm[k];
  if (!(peak > 0.0)) return r;
  std::size_t a = k, b = k;
  while (a > 0 && sm[a - 1] >= (1.0 - band) * peak) --a;
  while (b + 1 < n && sm[b + 1] >= (1.0 - band) * peak) ++b;
  r.t_peak = t[k];
  r.plateau_start = t[a];
  r.plateau_end = t[b];
  r.plateau_mean = (prefix[b + 1] - prefix[a]) / static_cast<double>(b - a + 1);
  const bool long_enough = t[b] - t[a] >= min_fraction * (t[a] - t.front());
  // Still level at the end: the smoothed speed changed by less than band / 4 over the last window.
  const std::size_t back = std::min(n - 1, 2 * half);
  const bool level_at_end = b + 1 < n || std::abs(sm[n - 1] - sm[n - 1 - back]) < 0.25 * band * peak;
  if (long_enough && level_at_end) r.speed = peak;
  return r;
}

json number_or_null(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json body_id(int b) { return dem::is_wall(b) ? json(dem::body_name(b)) : json(b); }

}  // namespace

RunOutput run_coupled(const CaseSpec& c, Progress& progress) {
  const FluidSpec& f = *c.fluid;
  if (f.tau < tau_lo || f.tau > tau_hi)
    throw InputError("fluid.tau", "is " + fmt(f.tau) + ", allowed [" + fmt(tau_lo) + ", " + fmt(tau_hi) +
                                      "] for cases with particles");
  if (f.initial != "rest") throw InputError("fluid.initial", "must be \"rest\" for cases with particles");
  const FluidSetup s = make_fluid_setup(c);
  const LatticeUnits& u = s.units;
  const Grid& g = s.grid;
  std::vector<std::string> warnings;

  // Velocity scale for the Mach check: settling estimate plus any initial motion.
  const double g_mag = c.gravity.norm();
  double u_scale = 0.0;
  for (const auto& p : c.particles) {
    const double ratio = *p.density / f.density;
    u_scale = std::max(u_scale, settling_speed_estimate(ratio, g_mag, p.diameter));
    u_scale = std::max(u_scale, p.velocity.norm() + std::abs(p.angular_velocity) * p.diameter / 2);
  }
  check_mach(c, u, u_scale, "particle velocity scale (settling estimate or initial motion)");

  // Markers.
  std::vector<int> markers(c.particles.size());
  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    const auto& p = c.particles[i];
    const double d_lu = u.length_to_lu(p.diameter);
    if (d_lu < 2.0)
      throw InputError("particles." + std::to_string(i) + ".diameter",
                       "is " + fmt(d_lu) + " lattice spacings, allowed >= 2 (refine domain.cells_across_width)");
    markers[i] = p.markers > 0 ? p.markers : std::max(3, static_cast<int>(std::lround(std::numbers::pi * d_lu)));
    const double spacing = std::numbers::pi * d_lu / markers[i];
    const std::string key = "particles." + std::to_string(i) + ".markers";
    if (spacing < spacing_refuse_lo || spacing > spacing_refuse_hi)
      throw InputError(key, "gives a marker spacing of " + fmt(spacing) + " lattice spacings, allowed [" +
                                fmt(spacing_refuse_lo) + ", " + fmt(spacing_refuse_hi) + "] (pi D / N_L = " +
                                fmt(std::numbers::pi * d_lu) + " / N_L)");
    if (spacing < spacing_warn_lo || spacing > spacing_warn_hi)
      warnings.push_back(key + " = " + std::to_string(markers[i]) + " gives a marker spacing of " + fmt(spacing) +
                         " lattice spacings, outside the recommended " + fmt(spacing_warn_lo) + "-" +
                         fmt(spacing_warn_hi));
  }

  // Lattice.
  lbm::Lattice lat(g, f.tau, lbm::BoundarySpec::from_grid(g));
  lat.set_kernel(f.collision == "reference" ? lbm::StepKernel::reference : lbm::StepKernel::fused);
  lat.initialise_uniform(1.0, 0.0, 0.0);
  lat.set_body_force_density(u.acceleration_to_lu(f.body_force.x()), u.acceleration_to_lu(f.body_force.y()));

  // Contact model in lattice units.
  dem::ContactParameters cp;
  cp.delta_max_over_radius = c.contact.delta_max_over_radius;
  cp.restitution = c.contact.restitution;
  cp.friction = c.contact.friction;
  const double u0_phys = c.contact.impact_velocity ? *c.contact.impact_velocity : u_scale;
  if (!c.contact.impact_velocity) {
    if (!(u0_phys > 0.0))
      throw InputError("contact.impact_velocity",
                       "\"auto\" needs gravity and a density different from the fluid's; give a value > 0");
  }
  cp.impact_velocity = u.velocity_to_lu(u0_phys);
  cp.tangential_stiffness_ratio = c.contact.tangential_stiffness_ratio;
  cp.tangential_damping = u.rate_to_lu(c.contact.tangential_damping);
  std::optional<dem::ContactModel> model;
  try {
    model.emplace(cp);
  } catch (const dem::ParameterError& e) {
    throw InputError(e.key(), "is " + fmt(e.value()) + " (in lattice units), allowed " + e.allowed());
  }
  for (const auto& w : model->warnings()) warnings.push_back(w);
  dem::Box box;
  box.width = g.nx;
  box.height = g.ny;
  box.periodic_x = g.periodic_x;
  box.periodic_y = g.periodic_y;
  box.wall_left = box.wall_right = !g.periodic_x;
  box.wall_bottom = box.wall_top = !g.periodic_y;

  coupling::CouplingOptions opt;
  try {
    opt.forcing.transfer.kernel = ib::parse_kernel(c.ib.kernel);
  } catch (const std::invalid_argument& e) {
    throw InputError("ib.kernel", e.what());
  }
  opt.forcing.transfer.walls = c.ib.walls == "truncate" ? ib::WallTreatment::Truncate : ib::WallTreatment::Renormalise;
  opt.forcing.iterations = c.ib.iterations;
  opt.gravity = Vec2(u.acceleration_to_lu(c.gravity.x()), u.acceleration_to_lu(c.gravity.y()));
  opt.steps_per_contact = c.run.steps_per_contact;

  coupling::CoupledSolver solver(std::move(lat), dem::System(*model, box), opt);
  for (std::size_t i = 0; i < c.particles.size(); ++i) {
    const auto& p = c.particles[i];
    coupling::BodySpec b;
    b.position = Vec2(u.length_to_lu(p.position.x()), u.length_to_lu(p.position.y()));
    b.velocity = Vec2(u.velocity_to_lu(p.velocity.x()), u.velocity_to_lu(p.velocity.y()));
    b.angular_velocity = u.angular_velocity_to_lu(p.angular_velocity);
    b.radius = u.length_to_lu(p.diameter / 2);
    b.density = *p.density / f.density;
    b.markers = markers[i];
    b.motion = p.fixed ? coupling::Motion::fixed : p.prescribed ? coupling::Motion::prescribed : coupling::Motion::free;
    solver.add_body(b);
  }
  for (const auto& w : warnings) std::cerr << "ibdem: warning: " << w << "\n";

  const int np = solver.bodies();
  const dem::Particles& P = solver.dem().particles();

  // Contact pairs that get an overlap column: every particle pair and every particle-wall pair.
  std::vector<std::pair<int, int>> pairs;
  for (int a = 0; a < np; ++a) {
    for (int b = a + 1; b < np; ++b) pairs.emplace_back(a, b);
    for (dem::Wall w : {dem::Wall::left, dem::Wall::right, dem::Wall::bottom, dem::Wall::top})
      if (box.has_wall(w)) pairs.emplace_back(a, dem::wall_body(w));
  }

  RunOutput out;
  out.series.columns = {"t"};
  for (int a = 0; a < np; ++a)
    for (const char* col : {"x", "y", "u", "v", "omega", "fx", "fy"})
      out.series.columns.push_back(std::string(col) + "_" + std::to_string(a));
  for (const auto& [a, b] : pairs) out.series.columns.push_back("overlap_" + std::to_string(a) + "_" + dem::body_name(b));
  out.series.columns.push_back("ib_max_slip");

  auto record = [&](long step) {
    std::vector<double> row{u.time_to_phys(static_cast<double>(step))};
    for (int a = 0; a < np; ++a) {
      const auto& h = solver.loads()[a];
      row.insert(row.end(), {u.length_to_phys(P.x[a]), u.length_to_phys(P.y[a]), u.velocity_to_phys(P.u[a]),
                             u.velocity_to_phys(P.v[a]), u.angular_velocity_to_phys(P.omega[a]),
                             u.force_to_phys(h.force.x()), u.force_to_phys(h.force.y())});
    }
    for (const auto& [a, b] : pairs) row.push_back(u.length_to_phys(solver.dem().overlap(a, b)));
    row.push_back(u.velocity_to_phys(solver.diagnostics().max_slip));
    out.series.rows.push_back(std::move(row));
  };

  // Field output steps.
  std::set<long> field_steps;
  for (double t : c.run.field_output) field_steps.insert(std::min(s.steps, static_cast<long>(std::llround(t / u.dt()))));
  std::vector<std::pair<double, std::string>> snapshots;
  auto write_fields = [&](long step) {
    const lbm::Lattice& L = solver.lattice();
    std::vector<double> rho, ux, uy;
    L.density_field(rho);
    L.velocity_field(ux, uy);
    const std::size_t n = rho.size();
    vtk::Image im;
    im.nx = g.nx;
    im.ny = g.ny;
    im.origin_x = im.origin_y = 0.5 * u.dx();
    im.spacing = u.dx();
    im.time = u.time_to_phys(static_cast<double>(step));
    vtk::Field density{"density", 1, std::vector<double>(n)}, velocity{"velocity", 3, std::vector<double>(3 * n, 0.0)};
    for (std::size_t i = 0; i < n; ++i) {
      density.values[i] = u.density_to_phys(rho[i]);
      ux[i] = u.velocity_to_phys(ux[i]);
      uy[i] = u.velocity_to_phys(uy[i]);
      velocity.values[3 * i] = ux[i];
      velocity.values[3 * i + 1] = uy[i];
    }
    vtk::Field vort{"vorticity", 1, vtk::vorticity(g.nx, g.ny, u.dx(), ux, uy, g.periodic_x, g.periodic_y)};
    vtk::Field solid{"solid_fraction", 1, std::vector<double>(n, 0.0)};
    for (int a = 0; a < np; ++a) ib::add_disk_solid_fraction(g, Vec2(P.x[a], P.y[a]), P.radius[a], solid.values);
    im.fields = {std::move(density), std::move(velocity), std::move(vort), std::move(solid)};
    char name[64];
    std::snprintf(name, sizeof name, "field_%04zu.vti", snapshots.size());
    out.files.emplace_back(std::string("fields/") + name, vtk::image_data(im));
    snapshots.emplace_back(im.time, name);
  };

  // Per-step records of each particle for the terminal velocity and the extremes.
  std::vector<std::vector<double>> speed(np);
  std::vector<double> times;
  times.reserve(static_cast<std::size_t>(s.steps) + 1);
  std::vector<double> max_speed(np, 0.0), x_start(np), max_drift(np, 0.0);
  for (int a = 0; a < np; ++a) x_start[a] = P.x[a];
  double max_fluid_mach = 0.0, max_particle_mach = 0.0, max_slip = 0.0, rms_slip_sum = 0.0, max_slip_rel = 0.0;
  auto track = [&](long step) {
    times.push_back(u.time_to_phys(static_cast<double>(step)));
    for (int a = 0; a < np; ++a) {
      const double sp = std::hypot(P.u[a], P.v[a]);
      speed[a].push_back(u.velocity_to_phys(sp));
      max_speed[a] = std::max(max_speed[a], sp);
      max_particle_mach = std::max(max_particle_mach, sp / std::sqrt(d2q9::cs2));
      max_drift[a] = std::max(max_drift[a], std::abs(P.x[a] - x_start[a]));
    }
  };
  auto fluid_mach = [&]() {
    const lbm::Lattice& L = solver.lattice();
    double umax = 0.0;
    for (int y = 0; y < g.ny; ++y)
      for (int x = 0; x < g.nx; ++x) umax = std::max(umax, L.velocity(x, y).norm());
    return umax / std::sqrt(d2q9::cs2);
  };

  track(0);
  record(0);
  if (field_steps.count(0)) write_fields(0);
  const long health_every = 200;
  const auto loop_start = Clock::now();
  double output_seconds = 0.0;
  for (long step = 1; step <= s.steps; ++step) {
    solver.step();
    if (auto issue = solver.check_bodies())
      throw Divergence(step, u.time_to_phys(static_cast<double>(step)), *issue);
    const auto& d = solver.diagnostics();
    max_slip = std::max(max_slip, d.max_slip);
    rms_slip_sum += d.rms_slip;
    track(step);
    for (int a = 0; a < np; ++a) {
      const double sp = std::hypot(P.u[a], P.v[a]);
      if (sp > 0.0) max_slip_rel = std::max(max_slip_rel, d.max_slip / sp);
    }
    const auto t_out = Clock::now();
    if (step % health_every == 0 || step == s.steps) {
      check_lattice_health(solver.lattice(), u, step, c.run.mach_limit);
      max_fluid_mach = std::max(max_fluid_mach, fluid_mach());
    }
    if (step % s.output_every == 0 || step == s.steps) record(step);
    if (field_steps.count(step)) write_fields(step);
    output_seconds += std::chrono::duration<double>(Clock::now() - t_out).count();
    progress.update(u.time_to_phys(static_cast<double>(step)), step);
  }
  const double loop_seconds = std::chrono::duration<double>(Clock::now() - loop_start).count();
  if (!snapshots.empty()) out.files.emplace_back("fields/fields.pvd", vtk::collection(snapshots));

  // Summary.
  json& sum = out.summary;
  sum["lattice"] = lattice_summary(s, s.steps);
  sum["lattice"]["dem_substeps"] = solver.substeps();
  sum["lattice"]["kernel"] = c.ib.kernel;
  sum["lattice"]["ib_iterations"] = c.ib.iterations;
  sum["particles"] = json::array();
  for (int a = 0; a < np; ++a) {
    const auto& p = c.particles[a];
    const Terminal term = terminal_speed(times, speed[a]);
    const double vmax = u.velocity_to_phys(max_speed[a]);
    json pj;
    pj["final_position"] = {u.length_to_phys(P.x[a]), u.length_to_phys(P.y[a])};
    pj["final_velocity"] = {u.velocity_to_phys(P.u[a]), u.velocity_to_phys(P.v[a])};
    pj["final_angular_velocity"] = u.angular_velocity_to_phys(P.omega[a]);
    pj["max_speed"] = vmax;
    pj["max_reynolds"] = vmax * p.diameter / f.kinematic_viscosity;
    pj["terminal_velocity"] = number_or_null(term.speed);
    pj["time_of_max_speed"] = term.t_peak;
    pj["plateau"] = {{"start", term.plateau_start}, {"end", term.plateau_end}, {"mean_speed", term.plateau_mean}};
    pj["max_lateral_drift"] = u.length_to_phys(max_drift[a]);
    pj["markers"] = markers[a];
    pj["marker_spacing_lu"] = std::numbers::pi * u.length_to_lu(p.diameter) / markers[a];
    pj["diameter_lu"] = u.length_to_lu(p.diameter);
    sum["particles"].push_back(pj);
  }
  sum["contacts"] = json::array();
  for (const auto& r : solver.dem().contact_log()) {
    json cj;
    cj["bodies"] = {body_id(r.body_a), body_id(r.body_b)};
    cj["first_time"] = u.time_to_phys(r.first_time);
    cj["last_time"] = u.time_to_phys(r.last_time);
    cj["duration"] = u.time_to_phys(r.duration);
    cj["count"] = r.count;
    cj["max_overlap"] = u.length_to_phys(r.max_overlap);
    cj["max_overlap_over_radius"] = r.max_overlap_over_radius;
    auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
    cj["normal_velocity_before"] = finite(u.velocity_to_phys(r.normal_velocity_before));
    cj["normal_velocity_after"] = finite(u.velocity_to_phys(r.normal_velocity_after));
    cj["restitution"] = finite(r.restitution);
    sum["contacts"].push_back(cj);
  }

  const coupling::Timings& tm = solver.timings();
  const double steps_d = static_cast<double>(std::max(1L, tm.steps));
  json timing;
  timing["loop_seconds"] = loop_seconds;
  timing["per_step_seconds"] = {{"lattice", tm.lattice / steps_d}, {"ib", tm.ib / steps_d}, {"dem", tm.dem / steps_d},
                                {"output", output_seconds / steps_d}};
  timing["lattice_share"] = tm.lattice / loop_seconds;
  timing["ib_share"] = tm.ib / loop_seconds;
  timing["dem_share"] = tm.dem / loop_seconds;
  timing["ib_dem_share"] = (tm.ib + tm.dem) / loop_seconds;
  timing["output_share"] = output_seconds / loop_seconds;
  // MLUPS of the collide-and-stream sweeps alone: what the same lattice would do without bodies.
  timing["lattice_only_mlups"] = tm.lattice > 0 ? static_cast<double>(g.cells()) * steps_d / tm.lattice / 1e6 : 0.0;
  timing["coupled_mlups"] = loop_seconds > 0 ? static_cast<double>(g.cells()) * steps_d / loop_seconds / 1e6 : 0.0;
  sum["timing"] = timing;

  json m = json::object();
  m["end_time"] = u.time_to_phys(static_cast<double>(s.steps));
  m["max_mach"] = std::max(max_fluid_mach, max_particle_mach);
  m["max_fluid_mach"] = max_fluid_mach;
  m["max_particle_mach"] = max_particle_mach;
  m["velocity_scale_estimate"] = u_scale;
  m["dem_substeps"] = solver.substeps();
  m["ib_max_slip"] = u.velocity_to_phys(max_slip);
  m["ib_mean_rms_slip"] = u.velocity_to_phys(rms_slip_sum / steps_d);
  m["ib_max_slip_over_speed"] = max_slip_rel;
  if (np > 0) {
    const json& p0 = sum["particles"][0];
    m["terminal_velocity"] = p0["terminal_velocity"];
    m["max_speed"] = p0["max_speed"];
    m["max_reynolds"] = p0["max_reynolds"];
    m["terminal_reynolds"] = p0["terminal_velocity"].is_number()
                                 ? json(p0["terminal_velocity"].get<double>() * c.particles[0].diameter / f.kinematic_viscosity)
                                 : json(nullptr);
    m["time_of_max_speed"] = p0["time_of_max_speed"];
    m["lateral_drift_over_diameter"] = p0["max_lateral_drift"].get<double>() / c.particles[0].diameter;
    m["ib_dem_share"] = timing["ib_dem_share"];
    m["coupled_over_lattice_mlups"] = timing["lattice_only_mlups"].get<double>() > 0
                                          ? timing["coupled_mlups"].get<double>() / timing["lattice_only_mlups"].get<double>()
                                          : 0.0;
  }
  sum["metrics"] = m;
  m["contact_impact_velocity"] = u0_phys;  // U_0 of the calibration ("auto": the settling estimate)
  sum["warnings"] = warnings;
  return out;
}

}  // namespace ibdem
