// Fluid-only runs: the lattice without bodies (B1 Poiseuille, B2 Taylor-Green), on the shared
// time loop. Analyses a fluid-only case may select: "poiseuille" and "taylor_green" (the field
// against the analytical solution at the end). Physical inputs are converted once through
// LatticeUnits; the metrics are converted back.

#include <cmath>
#include <numbers>
#include <string>

#include "solver/core/units.hpp"
#include "solver/lbm/lattice.hpp"
#include "verification/analytic/fluid.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/fluid_setup.hpp"
#include "verification/run/lattice_loop.hpp"
#include "verification/run/loop.hpp"
#include "verification/run/observers.hpp"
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

// The case's lattice with its body force and initial field (rest or the Taylor-Green vortex).
lbm::Lattice initial_lattice(const CaseSpec& c, const FluidSetup& s, const analytic::TaylorGreen& tg) {
  const FluidSpec& f = *c.fluid;
  const LatticeUnits& u = s.units;
  lbm::Lattice lat = make_lattice(s, lbm::BoundarySpec::from_grid(s.grid));
  // Force density f = rho_f * acceleration (lattice density 1).
  lat.set_body_force_density(u.acceleration_to_lu(f.body_force.x()), u.acceleration_to_lu(f.body_force.y()));
  if (f.initial != "taylor_green") {
    lat.initialise_uniform(1.0, 0.0, 0.0);
    return lat;
  }
  check_mach(c, u, f.initial_amplitude, "initial Taylor-Green field");
  const double p_scale = 1.0 / (u.rho() * std::pow(u.dx() / u.dt(), 2));  // pressure to lattice
  const auto X = [&](int i) { return u.length_to_phys(Grid::node_position(i)); };
  lat.initialise_equilibrium(
      [&](int x, int y) { return 1.0 + tg.pressure(X(x), X(y), 0.0, u.rho()) * p_scale / d2q9::cs2; },
      [&](int x, int y) {
        const Vec2 v = tg.velocity(X(x), X(y), 0.0);
        return Vec2(u.velocity_to_lu(v.x()), u.velocity_to_lu(v.y()));
      });
  return lat;
}

analytic::Poiseuille case_poiseuille(const CaseSpec& c) {
  const FluidSpec& f = *c.fluid;
  return analytic::poiseuille_for_case(c.domain.width, c.domain.height, c.domain.periodic_x, c.domain.periodic_y,
                                       f.body_force, f.kinematic_viscosity);
}

// Velocity decay rate from a least-squares fit of ln KE = c - 2 r t over the series.
double velocity_decay_rate(const TimeSeries& series) {
  double st = 0, se = 0, stt = 0, ste = 0;
  int n = 0;
  for (const auto& row : series.rows) {
    if (row[1] <= 0) continue;
    st += row[0];
    se += std::log(row[1]);
    stt += row[0] * row[0];
    ste += row[0] * std::log(row[1]);
    ++n;
  }
  const double slope = (n * ste - st * se) / (n * stt - st * st);
  return -0.5 * slope;
}

// The final field against the analytical one ("poiseuille": the parabola; "taylor_green": the
// decayed vortex), with the wall slip (Poiseuille) or the decay rate (Taylor-Green).
struct FieldState {
  const std::vector<double>& ux;
  const std::vector<double>& uy;
  double t_end;
};

void add_field_errors(const CaseSpec& c, const FluidSetup& s, const FieldState& st, const TimeSeries& series,
                      json& metrics) {
  const LatticeUnits& u = s.units;
  const Grid& g = s.grid;
  const FluidSpec& f = *c.fluid;
  const bool poiseuille = c.has_analysis("poiseuille");
  const auto p = case_poiseuille(c);
  const analytic::TaylorGreen tg{c.domain.width, c.domain.height, f.kinematic_viscosity, f.initial_amplitude};
  double num = 0.0, den = 0.0, linf = 0.0, along = 0.0;
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x) {
      const double X = u.length_to_phys(Grid::node_position(x));
      const double Y = u.length_to_phys(Grid::node_position(y));
      const Vec2 exact = poiseuille ? p.velocity(X, Y) : tg.velocity(X, Y, st.t_end);
      const std::size_t i = g.index(x, y);
      const Vec2 ours(u.velocity_to_phys(st.ux[i]), u.velocity_to_phys(st.uy[i]));
      num += (ours - exact).squaredNorm();
      den += exact.squaredNorm();
      linf = std::max(linf, (ours - exact).norm());
      along += p.flow_along_y ? ours.y() - exact.y() : ours.x() - exact.x();
    }
  metrics["l2_error_velocity"] = std::sqrt(num / den);
  metrics["max_error_velocity"] = linf;
  if (!poiseuille) {
    metrics["velocity_decay_rate"] = velocity_decay_rate(series);
    return;
  }
  metrics["centreline_velocity_analytic"] = p.centreline_velocity();
  // The mean deviation along the flow: the wall slip, since the lattice profile is the parabola
  // plus a constant (analytic::Poiseuille::bounce_back_slip).
  const double slip = along / static_cast<double>(g.cells());
  const double magic = s.collision.effective_magic(f.tau);
  metrics["wall_slip_velocity"] = slip;
  metrics["wall_slip_velocity_analytic"] = p.bounce_back_slip(u.dx(), magic);
  metrics["wall_slip_over_centreline"] = slip / p.centreline_velocity();
  metrics["magic_parameter"] = magic;
}

}  // namespace

RunOutput run_fluid_only(const CaseSpec& c, Progress& progress, const Checkpointing& checkpoints) {
  require_analyses(c, {"poiseuille", "taylor_green"}, "a case without bodies");
  require_one_of(c, {"poiseuille", "taylor_green"});
  const FluidSetup s = make_fluid_setup(c);
  const LatticeUnits& u = s.units;
  const analytic::TaylorGreen tg{c.domain.width, c.domain.height, c.fluid->kinematic_viscosity,
                                 c.fluid->initial_amplitude};
  lbm::Lattice lat = initial_lattice(c, s, tg);
  if (c.has_analysis("poiseuille")) check_mach(c, u, case_poiseuille(c).centreline_velocity(), "Poiseuille centreline");

  RunOutput out;
  out.series.columns = {"t", "fluid_kinetic_energy"};
  std::vector<double> rho, ux, uy;
  const double energy_to_phys = u.rho() * std::pow(u.dx(), 4) / (u.dt() * u.dt());  // per unit depth
  auto record = [&](long step) {
    lat.density_field(rho);
    lat.velocity_field(ux, uy);
    out.series.rows.push_back({u.time_to_phys(static_cast<double>(step)), kinetic_energy_lu(rho, ux, uy) * energy_to_phys});
  };
  run_lattice_loop(c, s, lat, progress, record, out, {}, LoopState{&checkpoints, {}, {}});

  json& sum = out.summary;
  json metrics = json::object();
  lat.density_field(rho);
  lat.velocity_field(ux, uy);
  double umax = 0.0;
  for (std::size_t i = 0; i < ux.size(); ++i) umax = std::max(umax, std::hypot(ux[i], uy[i]));
  metrics["max_mach"] = umax / std::sqrt(d2q9::cs2);
  const double t_end = u.time_to_phys(static_cast<double>(s.steps));
  metrics["end_time"] = t_end;
  if (c.has_analysis("poiseuille") || c.has_analysis("taylor_green"))
    add_field_errors(c, s, {ux, uy, t_end}, out.series, metrics);
  sum["metrics"] = metrics;
  return out;
}

}  // namespace ibdem
