// What every fluid run derives from its case (verification/run/fluid_setup.hpp): units, grid,
// step counts, the lattice, the health checks, the contact model and forcing options in lattice
// units, and the fluid fields as a VTK image.

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "verification/run/errors.hpp"
#include "verification/run/fluid_setup.hpp"
#include "verification/run/runner.hpp"

namespace ibdem {

FluidSetup make_fluid_setup(const CaseSpec& c) {
  const FluidSpec& f = *c.fluid;
  FluidSetup s;
  s.units = LatticeUnits::from_viscosity({c.domain.width, c.domain.cells_across_width,
                                          f.kinematic_viscosity, f.tau, f.density});
  s.grid.nx = c.domain.cells_across_width;
  s.grid.ny = static_cast<int>(std::lround(c.domain.height / s.units.dx()));
  s.grid.periodic_x = c.domain.periodic_x;
  s.grid.periodic_y = c.domain.periodic_y;
  if (c.domain.dimension == 3) {
    s.grid.nz = static_cast<int>(std::lround(c.domain.depth / s.units.dx()));
    s.grid.periodic_z = c.domain.periodic_z;
  }
  // Refuse, before allocating, a lattice larger than the machine could hold (the estimate of
  // check_run_size, which callers of run_case have passed already).
  const double bytes = lattice_bytes_per_node(c) * s.grid.nx * static_cast<double>(s.grid.ny) * s.grid.nz;
  const double limit = machine_memory_bytes();
  if (bytes > limit)
    throw InputError("domain.cells_across_width",
                     "the lattice " + std::to_string(s.grid.nx) + " x " + std::to_string(s.grid.ny) + " needs about " +
                         format_number(bytes / 1e9) + " GB, more than the " + format_number(limit / 1e9) +
                         " GB of this machine");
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
  s.kernel = f.collision == "reference" ? lbm::StepKernel::reference
             : f.collision == "fused"   ? lbm::StepKernel::fused
                                        : lbm::StepKernel::in_place;
  return s;
}

template <class L>
L make_lattice(const FluidSetup& s, const lbm::BoundarySpec& sides) {
  L lat(s.grid, s.units.tau(), sides, s.collision);
  lat.set_kernel(s.kernel);
  return lat;
}
template lbm::Lattice make_lattice<lbm::Lattice>(const FluidSetup&, const lbm::BoundarySpec&);
template lbm::Lattice3 make_lattice<lbm::Lattice3>(const FluidSetup&, const lbm::BoundarySpec&);

void check_immersed_body_tau(const FluidSpec& f, const char* what) {
  constexpr double lo = 0.51, hi = 2.0;
  if (f.tau < lo || f.tau > hi)
    throw InputError("fluid.tau", "is " + format_number(f.tau) + ", allowed [" + format_number(lo) + ", " +
                                      format_number(hi) + "] for " + what);
}

void check_mach(const CaseSpec& c, const LatticeUnits& u, double velocity_scale, const char* what) {
  const double ma = u.velocity_to_lu(velocity_scale) / std::sqrt(d2q9::cs2);
  if (ma > c.run.mach_limit)
    throw InputError("run.mach_limit",
                     std::string("the lattice Mach number of the ") + what + " would be " + std::to_string(ma) +
                         ", above the limit " + std::to_string(c.run.mach_limit) +
                         " (allowed (0, 0.5]; refine domain.cells_across_width or lower fluid.tau)");
}

template <class L>
void check_lattice_health(const L& lat, const LatticeUnits& u, long step, double mach_limit) {
  const auto node = [](int x, int y, int z) {
    return "(" + std::to_string(x) + ", " + std::to_string(y) + (L::D == 3 ? ", " + std::to_string(z) : "") + ")";
  };
  if (auto issue = lat.check_health(0.5, 1.5)) {
    throw Divergence(step, u.time_to_phys(static_cast<double>(step)),
                     issue->what + " (density " + std::to_string(issue->value) + ") at node " +
                         node(issue->x, issue->y, issue->z) +
                         "; likely cause: fluid.tau too close to 1/2 or a lattice Mach number too high");
  }
  // The fastest node, the first in row-major order on a tie: each row's in parallel, then the rows
  // in order.
  const Grid& g = lat.grid();
  const int rows = static_cast<int>(g.rows());
  std::vector<double> row_max(static_cast<std::size_t>(rows), 0.0);
  std::vector<int> row_at(static_cast<std::size_t>(rows), 0);
#pragma omp parallel for schedule(static)
  for (int r = 0; r < rows; ++r)
    for (int x = 0; x < g.nx; ++x) {
      const double m = lat.velocity(x, r % g.ny, r / g.ny).norm();
      if (m > row_max[r]) row_max[r] = m, row_at[r] = x;
    }
  double umax = 0.0;
  int bx = 0, by = 0, bz = 0;
  for (int r = 0; r < rows; ++r)
    if (row_max[r] > umax) umax = row_max[r], bx = row_at[r], by = r % g.ny, bz = r / g.ny;
  const double ma = umax / std::sqrt(d2q9::cs2);
  if (ma > mach_limit)
    throw Divergence(step, u.time_to_phys(static_cast<double>(step)),
                     "lattice Mach number " + std::to_string(ma) + " above run.mach_limit " +
                         std::to_string(mach_limit) + " at node " + node(bx, by, bz) +
                         "; likely cause: the flow is faster than the lattice resolves (refine the grid)");
}
template void check_lattice_health(const lbm::Lattice&, const LatticeUnits&, long, double);
template void check_lattice_health(const lbm::Lattice3&, const LatticeUnits&, long, double);

json ib_summary(const CaseSpec& c) {
  json j = {{"kernel", c.ib.kernel}, {"ib_iterations", c.ib.iterations}, {"ib_retraction", c.ib.retraction}};
  if (c.contact.lubrication) {
    const dem::LubricationParameters p;
    j["lubrication"] = {{"cutoff", p.cutoff}, {"minimum", p.minimum}};  // lattice spacings
  }
  return j;
}

json lattice_summary(const FluidSetup& s, long steps) {
  json j = {{"dx", s.units.dx()}, {"dt", s.units.dt()}, {"tau", s.units.tau()}, {"nx", s.grid.nx},
            {"ny", s.grid.ny},    {"steps", steps},     {"viscosity_lu", s.units.viscosity_lu()}};
  if (s.grid.nz > 1) j["nz"] = s.grid.nz;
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

dem::LubricationParameters lattice_lubrication(const ContactSpec& contact, const LatticeUnits& u) {
  dem::LubricationParameters p;
  p.enabled = contact.lubrication;
  p.viscosity = u.viscosity_lu();
  return p;
}

json contacts_summary(const LatticeUnits& u, const std::vector<dem::ContactRecord>& log) {
  const auto body_id = [](int b) { return dem::is_wall(b) ? json(dem::body_name(b)) : json(b); };
  json all = json::array();
  auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  for (const auto& r : log) {
    json cj;
    cj["bodies"] = {body_id(r.body_a), body_id(r.body_b)};
    cj["first_time"] = u.time_to_phys(r.first_time);
    cj["last_time"] = u.time_to_phys(r.last_time);
    cj["duration"] = u.time_to_phys(r.duration);
    cj["count"] = r.count;
    cj["max_overlap"] = u.length_to_phys(r.max_overlap);
    cj["max_overlap_over_radius"] = r.max_overlap_over_radius;
    cj["normal_velocity_before"] = finite(u.velocity_to_phys(r.normal_velocity_before));
    cj["normal_velocity_after"] = finite(u.velocity_to_phys(r.normal_velocity_after));
    cj["restitution"] = finite(r.restitution);
    all.push_back(cj);
  }
  return all;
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

vtk::Image fluid_image(const lbm::Lattice3& lat, const LatticeUnits& u, double time) {
  const Grid& g = lat.grid();
  std::vector<double> rho;
  std::array<std::vector<double>, 3> v;
  lat.density_field(rho);
  lat.velocity_field(v);
  const std::size_t n = rho.size();
  vtk::Image im;
  im.nx = g.nx;
  im.ny = g.ny;
  im.nz = g.nz;
  im.origin_x = im.origin_y = im.origin_z = 0.5 * u.dx();
  im.spacing = u.dx();
  im.time = time;
  vtk::Field density{"density", 1, std::vector<double>(n)}, velocity{"velocity", 3, std::vector<double>(3 * n)};
  for (std::size_t i = 0; i < n; ++i) {
    density.values[i] = u.density_to_phys(rho[i]);
    for (int a = 0; a < 3; ++a) velocity.values[3 * i + a] = v[a][i] = u.velocity_to_phys(v[a][i]);
  }
  const int nodes[3] = {g.nx, g.ny, g.nz};
  const bool periodic[3] = {g.periodic_x, g.periodic_y, g.periodic_z};
  vtk::Field vort{"vorticity", 3, vtk::vorticity(nodes, u.dx(), v, periodic)};
  im.fields = {std::move(density), std::move(velocity), std::move(vort)};
  return im;
}

double change_over_last_tenth(const std::vector<std::vector<double>>& rows, std::size_t col) {
  if (rows.empty()) return NAN;
  const double last = rows.back()[col];
  for (auto it = rows.rbegin(); it != rows.rend(); ++it)
    if ((*it)[0] <= 0.9 * rows.back()[0]) return std::abs(last - (*it)[col]) / std::abs(last);
  return NAN;
}

}  // namespace ibdem
