// Markers on a sphere (solver/ib/sphere_markers.hpp): about one lattice spacing apart with an
// equal area each that adds up to the sphere's, no marker much closer to or farther from its
// nearest neighbour than the spacing, and the surface moments of a uniform distribution
// (centroid at the centre, second moment I/3) to O(1/n), the accuracy of an equal-area rule.

#include "solver/ib/sphere_markers.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ibdem::ib {
namespace {

TEST(SphereMarkers, CountGivesAboutOneSpacingSquaredEach) {
  EXPECT_EQ(sphere_marker_count(5.0), 314);  // round(4 pi 25)
  EXPECT_EQ(sphere_marker_count(5.0, 2.0), 79);
  EXPECT_EQ(sphere_marker_count(0.1), 4);    // never fewer than a tetrahedron's worth
  EXPECT_THROW(sphere_marker_count(0.0), std::invalid_argument);
  for (double r : {3.0, 7.5, 12.0}) {
    const int n = sphere_marker_count(r);
    EXPECT_NEAR(sphere_marker_area(r, n), 1.0, 1.0 / n) << r;
    EXPECT_DOUBLE_EQ(n * sphere_marker_area(r, n), 4.0 * std::numbers::pi * r * r);
  }
}

TEST(SphereMarkers, DirectionsAreUnitAndQuasiUniform) {
  for (double r : {3.0, 6.0, 12.0}) {
    const int n = sphere_marker_count(r);
    const auto d = sphere_marker_directions(n);
    ASSERT_EQ(static_cast<int>(d.size()), n);
    const double h = std::sqrt(sphere_marker_area(r, n));
    double nearest_min = 1e300, nearest_max = 0.0;
    for (int i = 0; i < n; ++i) {
      EXPECT_NEAR(d[i].norm(), 1.0, 1e-15);
      double nearest = 1e300;
      for (int j = 0; j < n; ++j)
        if (j != i) nearest = std::min(nearest, r * (d[i] - d[j]).norm());
      nearest_min = std::min(nearest_min, nearest);
      nearest_max = std::max(nearest_max, nearest);
    }
    // Every marker's nearest neighbour within [0.8, 1.1] spacings: no clusters, no holes.
    EXPECT_GT(nearest_min, 0.8 * h) << "R = " << r;
    EXPECT_LT(nearest_max, 1.1 * h) << "R = " << r;
  }
}

TEST(SphereMarkers, SurfaceMomentsOfAUniformDistribution) {
  for (double r : {3.0, 6.0, 12.0}) {
    const int n = sphere_marker_count(r);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
    for (const auto& v : sphere_marker_directions(n)) {
      mean += v;
      second += v * v.transpose();
    }
    mean /= n;
    second /= n;
    EXPECT_NEAR(mean.z(), 0.0, 1e-15);  // the bands' heights are symmetric about the equator
    EXPECT_LT(mean.norm(), 1.0 / n) << "R = " << r;
    EXPECT_LT((second - Eigen::Matrix3d::Identity() / 3.0).norm(), 1.0 / n) << "R = " << r;
  }
}

}  // namespace
}  // namespace ibdem::ib
