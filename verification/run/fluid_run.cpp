// Fluid-only runs: the lattice without particles (B1 Poiseuille, B2 Taylor-Green). Physical
// inputs are converted once through LatticeUnits; the metrics are converted back.

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "solver/core/units.hpp"
#include "solver/lbm/lattice.hpp"
#include "verification/analytic/fluid.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/fluid_setup.hpp"
#include "verification/run/obstacle_run.hpp"
#include "verification/run/progress.hpp"
#include "verification/run/runner.hpp"

namespace ibdem {

namespace {

double kinetic_energy_lu(const std::vector<double>& rho, const std::vector<double>& ux,
                         const std::vector<double>& uy) {
  double e = 0.0;
  for (std::size_t i = 0; i < rho.size(); ++i) e += 0.5 * rho[i] * (ux[i] * ux[i] + uy[i] * uy[i]);
  return e;
}

}  // namespace

FluidSetup make_fluid_setup(const CaseSpec& c) {
  const FluidSpec& f = *c.fluid;
  FluidSetup s;
  s.units = LatticeUnits::from_viscosity({c.domain.width, c.domain.cells_across_width,
                                          f.kinematic_viscosity, f.tau, f.density});
  s.grid.nx = c.domain.cells_across_width;
  s.grid.ny = static_cast<int>(std::lround(c.domain.height / s.units.dx()));
  s.grid.periodic_x = c.domain.periodic_x;
  s.grid.periodic_y = c.domain.periodic_y;
  // Refuse, before allocating, a lattice larger than the machine could hold: two population
  // buffers of 9 doubles, a force field and moment fields, about 200 bytes a node.
  const double bytes = 200.0 * s.grid.nx * static_cast<double>(s.grid.ny);
  const double limit = 16.0 * 1024 * 1024 * 1024;
  if (bytes > limit)
    throw InputError("domain.cells_across_width",
                     "the lattice " + std::to_string(s.grid.nx) + " x " + std::to_string(s.grid.ny) + " needs about " +
                         std::to_string(static_cast<long>(bytes / 1e9)) + " GB, more than the 16 GB allowed");
  s.steps = static_cast<long>(std::llround(c.run.end_time / s.units.dt()));
  if (s.steps < 1) s.steps = 1;
  if (s.steps > 2'000'000'000L)
    throw InputError("run.end_time", "needs " + std::to_string(s.steps) + " lattice steps, allowed at most 2e9");
  s.output_every = c.run.output_interval > 0
                       ? std::max(1L, static_cast<long>(std::llround(std::min(c.run.output_interval / s.units.dt(),
                                                                   static_cast<double>(s.steps)))))
                       : s.steps;
  s.collision.relaxation = f.relaxation == "trt" ? lbm::Relaxation::trt : lbm::Relaxation::bgk;
  s.collision.magic = f.magic;
  s.kernel = f.collision == "reference" ? lbm::StepKernel::reference : lbm::StepKernel::fused;
  return s;
}

lbm::Lattice make_lattice(const FluidSetup& s, const lbm::BoundarySpec& sides) {
  lbm::Lattice lat(s.grid, s.units.tau(), sides, s.collision);
  lat.set_kernel(s.kernel);
  return lat;
}

void check_mach(const CaseSpec& c, const LatticeUnits& u, double velocity_scale, const char* what) {
  const double ma = u.velocity_to_lu(velocity_scale) / std::sqrt(d2q9::cs2);
  if (ma > c.run.mach_limit)
    throw InputError("run.mach_limit",
                     std::string("the lattice Mach number of the ") + what + " would be " + std::to_string(ma) +
                         ", above the limit " + std::to_string(c.run.mach_limit) +
                         " (allowed (0, 0.5]; refine domain.cells_across_width or lower fluid.tau)");
}

void check_lattice_health(const lbm::Lattice& lat, const LatticeUnits& u, long step, double mach_limit) {
  if (auto issue = lat.check_health(0.5, 1.5)) {
    throw Divergence(step, u.time_to_phys(static_cast<double>(step)),
                     issue->what + " (density " + std::to_string(issue->value) + ") at node (" +
                         std::to_string(issue->x) + ", " + std::to_string(issue->y) +
                         "); likely cause: fluid.tau too close to 1/2 or a lattice Mach number too high");
  }
  double umax = 0.0;
  int bx = 0, by = 0;
  const Grid& g = lat.grid();
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x) {
      const double m = lat.velocity(x, y).norm();
      if (m > umax) {
        umax = m;
        bx = x;
        by = y;
      }
    }
  const double ma = umax / std::sqrt(d2q9::cs2);
  if (ma > mach_limit)
    throw Divergence(step, u.time_to_phys(static_cast<double>(step)),
                     "lattice Mach number " + std::to_string(ma) + " above run.mach_limit " +
                         std::to_string(mach_limit) + " at node (" + std::to_string(bx) + ", " + std::to_string(by) +
                         "); likely cause: the flow is faster than the lattice resolves (refine the grid)");
}

json lattice_summary(const FluidSetup& s, long steps) {
  json j = {{"dx", s.units.dx()}, {"dt", s.units.dt()}, {"tau", s.units.tau()}, {"nx", s.grid.nx},
            {"ny", s.grid.ny},    {"steps", steps},     {"viscosity_lu", s.units.viscosity_lu()}};
  const bool trt = s.collision.relaxation == lbm::Relaxation::trt;
  j["relaxation"] = trt ? "trt" : "bgk";
  if (trt) {
    j["magic"] = s.collision.magic;
    j["tau_minus"] = s.collision.tau_minus(s.units.tau());
  }
  return j;
}

dem::ContactModel lattice_contact_model(const ContactSpec& contact, const LatticeUnits& u, double impact_velocity) {
  dem::ContactParameters cp;
  cp.delta_max_over_radius = contact.delta_max_over_radius;
  cp.restitution = contact.restitution;
  cp.friction = contact.friction;
  cp.impact_velocity = u.velocity_to_lu(impact_velocity);
  cp.tangential_stiffness_ratio = contact.tangential_stiffness_ratio;
  cp.tangential_damping = u.rate_to_lu(contact.tangential_damping);
  try {
    return dem::ContactModel(cp);
  } catch (const dem::ParameterError& e) {
    std::ostringstream v;
    v << e.value();
    throw InputError(e.key(), "is " + v.str() + " (in lattice units), allowed " + e.allowed());
  }
}

ib::ForcingOptions forcing_options(const CaseSpec& c) {
  ib::ForcingOptions o;
  try {
    o.transfer.kernel = ib::parse_kernel(c.ib.kernel);
  } catch (const std::invalid_argument& e) {
    throw InputError("ib.kernel", e.what());
  }
  o.transfer.walls = c.ib.walls == "truncate" ? ib::WallTreatment::Truncate : ib::WallTreatment::Renormalise;
  o.iterations = c.ib.iterations;
  return o;
}

vtk::Image fluid_image(const lbm::Lattice& lat, const LatticeUnits& u, double time, std::vector<double>* rho_lu) {
  const Grid& g = lat.grid();
  std::vector<double> rho, ux, uy;
  lat.density_field(rho);
  lat.velocity_field(ux, uy);
  const std::size_t n = rho.size();
  vtk::Image im;
  im.nx = g.nx;
  im.ny = g.ny;
  im.origin_x = im.origin_y = 0.5 * u.dx();
  im.spacing = u.dx();
  im.time = time;
  vtk::Field density{"density", 1, std::vector<double>(n)}, velocity{"velocity", 3, std::vector<double>(3 * n, 0.0)};
  for (std::size_t i = 0; i < n; ++i) {
    density.values[i] = u.density_to_phys(rho[i]);
    ux[i] = u.velocity_to_phys(ux[i]);
    uy[i] = u.velocity_to_phys(uy[i]);
    velocity.values[3 * i] = ux[i];
    velocity.values[3 * i + 1] = uy[i];
  }
  vtk::Field vort{"vorticity", 1, vtk::vorticity(g.nx, g.ny, u.dx(), ux, uy, g.periodic_x, g.periodic_y)};
  im.fields = {std::move(density), std::move(velocity), std::move(vort)};
  if (rho_lu) *rho_lu = std::move(rho);
  return im;
}

RunOutput run_fluid(const CaseSpec& c, Progress& progress) {
  if (c.has_analysis("cylinder_drag") || c.has_analysis("circular_couette") || c.has_analysis("periodic_array"))
    return run_obstacle(c, progress);
  if (!c.particles.empty()) return run_coupled(c, progress);
  const FluidSpec& f = *c.fluid;
  FluidSetup s = make_fluid_setup(c);
  const LatticeUnits& u = s.units;
  const Grid& g = s.grid;

  lbm::Lattice lat = make_lattice(s, lbm::BoundarySpec::from_grid(g));
  // Force density f = rho_f * acceleration (lattice density 1).
  lat.set_body_force_density(u.acceleration_to_lu(f.body_force.x()), u.acceleration_to_lu(f.body_force.y()));

  const analytic::TaylorGreen tg{c.domain.width, c.domain.height, f.kinematic_viscosity, f.initial_amplitude};
  if (f.initial == "taylor_green") {
    check_mach(c, u, f.initial_amplitude, "initial Taylor-Green field");
    const double p_scale = 1.0 / (u.rho() * std::pow(u.dx() / u.dt(), 2));  // pressure to lattice
    lat.initialise_equilibrium(
        [&](int x, int y) {
          const double p = tg.pressure(u.length_to_phys(Grid::node_position(x)), u.length_to_phys(Grid::node_position(y)), 0.0, u.rho());
          return 1.0 + p * p_scale / d2q9::cs2;
        },
        [&](int x, int y) {
          const Vec2 v = tg.velocity(u.length_to_phys(Grid::node_position(x)), u.length_to_phys(Grid::node_position(y)), 0.0);
          return Vec2(u.velocity_to_lu(v.x()), u.velocity_to_lu(v.y()));
        });
  } else {
    lat.initialise_uniform(1.0, 0.0, 0.0);
  }
  if (c.has_analysis("poiseuille")) {
    const auto p = analytic::poiseuille_for_case(c.domain.width, c.domain.height, c.domain.periodic_x,
                                                 c.domain.periodic_y, f.body_force, f.kinematic_viscosity);
    check_mach(c, u, p.centreline_velocity(), "Poiseuille centreline");
  }

  RunOutput out;
  out.series.columns = {"t", "fluid_kinetic_energy"};
  std::vector<double> rho, ux, uy;
  const double energy_to_phys = u.rho() * std::pow(u.dx(), 4) / (u.dt() * u.dt());  // per unit depth
  auto record = [&](long step) {
    lat.density_field(rho);
    lat.velocity_field(ux, uy);
    out.series.rows.push_back({u.time_to_phys(static_cast<double>(step)), kinetic_energy_lu(rho, ux, uy) * energy_to_phys});
  };
  record(0);
  const long health_every = 200;
  for (long step = 1; step <= s.steps; ++step) {
    lat.step();
    if (step % health_every == 0 || step == s.steps) check_lattice_health(lat, u, step, c.run.mach_limit);
    if (step % s.output_every == 0 || step == s.steps) record(step);
    progress.update(u.time_to_phys(static_cast<double>(step)), step);
  }

  json& sum = out.summary;
  sum["lattice"] = lattice_summary(s, s.steps);
  sum["particles"] = json::array();
  sum["contacts"] = json::array();
  json metrics = json::object();
  lat.density_field(rho);
  lat.velocity_field(ux, uy);
  double umax = 0.0;
  for (std::size_t i = 0; i < ux.size(); ++i) umax = std::max(umax, std::hypot(ux[i], uy[i]));
  metrics["max_mach"] = umax / std::sqrt(d2q9::cs2);
  const double t_end = u.time_to_phys(static_cast<double>(s.steps));
  metrics["end_time"] = t_end;

  if (c.has_analysis("poiseuille") || c.has_analysis("taylor_green")) {
    const auto p = analytic::poiseuille_for_case(c.domain.width, c.domain.height, c.domain.periodic_x,
                                                 c.domain.periodic_y, f.body_force, f.kinematic_viscosity);
    double num = 0.0, den = 0.0, linf = 0.0, along = 0.0;
    for (int y = 0; y < g.ny; ++y)
      for (int x = 0; x < g.nx; ++x) {
        const double X = u.length_to_phys(Grid::node_position(x));
        const double Y = u.length_to_phys(Grid::node_position(y));
        const Vec2 exact = c.has_analysis("poiseuille") ? p.velocity(X, Y) : tg.velocity(X, Y, t_end);
        const std::size_t i = g.index(x, y);
        const Vec2 ours(u.velocity_to_phys(ux[i]), u.velocity_to_phys(uy[i]));
        num += (ours - exact).squaredNorm();
        den += exact.squaredNorm();
        linf = std::max(linf, (ours - exact).norm());
        along += p.flow_along_y ? ours.y() - exact.y() : ours.x() - exact.x();
      }
    metrics["l2_error_velocity"] = std::sqrt(num / den);
    metrics["max_error_velocity"] = linf;
    if (c.has_analysis("poiseuille")) {
      metrics["centreline_velocity_analytic"] = p.centreline_velocity();
      // The mean deviation along the flow: the wall slip, since the lattice profile is the
      // parabola plus a constant (analytic::Poiseuille::bounce_back_slip).
      const double slip = along / static_cast<double>(g.cells());
      const double magic = s.collision.relaxation == lbm::Relaxation::trt ? s.collision.magic
                                                                         : (f.tau - 0.5) * (f.tau - 0.5);
      metrics["wall_slip_velocity"] = slip;
      metrics["wall_slip_velocity_analytic"] = p.bounce_back_slip(u.dx(), magic);
      metrics["wall_slip_over_centreline"] = slip / p.centreline_velocity();
      metrics["magic_parameter"] = magic;
    } else {
      // Velocity decay rate from a least-squares fit of ln KE = c - 2 r t over the series.
      double st = 0, se = 0, stt = 0, ste = 0;
      int n = 0;
      for (const auto& row : out.series.rows) {
        if (row[1] <= 0) continue;
        st += row[0];
        se += std::log(row[1]);
        stt += row[0] * row[0];
        ste += row[0] * std::log(row[1]);
        ++n;
      }
      const double slope = (n * ste - st * se) / (n * stt - st * st);
      metrics["velocity_decay_rate"] = -0.5 * slope;
    }
  }
  sum["metrics"] = metrics;
  return out;
}

}  // namespace ibdem
