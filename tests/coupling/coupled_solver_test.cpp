#include "solver/coupling/coupled_solver.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <vector>

#include "solver/core/mul_add.hpp"
#include "solver/core/parallel.hpp"
#include "solver/coupling/internal_momentum.hpp"
#include "solver/ib/solid_fraction.hpp"

namespace ibdem::coupling {
namespace {

constexpr double kPi = std::numbers::pi;

dem::ContactModel contact_model(double impact_velocity = 0.01) {
  dem::ContactParameters p;
  p.delta_max_over_radius = 0.003;
  p.restitution = 1.0;
  p.friction = 0.0;
  p.impact_velocity = impact_velocity;
  return dem::ContactModel(p);
}

CoupledSolver make_solver(const Grid& g, double tau, const CouplingOptions& opt = {}) {
  lbm::Lattice lat(g, tau, lbm::BoundarySpec::from_grid(g));
  lat.initialise_uniform(1.0, 0.0, 0.0);
  const dem::Box box = dem::Box::closed(g.nx, g.ny, g.periodic_x, g.periodic_y);
  return CoupledSolver(std::move(lat), dem::System(contact_model(), box), opt);
}

// A fixed disk of the given radius (lattice units) and marker count (0: about one per spacing).
BodySpec fixed_disk(const Vec2& position, double radius, int markers = 0) {
  BodySpec b;
  b.position = position;
  b.radius = radius;
  b.markers = markers;
  b.motion = Motion::fixed;
  return b;
}

double max_fluid_speed(const lbm::Lattice& lat) {
  double m = 0.0;
  for (int y = 0; y < lat.grid().ny; ++y)
    for (int x = 0; x < lat.grid().nx; ++x) m = std::max(m, lat.velocity(x, y).norm());
  return m;
}

// A disk dragged at constant velocity through fluid at rest must feel a force against its
// motion (the fluid resists), and by the mirror symmetry of the set-up about the line of motion
// no force across it.  A sign error in the reaction or in Eq. 12 flips the first; a wrong lever
// arm or stencil breaks the second.
TEST(CoupledSolver, DiskDraggedThroughFluidAtRestFeelsForceOpposingItsMotion) {
  const Grid g{96, 48, false, false};
  CoupledSolver s = make_solver(g, 0.8);
  BodySpec b;
  b.position = Vec2(30.0, 24.0);  // on the mirror line y = 24 of the channel
  b.velocity = Vec2(0.02, 0.0);
  b.radius = 6.0;
  b.markers = 38;
  b.motion = Motion::prescribed;
  s.add_body(b);
  for (int n = 0; n < 300; ++n) {
    s.step();
    const HydroLoad& h = s.loads()[0];
    if (n < 2) continue;  // the impulsive start
    ASSERT_LT(h.force.x(), 0.0) << "step " << n;
    ASSERT_LT(std::abs(h.force.y()), 1e-6 * std::abs(h.force.x())) << "step " << n;
    ASSERT_LT(std::abs(h.torque), 1e-6 * std::abs(h.force.x()) * b.radius) << "step " << n;
  }
  // The body moved as prescribed and dragged fluid with it.
  EXPECT_NEAR(s.dem().particles().x[0], 30.0 + 300 * 0.02, 1e-9);
  EXPECT_GT(max_fluid_speed(s.lattice()), 0.5 * 0.02);
}

// Neutrally buoyant (rho_p = rho_f): the buoyant weight vanishes under any gravity, so a disk
// released from rest in fluid at rest stays at rest and the fluid with it.  The rigid-body
// internal-momentum approximation divides by rho_p - rho_f here; the lattice evaluation must
// not produce anything out of nothing.
TEST(CoupledSolver, NeutrallyBuoyantDiskInFluidAtRestStaysAtRest) {
  const Grid g{48, 64, false, false};
  CouplingOptions opt;
  opt.gravity = Vec2(0.0, -1e-4);
  CoupledSolver s = make_solver(g, 0.65, opt);
  BodySpec b;
  b.position = Vec2(21.3, 30.7);  // off the lattice symmetry lines on purpose
  b.radius = 7.5;
  b.density = 1.0;
  s.add_body(b);
  EXPECT_EQ(s.buoyant_weight(0).norm(), 0.0);
  for (int n = 0; n < 400; ++n) s.step();
  const auto& p = s.dem().particles();
  EXPECT_LT(std::hypot(p.u[0], p.v[0]), 1e-14);
  EXPECT_LT(std::abs(p.omega[0]), 1e-14);
  EXPECT_NEAR(p.x[0], 21.3, 1e-12);
  EXPECT_NEAR(p.y[0], 30.7, 1e-12);
  EXPECT_LT(max_fluid_speed(s.lattice()), 1e-14);
}

// What the markers push on the fluid arrives on the lattice in full (the Renormalise wall
// treatment keeps a marker's weights summing to one even next to a wall): the force density
// added to the lattice sums to sum_b F_b ds_b, and so does the lattice's own force field.
TEST(CoupledSolver, TotalSpreadForceEqualsTotalMarkerForce) {
  const Grid g{64, 64, false, false};
  CouplingOptions opt;
  opt.gravity = Vec2(0.0, -2e-4);
  CoupledSolver s = make_solver(g, 0.7, opt);
  BodySpec a;  // settling freely in the open
  a.position = Vec2(20.0, 40.0);
  a.radius = 6.0;
  a.density = 1.5;
  s.add_body(a);
  BodySpec w;  // moving along a wall, its stencils cut by it
  w.position = Vec2(50.0, 7.5);
  w.velocity = Vec2(0.0, 0.01);
  w.angular_velocity = 0.002;
  w.radius = 6.0;
  w.motion = Motion::prescribed;
  s.add_body(w);
  for (int n = 0; n < 50; ++n) {
    s.step();
    const StepDiagnostics& d = s.diagnostics();
    ASSERT_GT(d.marker_force_total.norm(), 0.0);
    const double tol = 1e-12 * (1.0 + d.marker_force_total.norm());
    ASSERT_NEAR(d.spread_force_total.x(), d.marker_force_total.x(), tol) << "step " << n;
    ASSERT_NEAR(d.spread_force_total.y(), d.marker_force_total.y(), tol) << "step " << n;
    double fx = 0.0, fy = 0.0;
    for (int y = 0; y < g.ny; ++y)
      for (int x = 0; x < g.nx; ++x) {
        fx += s.lattice().force_density_x(x, y);
        fy += s.lattice().force_density_y(x, y);
      }
    ASSERT_NEAR(fx, d.marker_force_total.x(), tol) << "step " << n;
    ASSERT_NEAR(fy, d.marker_force_total.y(), tol) << "step " << n;
    // The loads are minus the marker force plus the internal-momentum rate, per body.
    const Vec2 sum_marker = s.loads()[0].marker_force + s.loads()[1].marker_force;
    ASSERT_NEAR(sum_marker.x(), -d.marker_force_total.x(), tol);
    ASSERT_NEAR(sum_marker.y(), -d.marker_force_total.y(), tol);
  }
}

// Density near 1 and velocities in [-1, 1] at every node of g, drawn node by node from rng.
struct Fields {
  std::vector<double> rho, ux, uy;
};
Fields random_fields(const Grid& g, std::mt19937& rng) {
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Fields f{std::vector<double>(g.cells()), std::vector<double>(g.cells()), std::vector<double>(g.cells())};
  for (std::size_t i = 0; i < g.cells(); ++i) {
    f.rho[i] = 1.0 + 0.01 * uni(rng);
    f.ux[i] = uni(rng);
    f.uy[i] = uni(rng);
  }
  return f;
}

// The fast internal-momentum sums agree with the plain ones of ib::disk_fluid_moments on random
// fields to rounding (regrouped sums, another square root: within 1e-14 of the disk's area times
// the largest |rho u|), for disks inside, across a periodic seam, cut by a wall, large and small
// (down to radii under one spacing), and at centres on nodes and on cell corners.
TEST(InternalMomentum, MatchesTheSolidFractionReferenceSums) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  double worst = 0.0;
  for (bool periodic : {false, true}) {
    const Grid g{40, 30, periodic, periodic};
    const auto [rho, ux, uy] = random_fields(g, rng);
    std::vector<std::pair<Vec2, double>> disks;
    for (const Vec2& c : {Vec2(20.3, 14.8), Vec2(1.7, 15.2), Vec2(38.9, 0.6), Vec2(20.0, 15.0), Vec2(20.5, 15.5)})
      for (double r : {0.6, 3.3, 5.0, 7.9, 12.0}) disks.emplace_back(c, r);
    for (int k = 0; k < 300; ++k) disks.emplace_back(Vec2(40.0 * uni(rng), 30.0 * uni(rng)), 0.5 + 12.0 * uni(rng));
    for (const auto& [c, r] : disks) {
      const auto ref = ib::disk_fluid_moments(g, c, r, rho, ux, uy);
      const auto fast = fluid_moments_in_disk(g, c, r, rho, ux, uy);
      // |rho u| < 1.02 on these fields; the sums are over the disk's area.
      const double scale = 1.02 * std::max(ref.volume, 1.0);
      const double err = std::max({std::abs(fast.volume - ref.volume), std::abs(fast.momentum.x() - ref.momentum.x()),
                                   std::abs(fast.momentum.y() - ref.momentum.y()),
                                   std::abs(fast.angular_momentum - ref.angular_momentum) / (r + 1.0)});
      worst = std::max(worst, err / scale);
      EXPECT_LE(err, 1e-14 * scale) << "disk at (" << c.x() << ", " << c.y() << "), radius " << r;
    }
  }
  std::cout << "largest difference from the reference over the disk's area: " << worst << "\n";
}

// On fields of the nodes near the disk only (the patch), the same sums bit for bit.
TEST(InternalMomentum, PatchFieldsGiveTheBitsOfGridFields) {
  std::mt19937 rng(9);
  for (bool periodic : {false, true}) {
    const Grid g{40, 30, periodic, periodic};
    const auto [rho, ux, uy] = random_fields(g, rng);
    // Every node, numbered backwards, as the patch's slots.
    std::vector<std::uint32_t> slot(g.cells());
    std::vector<double> prho(g.cells()), pux(g.cells()), puy(g.cells());
    for (std::size_t n = 0; n < g.cells(); ++n) {
      slot[n] = static_cast<std::uint32_t>(g.cells() - 1 - n);
      prho[slot[n]] = rho[n], pux[slot[n]] = ux[n], puy[slot[n]] = uy[n];
    }
    for (const Vec2& c : {Vec2(20.3, 14.8), Vec2(1.7, 15.2), Vec2(38.9, 0.6), Vec2(20.0, 15.0)}) {
      for (double r : {3.3, 7.9, 5.0}) {
        const auto grid = fluid_moments_in_disk(g, c, r, rho, ux, uy);
        const auto patch = fluid_moments_in_disk(g, c, r, slot, prho, pux, puy);
        EXPECT_EQ(grid.volume, patch.volume);
        EXPECT_EQ(grid.momentum, patch.momentum);
        EXPECT_EQ(grid.angular_momentum, patch.angular_momentum);
      }
    }
  }
}

// The velocity with a force's half step formed node by node gives the sums of a field of it.
TEST(InternalMomentum, ForcedVelocityGivesTheBitsOfItsField) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (bool periodic : {false, true}) {
    const Grid g{40, 30, periodic, periodic};
    const auto [rho, ux, uy] = random_fields(g, rng);
    std::vector<std::uint32_t> slot(g.cells());
    std::vector<double> fx(g.cells()), fy(g.cells()), h(g.cells()), uxf(g.cells()), uyf(g.cells());
    for (std::size_t n = 0; n < g.cells(); ++n) {
      slot[n] = static_cast<std::uint32_t>(n);
      fx[n] = 1e-3 * uni(rng), fy[n] = 1e-3 * uni(rng), h[n] = 0.5 / rho[n];
      uxf[n] = mul_add(fx[n], h[n], ux[n]);
      uyf[n] = mul_add(fy[n], h[n], uy[n]);
    }
    for (const Vec2& c : {Vec2(20.3, 14.8), Vec2(1.7, 15.2), Vec2(38.9, 0.6)}) {
      for (double r : {3.3, 7.9}) {
        const auto field = fluid_moments_in_disk(g, c, r, slot, rho, uxf, uyf);
        const auto formed = fluid_moments_in_disk(g, c, r, slot, rho, ForcedVelocity{ux, uy, fx, fy, h});
        EXPECT_EQ(field.volume, formed.volume);
        EXPECT_EQ(field.momentum, formed.momentum);
        EXPECT_EQ(field.angular_momentum, formed.angular_momentum);
        EXPECT_NE(field.momentum, fluid_moments_in_disk(g, c, r, slot, rho, ux, uy).momentum);  // the force counts
      }
    }
  }
}

// A heavy disk released from rest settles: it accelerates downwards, the fluid's force opposes
// the motion and grows towards the buoyant weight (the drag balance of a terminal velocity).
TEST(CoupledSolver, HeavyDiskSettlesWithDragApproachingItsBuoyantWeight) {
  const Grid g{48, 160, false, false};
  CouplingOptions opt;
  opt.gravity = Vec2(0.0, -1e-5);
  CoupledSolver s = make_solver(g, 0.8, opt);
  BodySpec b;
  b.position = Vec2(24.0, 120.0);  // on the channel's mirror line
  b.radius = 5.0;
  b.density = 1.5;
  b.markers = 32;  // an even count keeps the marker set mirror-symmetric about the vertical
  s.add_body(b);
  const double weight = -s.buoyant_weight(0).y();
  double fy_prev = 0.0;
  for (int n = 1; n <= 6000; ++n) {
    s.step();
    const double fy = s.loads()[0].force.y();
    if (n % 250 == 0 && fy < 0.5 * weight) {  // while far from the balance the drag grows
      EXPECT_GT(fy, fy_prev) << "step " << n;
      fy_prev = fy;
    }
    if (n % 250 == 0) EXPECT_LT(s.dem().particles().v[0], 0.0);
  }
  // By then the speed has levelled off: the drag balances the buoyant weight to within a few
  // per cent (the grid-crossing fluctuation of a D = 10 disk is about that size).
  EXPECT_NEAR(s.loads()[0].force.y(), weight, 0.05 * weight);
  EXPECT_NEAR(s.dem().particles().x[0], 24.0, 1e-9);  // symmetric set-up, no drift
  EXPECT_LT(std::abs(s.dem().particles().omega[0]), 1e-12);
}

// rho_p / rho_f = 1.01, the DKT density ratio: with the internal fluid momentum from the lattice
// the coupled step stays stable (the rigid-body approximation is not, Uhlmann 2005).  Released
// off-centre with a small spin, the disk must settle slowly (speed below the C_D = 1 free-fall
// scale) and the spin must die out rather than grow.
//
// Resolution matters: the diffuse interface forces a shell of fluid about one spacing thick
// outside the interior that the solid fraction counts, and explicitly coupled that extra inertia
// destabilises rotation when the shell's moment of inertia rivals the body's.  With Peskin-4 this
// happens below R = 6 spacings (R = 5 diverges within 100 steps); the DKT case has R = 10.
TEST(CoupledSolver, StableAtDensityRatioNearOne) {
  const double R = 8.0;
  const Grid g{64, 192, false, false};
  CouplingOptions opt;
  opt.gravity = Vec2(0.0, -2e-4);
  CoupledSolver s = make_solver(g, 0.65, opt);
  BodySpec b;
  b.position = Vec2(32.3, 144.0);
  b.angular_velocity = 1e-4;
  b.radius = R;
  b.density = 1.01;
  s.add_body(b);
  const double u_ff = std::sqrt(0.5 * kPi * 0.01 * 2e-4 * 2 * R);
  for (int n = 1; n <= 3000; ++n) {
    s.step();
    const auto& p = s.dem().particles();
    ASSERT_TRUE(std::isfinite(p.v[0]) && std::isfinite(p.omega[0]));
    ASSERT_LT(std::hypot(p.u[0], p.v[0]), u_ff) << "step " << n;
    ASSERT_LT(std::abs(p.omega[0]), 1e-4) << "step " << n;
  }
  EXPECT_LT(s.dem().particles().v[0], 0.0);
  EXPECT_LT(std::abs(s.dem().particles().omega[0]), 1e-5);
}

// Markers of one disk inside another (a contact's overlap zone) are left out of the forcing.
TEST(CoupledSolver, MarkersInsideAnotherDiskAreLeftOut) {
  const Grid g{64, 64, false, false};
  CoupledSolver s = make_solver(g, 0.8);
  const BodySpec a = fixed_disk(Vec2(30.0, 32.0), 6.0, 40);
  s.add_body(a);
  BodySpec b = a;
  b.position = Vec2(30.0 + 2 * 6.0 - 0.01, 32.0);  // overlapping by 0.01
  s.add_body(b);
  s.step();
  EXPECT_LT(s.diagnostics().active_markers, 80u);
  EXPECT_GT(s.diagnostics().active_markers, 70u);
  for (std::size_t k = 0; k < s.markers().size(); ++k) {
    const int other = 1 - s.markers().owner[k];
    const Vec2 c = other == 0 ? a.position : b.position;
    const bool inside = (Vec2(s.markers().x[k], s.markers().y[k]) - c).norm() < 6.0;
    EXPECT_EQ(s.markers().active[k] != 0, !inside) << "marker " << k;
  }
}

// Retraction (CouplingOptions::marker_retraction) puts the markers on a circle r_d inside the
// surface; the body keeps its radius.  A retraction that would put them at or past the centre is
// refused.
TEST(CoupledSolver, RetractedMarkersSitInsideTheSurface) {
  const Grid g{48, 48, true, true};
  CouplingOptions opt;
  opt.marker_retraction = 0.3;
  CoupledSolver s = make_solver(g, 0.8, opt);
  const BodySpec a = fixed_disk(Vec2(24.0, 24.0), 8.0, 50);
  s.add_body(a);
  ASSERT_EQ(s.markers().size(), 50u);
  for (std::size_t k = 0; k < s.markers().size(); ++k)
    EXPECT_NEAR((Vec2(s.markers().x[k], s.markers().y[k]) - a.position).norm(), 7.7, 1e-12) << "marker " << k;
  EXPECT_DOUBLE_EQ(s.dem().particles().radius[0], 8.0);

  opt.marker_retraction = 8.0;
  CoupledSolver t = make_solver(g, 0.8, opt);
  EXPECT_THROW(t.add_body(a), std::invalid_argument);
}

// The diffuse interface imposes no-slip over a band about the markers, so a fixed disk acts
// larger than its radius.  Retracting the markers shrinks that effective disk: in the same
// body-force-driven periodic flow the drag on it is smaller, by a fraction of the order of
// r_d / R (here 0.5 / 6: expect a few per cent, and surely less than 30 %).
TEST(CoupledSolver, RetractingTheMarkersLowersTheDragOfAFixedDisk) {
  auto drag_after = [](double retraction) {
    const Grid g{48, 48, true, true};
    CouplingOptions opt;
    opt.marker_retraction = retraction;
    CoupledSolver s = make_solver(g, 0.8, opt);
    s.lattice().set_body_force_density(2e-6, 0.0);
    s.add_body(fixed_disk(Vec2(24.0, 24.0), 6.0));
    for (int n = 0; n < 1500; ++n) s.step();
    return s.loads()[0].force.x();
  };
  const double surface = drag_after(0.0);
  const double retracted = drag_after(0.5);
  EXPECT_GT(surface, 0.0);  // the flow pushes the disk along +x
  EXPECT_LT(retracted, surface);
  EXPECT_GT(retracted, 0.7 * surface);
}

// A heavy disk dropped onto the bottom wall comes to rest on it through the DEM contact: the
// wall contact is logged, its overlap stays of the order of the calibrated delta_max, and the
// disk never leaves the domain.  Sub-steps are taken only around the contact.
// Many bodies (enough markers, bodies and patch nodes for every threaded loop), some in contact
// with each other and with the bottom wall: one and two threads follow the same trajectory bit for
// bit.
TEST(CoupledSolver, ManyBodiesFollowTheSameTrajectoryOnOneAndTwoThreads) {
  constexpr int per_side = 17;
  const Grid g{280, 280, false, false};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<BodySpec> specs;
  for (int k = 0; k < per_side * per_side; ++k) {
    BodySpec b;
    b.radius = 6.0;
    b.density = 1.5;
    b.markers = 63;
    // Pitch 16, jittered; the first row rests on the wall and one pair almost touches.
    const int i = k % per_side, j = k / per_side;
    b.position = Vec2(12.0 + 16.0 * i + uni(rng), j == 0 ? 6.0 : 12.0 + 16.0 * j + uni(rng));
    if (k == per_side + 1) b.position = specs[per_side].position + Vec2(12.02, 0.0);
    b.velocity = Vec2(0.01 * uni(rng), 0.01 * uni(rng));
    specs.push_back(b);
  }
  ASSERT_GE(static_cast<std::ptrdiff_t>(specs.size()) * 63, parallel_min_markers);
  ASSERT_GE(static_cast<int>(specs.size()), parallel_min_bodies);
  CouplingOptions opt;
  opt.gravity = Vec2(0.0, -2e-4);
  std::vector<std::vector<double>> states;
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    CoupledSolver s = make_solver(g, 0.7, opt);
    for (const BodySpec& b : specs) s.add_body(b);
    for (int n = 0; n < 20; ++n) s.step();
    const dem::Particles& p = s.dem().particles();
    std::vector<double> state;
    for (const auto* v : {&p.x, &p.y, &p.u, &p.v, &p.omega}) state.insert(state.end(), v->begin(), v->end());
    for (const HydroLoad& h : s.loads()) state.insert(state.end(), {h.force.x(), h.force.y(), h.torque});
    for (int y = 0; y < g.ny; ++y)
      for (int x = 0; x < g.nx; ++x) state.push_back(s.lattice().velocity(x, y).x());
    EXPECT_GT(s.dem().active_contacts(), 0);
    states.push_back(std::move(state));
  }
  omp_set_num_threads(1);
  EXPECT_EQ(states[0], states[1]);
}

// Momentum of the whole closed box: the lattice's, minus the fluid the coupling counts as the
// bodies', plus the bodies'.  A step changes it by what the walls give the fluid and the disks
// and by the buoyant weights; the IB forces on the fluid and on the bodies cancel.  A force
// spread but not felt (or felt twice) breaks this at the first step.
Vec2 system_momentum(const CoupledSolver& s) {
  Vec2 m = s.lattice().total_unforced_momentum();
  const dem::Particles& p = s.dem().particles();
  for (int b = 0; b < s.bodies(); ++b) m += p.mass[b] * Vec2(p.u[b], p.v[b]) - s.fluid_momentum_inside(b);
  return m;
}

TEST(CoupledSolver, MomentumOfTheClosedBoxChangesByWallReactionsAndWeightsOnly) {
  const Grid g{120, 100, false, false};
  CouplingOptions opt;
  opt.gravity = Vec2(0.0, -1e-4);
  CoupledSolver s = make_solver(g, 0.7, opt);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int k = 0; k < 12; ++k) {
    BodySpec b;
    b.radius = 6.0;
    b.density = 1.5;
    const int i = k % 6, j = k / 6;
    // The bottom row on the floor, the left column against the wall, the last pair touching.
    b.position = Vec2(i == 0 ? 6.0 : 10.0 + 18.0 * i + uni(rng), j == 0 ? 6.0 : 30.0 + uni(rng));
    if (k == 11) b.position = Vec2(s.dem().particles().x[10] + 12.01, s.dem().particles().y[10]);
    b.velocity = Vec2(0.005 * uni(rng), 0.005 * uni(rng));
    s.add_body(b);
  }
  Vec2 weight = Vec2::Zero();
  for (int b = 0; b < s.bodies(); ++b) weight += s.buoyant_weight(b);
  s.step();  // P^{-1} of the first step is internal; the budget runs from after it
  const Vec2 m0 = system_momentum(s);
  Vec2 external = Vec2::Zero(), wall0 = s.dem().wall_impulse(), fluid_walls = Vec2::Zero();
  const int n = 400;
  for (int k = 0; k < n; ++k) {
    s.step();
    fluid_walls -= s.lattice().wall_momentum_transfer();
    external += weight;
  }
  const Vec2 disk_walls = s.dem().wall_impulse() - wall0;
  EXPECT_GT(disk_walls.y(), 0.1 * std::abs(weight.y()) * n);  // the floor carried the bottom row
  EXPECT_GT(std::abs(fluid_walls.y()), 0.1 * std::abs(weight.y()) * n);
  const Vec2 residual = system_momentum(s) - m0 - external - fluid_walls - disk_walls;
  const double tol = 1e-9 * std::abs(weight.y()) * n;
  EXPECT_LE(std::abs(residual.x()), tol) << residual.transpose();
  EXPECT_LE(std::abs(residual.y()), tol) << residual.transpose();
}

TEST(CoupledSolver, DiskDroppedOnWallIsStoppedByTheContact) {
  const Grid g{40, 40, false, false};
  CouplingOptions opt;
  opt.gravity = Vec2(0.0, -1e-4);
  lbm::Lattice lat(g, 0.8, lbm::BoundarySpec::from_grid(g));
  lat.initialise_uniform(1.0, 0.0, 0.0);
  dem::Box box{static_cast<double>(g.nx), static_cast<double>(g.ny)};
  CoupledSolver s(std::move(lat), dem::System(contact_model(0.01), box), opt);
  BodySpec b;
  b.position = Vec2(20.0, 9.0);
  b.radius = 5.0;
  b.density = 3.0;
  s.add_body(b);
  EXPECT_GT(s.substeps(), 1);
  s.step();
  EXPECT_EQ(s.last_substeps(), 1);  // 4 spacings from the wall at rest: no contact possible
  bool substepped = false;
  for (int n = 0; n < 4500; ++n) {  // it reaches the wall after about 3900 steps
    s.step();
    ASSERT_FALSE(s.check_bodies().has_value()) << *s.check_bodies();
    substepped = substepped || s.last_substeps() == s.substeps();
  }
  EXPECT_TRUE(substepped);
  const auto log = s.dem().contact_log();
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log[0].body_b, dem::wall_body(dem::Wall::bottom));
  EXPECT_GT(log[0].max_overlap, 0.0);
  EXPECT_LT(log[0].max_overlap, 0.05 * b.radius);
  EXPECT_NEAR(s.dem().particles().y[0], b.radius, 0.05 * b.radius);
}

}  // namespace
}  // namespace ibdem::coupling
