// Three-dimensional fluid runs without bodies (domain.dimension 3): the D3Q19 lattice on the
// shared time loop.  The one analysis so far, "duct_poiseuille" (BENCHMARKS.md S1): a box periodic
// along one axis with walls on the four others, driven by the body force along the periodic
// axis; the steady field against the series solution of analytic::DuctPoiseuille.  Physical
// inputs are converted once through LatticeUnits; the metrics are converted back.

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "solver/core/units.hpp"
#include "solver/lbm/lattice.hpp"
#include "verification/analytic/duct.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/fluid_setup.hpp"
#include "verification/run/lattice_loop.hpp"
#include "verification/run/loop.hpp"
#include "verification/run/observers.hpp"
#include "verification/run/progress.hpp"
#include "verification/run/runner.hpp"

namespace ibdem {

namespace {

// The duct of the case: the flow axis (the one periodic axis) and the two wall axes after it.
struct Duct {
  int flow = 0, a = 1, b = 2;
};

Duct duct_of(const CaseSpec& c) {
  const bool p[3] = {c.domain.periodic_x, c.domain.periodic_y, c.domain.periodic_z};
  if ((p[0] ? 1 : 0) + (p[1] ? 1 : 0) + (p[2] ? 1 : 0) != 1)
    throw InputError("domain.periodic", "\"duct_poiseuille\" needs exactly one periodic axis (the flow) and walls "
                                        "on the four other sides");
  const int flow = p[0] ? 0 : (p[1] ? 1 : 2);
  return {flow, (flow + 1) % 3, (flow + 2) % 3};
}

double component(const CaseSpec& c, int axis) {
  const FluidSpec& f = *c.fluid;
  return axis == 0 ? f.body_force.x() : (axis == 1 ? f.body_force.y() : f.body_force_z);
}

// The steady field against the series: relative L2 and largest error of the velocity along the
// flow, the largest cross-flow velocity, and the mean velocity against the series' mean.
void add_duct_errors(const CaseSpec& c, const FluidSetup& s, const Grid& g,
                     const std::array<std::vector<double>, 3>& velocity, json& metrics) {
  const LatticeUnits& u = s.units;
  const Duct d = duct_of(c);
  const double extent[3] = {c.domain.width, c.domain.height, c.domain.depth};
  const analytic::DuctPoiseuille exact{extent[d.a], extent[d.b], component(c, d.flow), c.fluid->kinematic_viscosity};
  // The series at the nodes of one section (it does not vary along the flow).
  const int size[3] = {g.nx, g.ny, g.nz};
  std::vector<double> section(static_cast<std::size_t>(size[d.a]) * size[d.b]);
  for (int j = 0; j < size[d.b]; ++j)
    for (int i = 0; i < size[d.a]; ++i)
      section[static_cast<std::size_t>(j) * size[d.a] + i] =
          exact.velocity(u.length_to_phys(Grid::node_position(i)), u.length_to_phys(Grid::node_position(j)));
  double num = 0.0, den = 0.0, linf = 0.0, cross = 0.0, mean = 0.0;
  for (int z = 0; z < g.nz; ++z)
    for (int y = 0; y < g.ny; ++y)
      for (int x = 0; x < g.nx; ++x) {
        const int n[3] = {x, y, z};
        const double ue = section[static_cast<std::size_t>(n[d.b]) * size[d.a] + n[d.a]];
        const std::size_t i = g.index(x, y, z);
        const double v[3] = {velocity[0][i], velocity[1][i], velocity[2][i]};
        const double along = u.velocity_to_phys(v[d.flow]);
        num += (along - ue) * (along - ue);
        den += ue * ue;
        linf = std::max(linf, std::abs(along - ue));
        cross = std::max(cross, u.velocity_to_phys(std::hypot(v[d.a], v[d.b])));
        mean += along;
      }
  mean /= static_cast<double>(g.cells());
  metrics["l2_error_velocity"] = std::sqrt(num / den);
  metrics["max_error_velocity"] = linf;
  metrics["max_cross_velocity"] = cross;
  metrics["mean_velocity"] = mean;
  metrics["mean_velocity_analytic"] = exact.mean_velocity();
  metrics["mean_velocity_error"] = mean / exact.mean_velocity() - 1.0;
  metrics["centreline_velocity_analytic"] = exact.velocity(0.5 * extent[d.a], 0.5 * extent[d.b]);
  metrics["magic_parameter"] = s.collision.effective_magic(c.fluid->tau);
}

}  // namespace

RunOutput run_fluid_box(const CaseSpec& c, Progress& progress, const Checkpointing& checkpoints) {
  require_analyses(c, {"duct_poiseuille"}, "a three-dimensional case");
  require_one_of(c, {"duct_poiseuille"});
  const FluidSetup s = make_fluid_setup(c);
  const LatticeUnits& u = s.units;
  const Duct d = duct_of(c);
  const double extent[3] = {c.domain.width, c.domain.height, c.domain.depth};
  const analytic::DuctPoiseuille exact{extent[d.a], extent[d.b], component(c, d.flow), c.fluid->kinematic_viscosity};
  check_mach(c, u, std::abs(exact.velocity(0.5 * extent[d.a], 0.5 * extent[d.b])), "duct centreline");

  lbm::Lattice3 lat = make_lattice<lbm::Lattice3>(s, lbm::BoundarySpec::from_grid(s.grid));
  const FluidSpec& f = *c.fluid;
  lat.set_body_force_density(lbm::Lattice3::Vec(u.acceleration_to_lu(f.body_force.x()),
                                                u.acceleration_to_lu(f.body_force.y()),
                                                u.acceleration_to_lu(f.body_force_z)));
  // At rest with density 1: the state of a new lattice.

  RunOutput out;
  out.series.columns = {"t", "fluid_kinetic_energy", "mean_ux", "mean_uy", "mean_uz"};
  const double energy_to_phys = u.rho() * std::pow(u.dx(), 5) / (u.dt() * u.dt());
  auto record = [&](long step) {
    std::array<std::vector<double>, 3> v;
    std::vector<double> rho;
    lat.density_field(rho);
    lat.velocity_field(v);
    double e = 0.0, m[3] = {0.0, 0.0, 0.0};
    for (std::size_t i = 0; i < rho.size(); ++i) {
      e += 0.5 * rho[i] * (v[0][i] * v[0][i] + v[1][i] * v[1][i] + v[2][i] * v[2][i]);
      for (int a = 0; a < 3; ++a) m[a] += v[a][i];
    }
    const double n = static_cast<double>(rho.size());
    out.series.rows.push_back({u.time_to_phys(static_cast<double>(step)), e * energy_to_phys,
                               u.velocity_to_phys(m[0] / n), u.velocity_to_phys(m[1] / n),
                               u.velocity_to_phys(m[2] / n)});
  };
  run_lattice_loop(c, s, lat, progress, record, out, {}, LoopState{&checkpoints, {}, {}});

  json& sum = out.summary;
  json metrics = json::object();
  std::array<std::vector<double>, 3> v;
  lat.velocity_field(v);
  double umax = 0.0;
  for (std::size_t i = 0; i < v[0].size(); ++i)
    umax = std::max(umax, std::sqrt(v[0][i] * v[0][i] + v[1][i] * v[1][i] + v[2][i] * v[2][i]));
  metrics["max_mach"] = umax / std::sqrt(d2q9::cs2);
  metrics["end_time"] = u.time_to_phys(static_cast<double>(s.steps));
  add_duct_errors(c, s, lat.grid(), v, metrics);
  sum["metrics"] = metrics;
  return out;
}

}  // namespace ibdem
