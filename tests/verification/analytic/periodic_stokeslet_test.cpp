// Hasimoto's periodic Stokeslet: independent of its splitting, periodic, free of divergence, its
// value at the origin the leading coefficient of the dilute array's drag (periodic_array.hpp's
// series, an independent source), the free Stokeslet as the cell grows; the pair's mobility and
// the hydrodynamic radii that invert it.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "verification/analytic/brenner.hpp"
#include "verification/analytic/periodic_array.hpp"
#include "verification/analytic/periodic_stokeslet.hpp"

namespace ibdem::analytic {
namespace {

Eigen::Matrix3d free_stokeslet(const Eigen::Vector3d& r) {
  const double d = r.norm();
  return (Eigen::Matrix3d::Identity() + r * r.transpose() / (d * d)) / d;
}

Eigen::Matrix3d whole(const Eigen::Vector3d& r, double cell, double xi = 0.0) {
  return periodic_stokeslet_regular(r, cell, xi) + free_stokeslet(r);
}

TEST(PeriodicStokeslet, TheSplittingDoesNotChangeIt) {
  const double cell = 2.0;
  for (const Eigen::Vector3d& r : {Eigen::Vector3d(0.2, 0.4, 0.3), Eigen::Vector3d(0.0, 0.0, 0.0),
                                  Eigen::Vector3d(0.0, 0.0, 0.3), Eigen::Vector3d(0.9, -0.7, 0.95)}) {
    const Eigen::Matrix3d ref = periodic_stokeslet_regular(r, cell);
    for (double xi : {1.0, 2.5, 4.0}) {
      const Eigen::Matrix3d s = periodic_stokeslet_regular(r, cell, xi);
      EXPECT_LT((s - ref).cwiseAbs().maxCoeff(), 1e-12 * ref.cwiseAbs().maxCoeff()) << "xi " << xi << " r " << r.transpose();
    }
  }
}

TEST(PeriodicStokeslet, AtTheOriginItIsTheDiluteArraysLeadingSlowing) {
  // One sphere of radius a a cell settles at 1 - 1.7601 c^(1/3) + ... times its Stokes velocity;
  // the images' flow at the sphere, times 3a/4, is that leading term (given to five digits).
  const double cell = 1.0, c = 1e-12;
  const double series = (1.0 - 1.0 / simple_cubic_resistance(c)) / std::cbrt(c);
  const Eigen::Matrix3d s = periodic_stokeslet_regular(Eigen::Vector3d::Zero(), cell);
  const double coefficient = -0.75 * s(0, 0) * cell / std::cbrt(4.0 * std::numbers::pi / 3.0);
  EXPECT_NEAR(coefficient, series, 3e-5 * series);
  EXPECT_LT((s - s(0, 0) * Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-13);  // isotropic
}

TEST(PeriodicStokeslet, IsPeriodicAndSymmetric) {
  const double cell = 1.0;
  const Eigen::Vector3d r(0.15, -0.3, 0.2);
  const Eigen::Matrix3d s = whole(r, cell);
  for (const Eigen::Vector3d& shift : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(1, 1, 1)})
    EXPECT_LT((whole(r + cell * shift, cell) - s).cwiseAbs().maxCoeff(), 1e-11) << shift.transpose();
  EXPECT_LT((whole(-r, cell) - s).cwiseAbs().maxCoeff(), 1e-11);
  EXPECT_LT((s - s.transpose()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(PeriodicStokeslet, ItsFlowIsFreeOfDivergence) {
  const double cell = 1.0, h = 1e-4;
  const Eigen::Vector3d r(0.31, 0.12, -0.24);
  for (int j = 0; j < 3; ++j) {  // the flow of a force along j
    double div = 0.0, scale = 0.0;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(i);
      const double d = (whole(r + e, cell)(i, j) - whole(r - e, cell)(i, j)) / (2.0 * h);
      div += d, scale += std::abs(d);
    }
    EXPECT_LT(std::abs(div), 1e-6 * scale) << "force along " << j;
  }
}

TEST(PeriodicStokeslet, InALargeCellTheImagesAreAUniformSlowing) {
  // Far from every image their flow at r differs from the one at the origin by O(r^2 / L^3).
  const double cell = 1000.0;
  const Eigen::Vector3d r(1.0, 0.5, -0.5);
  const Eigen::Matrix3d at_origin = periodic_stokeslet_regular(Eigen::Vector3d::Zero(), cell);
  EXPECT_LT((periodic_stokeslet_regular(r, cell) - at_origin).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_NEAR(at_origin(1, 1) * cell, periodic_stokeslet_regular(Eigen::Vector3d::Zero(), 1.0)(1, 1), 1e-12);
}

TEST(PeriodicPair, InALargeCellItIsStimsonAndJefferysPair) {
  const double a = 1.0, l = 3.0, cell = 1e4;
  EXPECT_NEAR(periodic_pair_mobility(a, l, cell), 1.0 / stimson_jeffery_correction(l / a), 1e-3);
  // The images slow each sphere of the pair more than one sphere's images slow it, less than twice.
  const double small_cell = 20.0, own = 1.0 - 1.0 / simple_cubic_resistance(4.0 * std::numbers::pi / 3.0 / 8000.0);
  const double slowing = 1.0 / stimson_jeffery_correction(l / a) - periodic_pair_mobility(a, l, small_cell);
  EXPECT_GT(slowing, own);
  EXPECT_LT(slowing, 2.0 * own);
}

TEST(PeriodicPair, HydrodynamicRadiiInvertTheMobilities) {
  const double a = 0.05, cell = 1.0, l = 0.15;
  for (double ah : {0.045, 0.05, 0.0548, 0.06}) {
    const double one = a / ah / simple_cubic_resistance(4.0 * std::numbers::pi * ah * ah * ah / 3.0);
    EXPECT_NEAR(periodic_sphere_hydrodynamic_radius(one, a, cell), ah, 1e-11);
    EXPECT_NEAR(periodic_pair_hydrodynamic_radius(a / ah * periodic_pair_mobility(ah, l, cell), a, l, cell), ah, 1e-11);
  }
  EXPECT_THROW(periodic_sphere_hydrodynamic_radius(10.0, a, cell), std::domain_error);
}

TEST(PeriodicPair, RejectsOverlappingSpheresAndSeparationsBeyondTheCell) {
  EXPECT_THROW(periodic_pair_mobility(0.05, 0.1, 1.0), std::invalid_argument);
  EXPECT_THROW(periodic_pair_mobility(0.05, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(periodic_stokeslet_regular(Eigen::Vector3d::Zero(), 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace ibdem::analytic
