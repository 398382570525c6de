// Spheres held in a box of fluid (D3Q19): their markers' velocities imposed by direct forcing,
// the lattice on the shared time loop.  Two analyses:
//
// S2 (BENCHMARKS.md), "sphere_array": a fixed sphere in a cubic cell periodic along every axis,
// the fluid driven through the simple cubic array by the body force fluid.body_force (x
// component).  Steady Stokes flow: the superficial velocity U (the mean velocity through the face of the cell farthest from
// the sphere) gives the drag K = F / (6 pi mu a U) with F = rho g L^3 the cell's load, compared
// with Zick & Homsy (1982) by the benchmark; against the dilute expansion of Sangani & Acrivos
// (verification/analytic/periodic_array.hpp) it also gives the radius at which the sphere acts,
// the quantity the marker retraction is calibrated on (METHOD.md §2, §7).
//
// S2's second flow, "spherical_couette": the Stokes flow between two concentric spheres, the
// inner one turning about z, the outer one at rest (analytic::SphericalCouette); the fitted
// profile and the torque give the radii at which the two spheres act.
//
// The spheres are held by direct forcing on the nodes within the kernel's reach of their markers
// (a patch about their common centre, wrapped across the periodic sides).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "solver/core/units.hpp"
#include "solver/ib/direct_forcing.hpp"
#include "solver/ib/markers.hpp"
#include "solver/lbm/lattice.hpp"
#include "solver/dem/lubrication.hpp"
#include "verification/analytic/brenner.hpp"
#include "verification/analytic/couette.hpp"
#include "verification/analytic/periodic_array.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/fluid_setup.hpp"
#include "verification/run/lattice_loop.hpp"
#include "verification/run/runner.hpp"
#include "verification/run/sphere_patch.hpp"

namespace ibdem {

namespace {

void check_sphere_array_case(const CaseSpec& c) {
  const DomainSpec& d = c.domain;
  if (c.particles.size() != 1 || !c.particles[0].fixed)
    throw InputError("particles", "\"sphere_array\" needs exactly one particle with \"fixed\": true");
  if (!d.periodic_x || !d.periodic_y || !d.periodic_z || d.width != d.height || d.width != d.depth)
    throw InputError("domain", "\"sphere_array\" needs a cubic cell periodic along all three axes");
  const FluidSpec& f = *c.fluid;
  if (!(f.body_force.x() > 0.0) || f.body_force.y() != 0.0 || f.body_force_z != 0.0)
    throw InputError("fluid.body_force", "\"sphere_array\" needs a body force [> 0, 0, 0]");
  if (!(c.particles[0].diameter < d.width))
    throw InputError("particles.0.diameter", "must be smaller than the cell (domain.width)");
}

// METHOD.md §5 steps 1-2 for a held body: rho and u^nof (with the body force's half step) on the
// patch, the direct forcing, and its force density handed to the lattice for the next step.
class HeldSpheres {
 public:
  // The markers lie on spheres of radii `shells` about `centre`; every node of their stencils is
  // within half_width sqrt(3) of a marker.
  HeldSpheres(const Grid& g, const ib::ForcingOptions& options, ib::Markers markers, const Vec3& centre,
              const std::vector<double>& shells)
      : forcing_(g, options), markers_(std::move(markers)),
        patch_(g) {
    patch_.build(Patch::Ball{centre, shells}, options.transfer.kernel);
  }

  // The fluid from `blocks` on several processes (verification/run/lattice_loop.hpp).
  void apply(lbm::Lattice3& lat, const parallel::BlockLattice<lbm::Lattice3>* blocks) {
    patch_.read_moments(lat, blocks);
    last_ = patch_.force(forcing_, markers_);
    lat.clear_force_density();
    patch_.hand_force(lat);
  }
  const ib::ForcingResult& last() const { return last_; }
  std::size_t markers() const { return markers_.size(); }

 private:
  ib::DirectForcing forcing_;
  ib::Markers markers_;
  Patch patch_;
  ib::ForcingResult last_;
};

}  // namespace

RunOutput run_sphere_array(const CaseSpec& c, Progress& progress, const Checkpointing& checkpoints) {
  check_sphere_array_case(c);
  const FluidSpec& f = *c.fluid;
  const FluidSetup s = make_fluid_setup(c);
  const LatticeUnits& u = s.units;
  const Grid& g = s.grid;
  const CellSphere one = cell_sphere(c, u);
  const ParticleSpec& p = *one.particle;
  const double cell = one.cell, a = one.radius, fraction = one.fraction;
  const double load = f.density * f.body_force.x() * cell * cell * cell;
  const double mu = f.density * f.kinematic_viscosity;
  // The velocity scale from the dilute law (or, beyond its range, from the one-sphere drag).
  const double k_scale = fraction <= 0.25 ? analytic::simple_cubic_resistance(fraction) : 1.0;
  check_mach(c, u, load / (6.0 * std::numbers::pi * mu * a * k_scale), "expected superficial velocity");

  lbm::Lattice3 lat = make_lattice<lbm::Lattice3>(s, lbm::BoundarySpec::from_grid(g));
  lat.set_body_force_density(lbm::Lattice3::Vec(u.acceleration_to_lu(f.body_force.x()), 0.0, 0.0));
  ib::RigidMotion3 body;
  body.position = one.centre_lu;
  const double marker_radius = u.length_to_lu(a) - c.ib.retraction;
  ib::Markers markers;
  ib::add_sphere_markers(markers, 0, marker_radius, 1.0, body);
  HeldSpheres sphere(g, forcing_options(c), std::move(markers), body.position, {marker_radius});
  // The superficial velocity: the mean velocity through the cell's face farthest from the sphere.
  auto superficial = [&] { return u.velocity_to_phys(plane_flux(lat, 0, body.position)); };

  RunOutput out;
  out.series.columns = {"t", "superficial_velocity", "drag", "ib_max_slip"};
  auto drag = [&](double U) { return load / (6.0 * std::numbers::pi * mu * a * U); };
  auto record = [&](long step) {
    const double U = superficial();
    out.series.rows.push_back({u.time_to_phys(static_cast<double>(step)), U, drag(U),
                               u.velocity_to_phys(sphere.last().max_slip)});
  };
  run_lattice_loop(
      c, s, lat, progress, record, out, [&](long, const auto* blocks) { sphere.apply(lat, blocks); },
      LoopState{&checkpoints, {}, {}});

  const double U = superficial();
  json m = json::object();
  m["superficial_velocity"] = U;
  m["drag"] = drag(U);
  m["drag_dilute_expansion"] = fraction <= 0.25 ? json(analytic::simple_cubic_resistance(fraction)) : json(nullptr);
  // |K / K_expansion - 1|: the drag's error where the expansion stands in for Zick & Homsy (to
  // 0.07 % at c = 0.125), for the observed order.
  m["drag_error_dilute_expansion"] =
      fraction <= 0.25 ? json(std::abs(drag(U) / analytic::simple_cubic_resistance(fraction) - 1.0)) : json(nullptr);
  double a_eff = NAN;
  try {
    a_eff = analytic::simple_cubic_radius(drag(U), cell);
  } catch (const std::domain_error&) {
  }
  m["effective_radius_shift"] = std::isfinite(a_eff) && fraction <= 0.25 ? json((a_eff - a) / u.dx()) : json(nullptr);
  m["drag_change_last_tenth"] = change_over_last_tenth(out.series.rows, 2);
  m["solid_fraction"] = fraction;
  m["radius_cells"] = u.length_to_lu(a);
  m["marker_radius_cells"] = marker_radius;
  m["markers"] = sphere.markers();
  m["reynolds"] = U * 2.0 * a / f.kinematic_viscosity;
  m["ib_max_slip"] = u.velocity_to_phys(sphere.last().max_slip);
  m["end_time"] = u.time_to_phys(static_cast<double>(s.steps));
  out.summary["lattice"].update(ib_summary(c));
  json pj;
  pj["diameter"] = p.diameter;
  pj["position"] = {p.position.x(), p.position.y(), p.position_z};
  pj["markers"] = sphere.markers();
  pj["fixed"] = true;
  out.summary["particles"] = json::array({pj});
  out.summary["metrics"] = m;
  return out;
}

namespace {

struct Shells {
  analytic::SphericalCouette exact;  // physical units
  Vec3 centre;                       // physical
  const ParticleSpec *inner, *outer;
};

Shells check_spherical_couette_case(const CaseSpec& c) {
  if (c.particles.size() != 2)
    throw InputError("particles", "\"spherical_couette\" needs two concentric spheres (inner turning, outer held)");
  const ParticleSpec* in = &c.particles[0];
  const ParticleSpec* out = &c.particles[1];
  if (in->diameter > out->diameter) std::swap(in, out);
  if (!in->prescribed && !in->fixed)
    throw InputError("particles", "the inner sphere of \"spherical_couette\" must be \"prescribed\" (turning) or fixed");
  if (!out->fixed || out->angular_velocity != 0.0)
    throw InputError("particles", "the outer sphere of \"spherical_couette\" must be \"fixed\" (at rest)");
  const Vec3 a(in->position.x(), in->position.y(), in->position_z), b(out->position.x(), out->position.y(), out->position_z);
  if ((a - b).norm() > 1e-12 * out->diameter)
    throw InputError("particles", "the spheres of \"spherical_couette\" must be concentric");
  if (in->velocity.norm() != 0.0) throw InputError("particles", "the inner sphere of \"spherical_couette\" turns in place (velocity 0)");
  return {{in->diameter / 2, out->diameter / 2, in->angular_velocity, 0.0}, a, in, out};
}

// u . e_phi = (A + B / r^3) rho (rho the distance from the axis), fitted by least squares (Eigen)
// over the nodes of the gap farther than `margin` from both spheres and from the axis, and the
// relative L2 error of u_phi against the exact profile there; physical units.
struct ProfileFit {
  double a = NAN, b = NAN, l2_error = NAN;
  long nodes = 0;
};

ProfileFit fit_profile(const lbm::Lattice3& lat, const LatticeUnits& u, const Shells& sh, double margin) {
  const Grid& g = lat.grid();
  Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  std::vector<std::pair<Vec3, double>> samples;  // offset, u_phi
  for (int z = 0; z < g.nz; ++z)
    for (int y = 0; y < g.ny; ++y)
      for (int x = 0; x < g.nx; ++x) {
        const Vec3 d = Vec3(u.length_to_phys(Grid::node_position(x)), u.length_to_phys(Grid::node_position(y)),
                            u.length_to_phys(Grid::node_position(z))) - sh.centre;
        const double r = d.norm(), rho = std::hypot(d.x(), d.y());
        if (r < sh.exact.r1 + margin || r > sh.exact.r2 - margin || rho < margin) continue;
        const Vec3 v = lat.velocity(x, y, z) * (u.dx() / u.dt());
        const double u_phi = (d.x() * v.y() - d.y() * v.x()) / rho;
        const Eigen::Vector2d row(rho, rho / (r * r * r));
        m += row * row.transpose();
        rhs += row * u_phi;
        samples.emplace_back(d, u_phi);
      }
  ProfileFit f;
  f.nodes = static_cast<long>(samples.size());
  if (samples.size() < 2) return f;
  const Eigen::Vector2d ab = m.ldlt().solve(rhs);
  f.a = ab[0], f.b = ab[1];
  double num = 0.0, den = 0.0;
  for (const auto& [d, u_phi] : samples) {
    const double rho = std::hypot(d.x(), d.y());
    const double exact = sh.exact.azimuthal_velocity(d.norm()) * rho / d.norm();
    num += (u_phi - exact) * (u_phi - exact);
    den += exact * exact;
  }
  f.l2_error = std::sqrt(num / den);
  return f;
}

}  // namespace

RunOutput run_spherical_couette(const CaseSpec& c, Progress& progress, const Checkpointing& checkpoints) {
  const Shells sh = check_spherical_couette_case(c);
  const FluidSpec& f = *c.fluid;
  const FluidSetup s = make_fluid_setup(c);
  const LatticeUnits& u = s.units;
  const Grid& g = s.grid;
  check_mach(c, u, std::abs(sh.exact.omega1) * sh.exact.r1, "inner sphere's surface speed");
  lbm::Lattice3 lat = make_lattice<lbm::Lattice3>(s, lbm::BoundarySpec::from_grid(g));
  // A retraction moves each sphere of markers into its solid: the inner one inwards, the outer
  // one (whose solid lies outside it) outwards.
  ib::RigidMotion3 inner, outer;
  inner.position = outer.position = sh.centre / u.dx();
  inner.angular_velocity = Vec3(0.0, 0.0, u.angular_velocity_to_lu(sh.exact.omega1));
  ib::Markers markers;
  ib::add_sphere_markers(markers, 0, u.length_to_lu(sh.exact.r1) - c.ib.retraction, 1.0, inner);
  ib::add_sphere_markers(markers, 1, u.length_to_lu(sh.exact.r2) + c.ib.retraction, 1.0, outer);
  HeldSpheres spheres(g, forcing_options(c), std::move(markers), inner.position,
                      {u.length_to_lu(sh.exact.r1) - c.ib.retraction, u.length_to_lu(sh.exact.r2) + c.ib.retraction});
  const double mu = f.density * f.kinematic_viscosity;
  auto torque = [&] {  // the inner markers' torque on the fluid (z), physical
    const auto& t = spheres.last().torque_on_fluid_3d;
    return t.empty() ? 0.0 : u.torque_3d_to_phys(t[0].z());
  };

  RunOutput out;
  out.series.columns = {"t", "inner_torque_on_fluid", "ib_max_slip"};
  auto record = [&](long step) {
    out.series.rows.push_back({u.time_to_phys(static_cast<double>(step)), torque(),
                               u.velocity_to_phys(spheres.last().max_slip)});
  };
  run_lattice_loop(
      c, s, lat, progress, record, out, [&](long, const auto* blocks) { spheres.apply(lat, blocks); },
      LoopState{&checkpoints, {}, {}});

  // Beyond the kernel's reach (plus one spacing) from both spheres the flow is the exact one.
  const double margin = (ib::half_width(forcing_options(c).transfer.kernel) + 1.0) * u.dx();
  const ProfileFit fit = fit_profile(lat, u, sh, margin);
  const double b_torque = torque() / (8.0 * std::numbers::pi * mu);
  const double r1_torque = analytic::SphericalCouette::radius_of(fit.a, b_torque, sh.exact.omega1);
  const double r1_fit = analytic::SphericalCouette::radius_of(fit.a, fit.b, sh.exact.omega1);
  const double r2_fit = analytic::SphericalCouette::radius_of(fit.a, fit.b, sh.exact.omega2);
  auto shift = [&](double r, double r0) { return std::isfinite(r) ? json((r - r0) / u.dx()) : json(nullptr); };
  json m = json::object();
  m["inner_torque_on_fluid"] = torque();
  m["inner_torque_on_fluid_analytic"] = -sh.exact.inner_torque(f.density, f.kinematic_viscosity);
  m["torque_error"] = torque() / -sh.exact.inner_torque(f.density, f.kinematic_viscosity) - 1.0;
  m["fit_a"] = fit.a;
  m["fit_b"] = fit.b;
  m["fit_nodes"] = fit.nodes;
  m["l2_error_velocity"] = fit.l2_error;
  m["effective_radius_shift_inner_torque"] = shift(r1_torque, sh.exact.r1);
  m["effective_radius_shift_inner_profile"] = shift(r1_fit, sh.exact.r1);
  m["effective_radius_shift_outer_profile"] = shift(r2_fit, sh.exact.r2);
  m["torque_change_last_tenth"] = change_over_last_tenth(out.series.rows, 1);
  m["inner_radius_cells"] = u.length_to_lu(sh.exact.r1);
  m["markers"] = spheres.markers();
  m["reynolds"] = std::abs(sh.exact.omega1) * sh.exact.r1 * (sh.exact.r2 - sh.exact.r1) / f.kinematic_viscosity;
  m["end_time"] = u.time_to_phys(static_cast<double>(s.steps));
  out.summary["lattice"].update(ib_summary(c));
  json ps = json::array();
  for (const ParticleSpec* p : {sh.inner, sh.outer})
    ps.push_back({{"diameter", p->diameter}, {"position", {p->position.x(), p->position.y(), p->position_z}},
                  {"angular_velocity", p->angular_velocity}, {"held", true}});
  out.summary["particles"] = ps;
  out.summary["metrics"] = m;
  return out;
}

}  // namespace ibdem

namespace ibdem {

namespace {

// S3's case: one prescribed sphere whose velocity points at the wall z = 0 (domain.boundaries.back).
double check_sphere_wall_case(const CaseSpec& c) {
  if (c.particles.size() != 1 || !c.particles[0].prescribed)
    throw InputError("particles", "\"sphere_wall\" needs exactly one particle with \"prescribed\": true");
  const ParticleSpec& p = c.particles[0];
  if (p.velocity.norm() != 0.0 || !(p.velocity_z < 0.0) || p.angular_velocity != 0.0)
    throw InputError("particles.0.velocity", "\"sphere_wall\" moves the sphere towards the wall z = 0: give [0, 0, < 0] "
                                             "and no angular velocity");
  if (c.domain.boundaries.back != "wall")
    throw InputError("domain.boundaries.back", "\"sphere_wall\" needs the wall z = 0 (back: wall)");
  if (!(p.position_z > p.diameter / 2))
    throw InputError("particles.0.position", "the sphere must lie above the wall z = 0 (z > diameter / 2)");
  if (c.gravity.norm() != 0.0 || c.gravity_z != 0.0) throw InputError("gravity", "\"sphere_wall\" has no gravity");
  return -p.velocity_z;
}

}  // namespace

// S3 (BENCHMARKS.md): the instantaneous Stokes problem of a sphere approaching a wall.  The sphere
// is held at the distance h of its centre from the wall z = 0 while its markers move at the
// approach velocity U (the quasi-static view of slow motion: in Stokes flow the force depends on
// the geometry and the boundary velocities at the instant only), until steady.  Its drag
// lambda = F / (6 pi mu a U) against Brenner's (1961) series at h / a; with contact.lubrication
// the correction's force (solver/dem/lubrication.hpp, the DEM's h_c and h_min) is added to the
// resolved one, as the DEM adds it to a moving sphere's load.
RunOutput run_sphere_wall(const CaseSpec& c, Progress& progress, const Checkpointing& checkpoints) {
  const double speed = check_sphere_wall_case(c);
  const FluidSetup s = make_fluid_setup(c);
  const LatticeUnits& u = s.units;
  const Grid& g = s.grid;
  const CellSphere one = cell_sphere(c, u);
  const ParticleSpec& p = *one.particle;
  check_mach(c, u, speed, "sphere speed");
  lbm::Lattice3 lat = make_lattice<lbm::Lattice3>(s, lbm::BoundarySpec::from_grid(g));
  ib::RigidMotion3 body;
  body.position = one.centre_lu;
  body.velocity = Vec3(0.0, 0.0, -u.velocity_to_lu(speed));
  const double a = u.length_to_lu(one.radius), U = u.velocity_to_lu(speed);
  const double marker_radius = a - c.ib.retraction;
  ib::Markers markers;
  ib::add_sphere_markers(markers, 0, marker_radius, 1.0, body);
  HeldSpheres sphere(g, forcing_options(c), std::move(markers), body.position, {marker_radius});
  const double stokes = 6.0 * std::numbers::pi * u.viscosity_lu() * a * U;  // rho_f = 1 on the lattice
  const double gap = body.position.z() - a;                                // lattice spacings
  const dem::LubricationParameters lub = lattice_lubrication(c.contact, u);
  const double correction = -dem::lubrication_force(lub, 3, a, gap, U) / stokes;  // along +z, over 6 pi mu a U
  auto resolved = [&] {
    const auto& f = sphere.last().force_on_fluid_3d;
    return f.empty() ? 0.0 : -f[0].z() / stokes;
  };

  RunOutput out;
  out.series.columns = {"t", "drag_resolved", "ib_max_slip"};
  auto record = [&](long step) {
    out.series.rows.push_back(
        {u.time_to_phys(static_cast<double>(step)), resolved(), u.velocity_to_phys(sphere.last().max_slip)});
  };
  run_lattice_loop(
      c, s, lat, progress, record, out, [&](long, const auto* blocks) { sphere.apply(lat, blocks); },
      LoopState{&checkpoints, {}, {}});

  const double h_over_a = body.position.z() / a;
  const double brenner = analytic::brenner_wall_correction(h_over_a);
  const double drag = resolved() + correction;
  json m = json::object();
  m["h_over_a"] = h_over_a;
  m["gap_cells"] = gap;
  m["drag"] = drag;
  m["drag_resolved"] = resolved();
  m["drag_correction"] = correction;
  m["drag_brenner"] = brenner;
  m["drag_error"] = drag / brenner - 1.0;
  m["drag_resolved_error"] = resolved() / brenner - 1.0;
  m["lubrication"] = c.contact.lubrication;
  m["drag_change_last_tenth"] = change_over_last_tenth(out.series.rows, 1);
  m["radius_cells"] = a;
  m["marker_radius_cells"] = marker_radius;
  m["markers"] = sphere.markers();
  m["reynolds"] = speed * p.diameter / c.fluid->kinematic_viscosity;
  m["ib_max_slip"] = u.velocity_to_phys(sphere.last().max_slip);
  m["end_time"] = u.time_to_phys(static_cast<double>(s.steps));
  out.summary["lattice"].update(ib_summary(c));
  out.summary["particles"] = json::array({{{"diameter", p.diameter},
                                           {"position", {p.position.x(), p.position.y(), p.position_z}},
                                           {"velocity", {0.0, 0.0, p.velocity_z}},
                                           {"markers", sphere.markers()},
                                           {"held", true}}});
  out.summary["metrics"] = m;
  return out;
}

}  // namespace ibdem
