// The control-surface load: zero for any uniform state, minus the pressure gradient times the
// enclosed area for a density gradient at rest, and the viscous part with its (1 - 1/(2 tau))
// for a shear stress that grows across the square. Each is exact for the trapezoidal rule
// (the fields are linear), so the bounds are round-off.

#include <gtest/gtest.h>

#include <cmath>

#include "verification/run/control_surface.hpp"

namespace {

using ibdem::Vec2;
namespace d2q9 = ibdem::d2q9;

// The second-order equilibrium (METHOD.md §1) of direction q.
double equilibrium_population(int q, double rho, double ux, double uy) {
  const double eu = d2q9::ex[q] * ux + d2q9::ey[q] * uy;
  return d2q9::w[q] * rho * (1.0 + 3.0 * eu + 4.5 * eu * eu - 1.5 * (ux * ux + uy * uy));
}

double node_centre(int i) { return i + 0.5; }

// The square of the tests: nodes x = 4 ... 15 and y = 4 ... 15 (half_side 5.3 around (10.2, 9.7)
// rounds to those rows and columns), 11 spacings a side.
constexpr double square_cx = 10.2, square_cy = 9.7, half_side = 5.3, side = 11.0;

TEST(ControlSurface, UniformStatesCarryNoLoad) {
  for (const auto& [rho, ux, uy] : {std::array<double, 3>{1.0, 0.0, 0.0}, {1.2, 0.05, -0.02}, {0.9, -0.08, 0.03}}) {
    const auto pop = [&](int q, int, int) { return equilibrium_population(q, rho, ux, uy); };
    const Vec2 f = ibdem::control_surface_load(pop, square_cx, square_cy, half_side, 0.8);
    EXPECT_NEAR(f.x(), 0.0, 1e-14);
    EXPECT_NEAR(f.y(), 0.0, 1e-14);
  }
}

TEST(ControlSurface, DensityGradientAtRestGivesMinusThePressureGradientTimesTheArea) {
  const double g = 1e-3;  // d rho / dx
  const auto pop = [&](int q, int x, int) { return equilibrium_population(q, 1.0 + g * node_centre(x), 0.0, 0.0); };
  for (double tau : {0.55, 1.0}) {  // no stress at equilibrium: tau does not enter
    const Vec2 f = ibdem::control_surface_load(pop, square_cx, square_cy, half_side, tau);
    EXPECT_NEAR(f.x(), -d2q9::cs2 * g * side * side, 1e-14);
    EXPECT_NEAR(f.y(), 0.0, 1e-14);
  }
}

TEST(ControlSurface, ShearStressGrowingAcrossTheSquareGivesItsViscousPartTimesTheArea) {
  // f = f_eq(1, 0) + w_q e_x e_y s y / c_s^4: no mass or momentum, second moment Pi_neq_xy = s y.
  const double s = 2e-4;
  const auto pop = [&](int q, int, int y) {
    return equilibrium_population(q, 1.0, 0.0, 0.0) +
           d2q9::w[q] * d2q9::ex[q] * d2q9::ey[q] * s * node_centre(y) / (d2q9::cs2 * d2q9::cs2);
  };
  for (double tau : {0.55, 0.8, 1.5}) {
    const Vec2 f = ibdem::control_surface_load(pop, square_cx, square_cy, half_side, tau);
    // More x momentum leaves through the top than enters through the bottom: the body that
    // keeps the flow steady is pushed towards -x.
    EXPECT_NEAR(f.x(), -(1.0 - 0.5 / tau) * s * side * side, 1e-15) << "tau " << tau;
    EXPECT_NEAR(f.y(), 0.0, 1e-15) << "tau " << tau;
  }
}

}  // namespace
