// Collision and forcing properties (METHOD.md §1): the collision conserves mass and momentum, the
// equilibrium is its fixed point, the symmetric and antisymmetric non-equilibrium parts relax at
// 1/tau and 1/tau-, and the split Guo force adds exactly f dt of momentum per step.  Each property
// is checked for both kernels and both collision operators (BGK, TRT).  In a fully periodic box streaming only permutes
// populations, so every global sum below isolates the collision.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "solver/core/archive.hpp"
#include "solver/lbm/lattice.hpp"
#include "tests/lbm/random_state.hpp"

namespace {

using ibdem::Grid;
using ibdem::Vec2;
using ibdem::lbm::BoundarySpec;
using ibdem::lbm::Lattice;
using ibdem::lbm::Relaxation;
using ibdem::lbm::StepKernel;
using KernelParam = std::tuple<StepKernel, Relaxation>;

constexpr double kEps = std::numeric_limits<double>::epsilon();

class CollisionStep : public ::testing::TestWithParam<KernelParam> {};

// TRT at the magic parameter 1/4 (not 3/16, so that tau- = tau at no tau used here).
Lattice periodic_box(int nx, int ny, double tau, const KernelParam& p) {
  const Grid g{nx, ny, true, true};
  Lattice lat(g, tau, BoundarySpec::from_grid(g), ibdem::lbm::Collision{std::get<1>(p), 0.25});
  lat.set_kernel(std::get<0>(p));
  return lat;
}

TEST_P(CollisionStep, ConservesMassAndMomentum) {
  Lattice lat = periodic_box(17, 11, 0.6, GetParam());
  ibdem::lbm::testing::randomise(lat, 1);
  const double m0 = lat.total_mass();
  const Vec2 p0 = lat.total_momentum();
  for (int s = 0; s < 20; ++s) lat.step();
  // Sums of ~1700 terms of order 0.1 per step: round-off of order cells * kEps per step.
  const double tol = 20 * lat.cells() * kEps;
  EXPECT_NEAR(lat.total_mass(), m0, tol * m0);
  EXPECT_NEAR(lat.total_momentum().x(), p0.x(), tol);
  EXPECT_NEAR(lat.total_momentum().y(), p0.y(), tol);
}

TEST_P(CollisionStep, EquilibriumIsAFixedPoint) {
  // A uniform equilibrium is unchanged by streaming, so the step must return it as it was.
  Lattice lat = periodic_box(9, 5, 0.73, GetParam());
  lat.initialise_uniform(1.013, 0.041, -0.027);
  Lattice before = lat;
  lat.step();
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 9; ++x)
      for (int q = 0; q < ibdem::d2q9::Q; ++q)
        EXPECT_NEAR(lat.population(q, x, y), before.population(q, x, y), 4 * kEps);
}

TEST_P(CollisionStep, SingleNodeEquilibriumIsAFixedPoint) {
  // A 1 x 1 periodic lattice streams every population back onto its node: the step is the
  // collision alone, here at an equilibrium with a larger velocity.
  Lattice lat = periodic_box(1, 1, 0.9, GetParam());
  lat.initialise_uniform(0.97, -0.12, 0.08);
  Lattice before = lat;
  lat.step();
  for (int q = 0; q < ibdem::d2q9::Q; ++q)
    EXPECT_NEAR(lat.population(q, 0, 0), before.population(q, 0, 0), 4 * kEps);
}

TEST_P(CollisionStep, NonEquilibriumRelaxesByOneOverTau) {
  // On one node, f+ - f^eq = (1 - 1/tau)(f - f^eq) (Eq. 9) when there is no force.
  const double tau = 0.8;
  Lattice lat = periodic_box(1, 1, tau, GetParam());
  lat.initialise_uniform(1.0, 0.03, 0.01);
  Lattice eq = lat;
  lat.set_population(1, 0, 0, lat.population(1, 0, 0) + 1e-3);
  lat.set_population(3, 0, 0, lat.population(3, 0, 0) + 1e-3);
  lat.set_population(0, 0, 0, lat.population(0, 0, 0) - 2e-3);  // same rho and momentum
  lat.step();
  EXPECT_NEAR(lat.population(1, 0, 0) - eq.population(1, 0, 0), (1 - 1 / tau) * 1e-3, 1e-15);
  EXPECT_NEAR(lat.population(0, 0, 0) - eq.population(0, 0, 0), -(1 - 1 / tau) * 2e-3, 1e-15);
}

TEST_P(CollisionStep, AntisymmetricNonEquilibriumRelaxesByOneOverTauMinus) {
  // An odd perturbation (f_i - f_i' of the pairs 1-3, 2-4, 5-7) with zero mass and momentum is
  // a pure antisymmetric non-equilibrium: it decays by (1 - 1/tau-), with tau- = tau for BGK and
  // 1/2 + Lambda/(tau - 1/2) = 1.125 for TRT at tau = 0.7, Lambda = 1/4.
  const double tau = 0.7;
  Lattice lat = periodic_box(1, 1, tau, GetParam());
  const double tau_minus = std::get<1>(GetParam()) == Relaxation::bgk ? tau : 0.5 + 0.25 / (tau - 0.5);
  EXPECT_NEAR(lat.tau_minus(), tau_minus, 1e-15);
  lat.initialise_uniform(1.0, 0.02, -0.01);
  Lattice eq = lat;
  const double d = 1e-3;
  for (const auto& [q, sign] : {std::pair{1, 1.0}, {3, -1.0}, {2, 1.0}, {4, -1.0}, {5, -1.0}, {7, 1.0}})
    lat.set_population(q, 0, 0, lat.population(q, 0, 0) + sign * d);
  lat.step();
  EXPECT_NEAR(lat.population(1, 0, 0) - eq.population(1, 0, 0), (1 - 1 / tau_minus) * d, 1e-15);
  EXPECT_NEAR(lat.population(7, 0, 0) - eq.population(7, 0, 0), (1 - 1 / tau_minus) * d, 1e-15);
  EXPECT_NEAR(lat.population(0, 0, 0) - eq.population(0, 0, 0), 0.0, 1e-15);
}

TEST_P(CollisionStep, GuoForceAddsExactlyFDtOfMomentumPerStep) {
  Lattice lat = periodic_box(13, 8, 0.65, GetParam());
  ibdem::lbm::testing::randomise(lat, 2);
  const Vec2 body(2e-5, -3e-5);
  lat.set_body_force_density(body.x(), body.y());
  const double cells = static_cast<double>(lat.cells());
  for (int s = 0; s < 10; ++s) {
    lat.clear_force_density();
    ibdem::lbm::testing::random_forces(lat, 100 + s, 30, 1e-4);
    double fx = cells * body.x(), fy = cells * body.y();
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 13; ++x) {
        fx += lat.force_density_x(x, y);
        fy += lat.force_density_y(x, y);
      }
    const Vec2 j0 = lat.total_unforced_momentum();
    lat.step();
    const Vec2 dj = lat.total_unforced_momentum() - j0;
    // Momentum sums of order 1e-1 * cells: the change is exact up to their round-off.
    EXPECT_NEAR(dj.x(), fx, 50 * cells * kEps) << "step " << s;
    EXPECT_NEAR(dj.y(), fy, 50 * cells * kEps) << "step " << s;
  }
}

TEST_P(CollisionStep, ReportedVelocityCarriesTheHalfForceShift) {
  // From rest under a uniform force density the box accelerates uniformly: after n steps
  // sum e_i f_i = n f, so the physical velocity (Eq. 6) is (n + 1/2) f / rho at every node.
  Lattice lat = periodic_box(6, 4, 0.7, GetParam());
  lat.initialise_uniform(1.0, 0.0, 0.0);
  const Vec2 f(1e-5, 4e-6);
  lat.set_body_force_density(f.x(), f.y());
  // The velocity is a sum of nine populations of order 1 divided by rho: each step adds a
  // rounding of order kEps, so the tolerance is a few kEps per step, far below the shift f/2.
  for (int n = 0; n <= 5; ++n) {
    const double tol = 4 * (n + 1) * kEps;
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 6; ++x) {
        const double rho = lat.density(x, y);
        EXPECT_NEAR(rho, 1.0, 16 * kEps);
        EXPECT_NEAR(lat.velocity(x, y).x(), (n + 0.5) * f.x() / rho, tol);
        EXPECT_NEAR(lat.velocity(x, y).y(), (n + 0.5) * f.y() / rho, tol);
        EXPECT_NEAR(lat.unforced_velocity(x, y).x(), n * f.x() / rho, tol);
      }
    lat.step();
  }
}

TEST_P(CollisionStep, FieldForceMatchesEquivalentBodyForce) {
  // The same uniform force density given through the field or as a body force gives one state.
  Lattice a = periodic_box(7, 6, 0.65, GetParam());
  ibdem::lbm::testing::randomise(a, 3);
  Lattice b = a;
  a.set_body_force_density(3e-5, 1e-5);
  for (int s = 0; s < 3; ++s) {
    b.clear_force_density();
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < 7; ++x) b.add_force_density(x, y, 3e-5, 1e-5);
    a.step();
    b.step();
  }
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 7; ++x)
      for (int q = 0; q < ibdem::d2q9::Q; ++q)
        EXPECT_NEAR(a.population(q, x, y), b.population(q, x, y), 8 * kEps);
}

TEST(ForceField, ClearResetsEveryTouchedNode) {
  const Grid g{20, 10, true, true};
  Lattice lat(g, 0.7, BoundarySpec::from_grid(g));
  ibdem::lbm::testing::random_forces(lat, 5, 50, 1.0);
  lat.add_force_density(19, 9, 1.0, 1.0);
  lat.add_force_density(0, 0, 1.0, 1.0);
  lat.clear_force_density();
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 20; ++x) {
      EXPECT_EQ(lat.force_density_x(x, y), 0.0);
      EXPECT_EQ(lat.force_density_y(x, y), 0.0);
    }
}

// A run of values along a row, zeros among them, is the field and the forced ranges (both in the
// checkpoint) of adding its non-zero nodes one by one; a run of zeros marks nothing.
TEST(ForceField, RunOfARowAddsAndMarksAsItsNonZeroNodes) {
  const Grid g{20, 4, false, true};
  Lattice one(g, 0.7, BoundarySpec::from_grid(g));
  Lattice run = one;
  const std::vector<double> fx = {0.0, 0.0, 1e-5, 0.0, -2e-5, 0.0, 0.0, 3e-5, 0.0};
  const std::vector<double> fy = {0.0, 0.0, 0.0, 0.0, 1e-5, 0.0, 4e-5, 0.0, 0.0};
  const std::vector<double> zeros(6, 0.0);
  for (int pass = 0; pass < 2; ++pass) {  // the second on top of the first
    run.add_force_density_run(1, 5, static_cast<int>(fx.size()), fx.data(), fy.data());
    run.add_force_density_run(2, 3, static_cast<int>(zeros.size()), zeros.data(), zeros.data());
    for (std::size_t i = 0; i < fx.size(); ++i)
      if (fx[i] != 0.0 || fy[i] != 0.0) one.add_force_density(5 + static_cast<int>(i), 1, fx[i], fy[i]);
    ibdem::Archive a, b;
    one.save(a);
    run.save(b);
    EXPECT_EQ(a.finish(), b.finish()) << "pass " << pass;
  }
  run.clear_force_density();
  EXPECT_EQ(run.force_density_x(9, 1), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Kernels, CollisionStep,
                         ::testing::Combine(::testing::Values(StepKernel::fused, StepKernel::reference,
                                                              StepKernel::in_place),
                                            ::testing::Values(Relaxation::bgk, Relaxation::trt)),
                         [](const auto& info) {
                           return std::string(ibdem::lbm::kernel_name(std::get<0>(info.param))) +
                                  (std::get<1>(info.param) == Relaxation::trt ? "_trt" : "_bgk");
                         });

}  // namespace
