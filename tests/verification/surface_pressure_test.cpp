// The surface extrapolation reproduces, exactly, fields of the polynomial degree it fits, and uses
// no node inside the band it is told to avoid.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "verification/run/surface_pressure.hpp"

namespace {

using ibdem::Grid;
using ibdem::extrapolate_to_surface;

// A field f(x, y) sampled at the nodes (i + 1/2, j + 1/2), read as v(i, j).
template <class F>
auto sample(const Grid& g, F f) {
  std::vector<double> v(g.cells());
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) v[g.index(i, j)] = f(Grid::node_position(i), Grid::node_position(j));
  return [g, v](int i, int j) { return v.at(g.index(i, j)); };
}

const Grid grid{60, 40};
constexpr double cx = 30.0, cy = 20.0, radius = 10.0, band = 2.0;

TEST(SurfacePressure, QuadraticAlongTheNormalIsExactWithTheQuadraticStencil) {
  // Quadratic in x, linear in y (the interpolation across the normal is linear).
  auto f = [](double x, double y) { return 1.0 + 0.3 * x - 0.02 * x * x + 0.1 * y; };
  const auto v = sample(grid, f);
  for (int skip : {0, 1}) {
    EXPECT_NEAR(extrapolate_to_surface(grid, v, cx, cy, radius, -1, band, 2, skip), f(cx - radius, cy), 1e-12);
    EXPECT_NEAR(extrapolate_to_surface(grid, v, cx, cy, radius, +1, band, 2, skip), f(cx + radius, cy), 1e-12);
  }
  // A centre off the node grid in both directions.
  EXPECT_NEAR(extrapolate_to_surface(grid, v, 30.3, 19.8, 9.6, +1, 1.7, 2), f(30.3 + 9.6, 19.8), 1e-12);
  // The linear stencil is exact only for linear fields: it must miss the quadratic.
  EXPECT_GT(std::abs(extrapolate_to_surface(grid, v, cx, cy, radius, -1, band, 1) - f(cx - radius, cy)), 1e-3);
}

TEST(SurfacePressure, LinearAlongTheNormalIsExactWithTheLinearStencil) {
  auto f = [](double x, double y) { return 2.0 - 0.05 * x + 0.01 * y; };
  const auto v = sample(grid, f);
  EXPECT_NEAR(extrapolate_to_surface(grid, v, cx, cy, radius, -1, band, 1), f(cx - radius, cy), 1e-12);
  EXPECT_NEAR(extrapolate_to_surface(grid, v, cx, cy, radius, +1, band, 1), f(cx + radius, cy), 1e-12);
}

TEST(SurfacePressure, IgnoresEverythingInsideTheBand) {
  // A smooth field outside the band, garbage inside it (and inside the body): the result is the
  // smooth field's value on the surface.
  auto smooth = [](double x, double) { return 1.0 + 0.01 * x * x; };
  auto f = [&](double x, double y) { return std::abs(x - cx) <= radius + band ? 1e6 : smooth(x, y); };
  const auto v = sample(grid, f);
  EXPECT_NEAR(extrapolate_to_surface(grid, v, cx, cy, radius, -1, band, 2), smooth(cx - radius, cy), 1e-10);
  EXPECT_NEAR(extrapolate_to_surface(grid, v, cx, cy, radius, +1, band, 2), smooth(cx + radius, cy), 1e-10);
}

TEST(SurfacePressure, RefusesAStencilOffTheLattice) {
  const auto v = sample(grid, [](double, double) { return 1.0; });
  EXPECT_THROW(extrapolate_to_surface(grid, v, 5.0, cy, 3.0, -1, band, 2), std::invalid_argument);
}

}  // namespace
