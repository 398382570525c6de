// The lubrication correction's force law (METHOD.md §7, solver/dem/lubrication.hpp): its
// near-contact limits for spheres and disks, the continuity at the cut-off, the hold below h_min,
// the reduced radius of equal and unequal pairs, that it only dissipates, and its validation.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "solver/dem/lubrication.hpp"

namespace ibdem::dem {
namespace {

LubricationParameters lubrication_on(double cutoff, double minimum) {
  LubricationParameters p;
  p.enabled = true;
  p.cutoff = cutoff;
  p.minimum = minimum;
  p.viscosity = 0.1;
  return p;
}

TEST(Lubrication, NearContactIsTheLeadingOrderResistance) {
  const LubricationParameters p = lubrication_on(1.0, 1e-12);
  const double a = 6.0, u = 0.01, mu = p.viscosity;
  for (double gap : {1e-4, 1e-6}) {
    // Spheres: F h / (6 pi mu a^2 U) -> 1 at a wall (a* = a), (3/2) pi mu a^2/h for two equal spheres.
    EXPECT_NEAR(-lubrication_force(p, 3, a, gap, u) * gap / (6.0 * std::numbers::pi * mu * a * a * u), 1.0, 2.0 * gap);
    EXPECT_NEAR(-lubrication_force(p, 3, reduced_radius(a, a), gap, u) * gap / (1.5 * std::numbers::pi * mu * a * a * u), 1.0,
                2.0 * gap);
    // Disks per unit depth: F (h/a)^(3/2) / (3 sqrt(2) pi mu U) -> 1 (the film's Reynolds equation).
    const double disk = -lubrication_force(p, 2, a, gap, u) * std::pow(gap / a, 1.5) / (3.0 * std::sqrt(2.0) * std::numbers::pi * mu * u);
    EXPECT_NEAR(disk, 1.0, 2.0 * std::pow(gap, 1.5));
  }
}

TEST(Lubrication, ContinuousAtTheCutOffHeldBelowTheMinimumOffWhenDisabled) {
  const LubricationParameters p = lubrication_on(1.5, 0.05);
  for (int dim : {2, 3}) {
    const double a = 5.0, u = 0.02;
    EXPECT_EQ(lubrication_force(p, dim, a, 1.5, u), 0.0);
    EXPECT_EQ(lubrication_force(p, dim, a, 2.0, u), 0.0);
    const double just_inside = lubrication_force(p, dim, a, 1.5 * (1.0 - 1e-9), u);
    EXPECT_LT(just_inside, 0.0);
    EXPECT_LT(std::abs(just_inside), 1e-7 * std::abs(lubrication_force(p, dim, a, 0.75, u)));
    // The force grows monotonically as the gap closes, down to h_min, then is held.
    double previous = 0.0;
    for (double gap = 1.4; gap > 0.05; gap *= 0.8) {
      const double f = lubrication_force(p, dim, a, gap, u);
      EXPECT_LT(f, previous) << "dimension " << dim << ", gap " << gap;
      previous = f;
    }
    EXPECT_EQ(lubrication_force(p, dim, a, 0.01, u), lubrication_force(p, dim, a, 0.05, u));
    EXPECT_EQ(lubrication_force(p, dim, a, -0.1, u), lubrication_force(p, dim, a, 0.05, u));  // overlapping
    LubricationParameters off = p;
    off.enabled = false;
    EXPECT_EQ(lubrication_force(off, dim, a, 0.1, u), 0.0);
  }
}

TEST(Lubrication, OpposesTheRelativeNormalMotionAndOnlyDissipates) {
  const LubricationParameters p = lubrication_on(2.0, 0.01);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> gap(-0.5, 3.0), speed(-0.1, 0.1), radius(1.0, 20.0);
  for (int k = 0; k < 2000; ++k) {
    const double u = speed(rng), h = gap(rng), a_i = radius(rng), a_j = radius(rng);
    for (int dim : {2, 3}) {
      const double f = lubrication_force(p, dim, reduced_radius(a_i, a_j), h, u);
      EXPECT_LE(f * u, 0.0);  // power of the pair force on the relative motion: never positive
      EXPECT_TRUE(std::isfinite(f));
    }
  }
}

TEST(Lubrication, ReducedRadius) {
  EXPECT_DOUBLE_EQ(reduced_radius(4.0, 4.0), 2.0);
  EXPECT_DOUBLE_EQ(reduced_radius(2.0, 6.0), 1.5);
  EXPECT_NEAR(reduced_radius(3.0, 1e12), 3.0, 1e-10);  // a very large body tends to a wall's a* = a
}

TEST(Lubrication, ValidationRefusesValuesOutOfRange) {
  LubricationParameters p = lubrication_on(1.0, 0.01);
  EXPECT_NO_THROW(p.validate());
  p.minimum = 1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = lubrication_on(-1.0, 0.01);
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = lubrication_on(1.0, 0.01);
  p.viscosity = 0.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p.enabled = false;
  EXPECT_NO_THROW(p.validate());  // nothing to check when off
}

}  // namespace
}  // namespace ibdem::dem
