#include "solver/ib/markers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

namespace ibdem::ib {
namespace {


TEST(Markers, DiskMarkersEvenlySpacedOnThePerimeter) {
  Markers m;
  const RigidMotion body{Vec2(30.0, 40.0), 0.3, Vec2::Zero(), 0.0};
  const double R = 12.5;
  const int n = 60;
  EXPECT_EQ(add_disk_markers(m, 0, R, n, body), 0u);
  ASSERT_EQ(m.size(), static_cast<std::size_t>(n));
  double total_ds = 0.0;
  for (int b = 0; b < n; ++b) {
    const double dx = m.x[b] - 30.0, dy = m.y[b] - 40.0;
    EXPECT_NEAR(std::hypot(dx, dy), R, 1e-12);
    // Marker b sits at polar angle theta + 2 pi b / N_L.
    const double expected = 0.3 + 2.0 * std::numbers::pi * b / n;
    EXPECT_NEAR(std::remainder(std::atan2(dy, dx) - expected, 2.0 * std::numbers::pi), 0.0, 1e-12);
    EXPECT_DOUBLE_EQ(m.ds[b], std::numbers::pi * 2.0 * R / n);  // Delta s = pi D / N_L
    total_ds += m.ds[b];
    EXPECT_EQ(m.owner[b], 0);
    EXPECT_EQ(m.active[b], 1);
  }
  EXPECT_NEAR(total_ds, 2.0 * std::numbers::pi * R, 1e-10);
  // Neighbouring markers are one chord apart.
  const double chord = 2.0 * R * std::sin(std::numbers::pi / n);
  for (int b = 0; b < n; ++b) {
    const int c = (b + 1) % n;
    EXPECT_NEAR(std::hypot(m.x[c] - m.x[b], m.y[c] - m.y[b]), chord, 1e-12);
  }
}

TEST(Markers, MoveWithTheBodyAndRigidTargetVelocity) {
  Markers m;
  add_disk_markers(m, 0, 10.0, 40, RigidMotion{Vec2(20.0, 20.0), 0.0, Vec2::Zero(), 0.0});
  add_disk_markers(m, 1, 5.0, 20, RigidMotion{Vec2(60.0, 20.0), 0.0, Vec2::Zero(), 0.0});
  EXPECT_EQ(m.owners(), 2);
  const std::vector<RigidMotion> bodies = {
      RigidMotion{Vec2(21.5, 18.0), 0.7, Vec2(0.01, -0.02), 0.003},
      RigidMotion{Vec2(60.0, 20.0), -1.1, Vec2::Zero(), -0.002}};
  // Many small moves then the final one: positions depend on the final state only.
  for (int s = 0; s < 100; ++s) {
    RigidMotion b = bodies[0];
    b.angle = 0.007 * s;
    move_markers(m, 0, b);
  }
  move_markers(m, bodies);
  for (std::size_t b = 0; b < m.size(); ++b) {
    const RigidMotion& body = bodies[m.owner[b]];
    const double c = std::cos(body.angle), s = std::sin(body.angle);
    const Vec2 arm(c * m.body_x[b] - s * m.body_y[b], s * m.body_x[b] + c * m.body_y[b]);
    EXPECT_NEAR(m.x[b], body.position.x() + arm.x(), 1e-12);
    EXPECT_NEAR(m.y[b], body.position.y() + arm.y(), 1e-12);
    EXPECT_NEAR(m.arm_x[b], m.x[b] - body.position.x(), 1e-12);
    EXPECT_NEAR(m.arm_y[b], m.y[b] - body.position.y(), 1e-12);
    const Vec2 target = body.velocity + cross(body.angular_velocity, arm);
    EXPECT_NEAR(m.u_target[b], target.x(), 1e-15);
    EXPECT_NEAR(m.v_target[b], target.y(), 1e-15);
  }
  EXPECT_THROW(move_markers(m, std::span<const RigidMotion>(bodies.data(), 1)),
               std::invalid_argument);
}

TEST(Markers, RejectsBadInput) {
  Markers m;
  EXPECT_THROW(add_disk_markers(m, 0, 0.0, 60, {}), std::invalid_argument);
  EXPECT_THROW(add_disk_markers(m, 0, 10.0, 2, {}), std::invalid_argument);
  EXPECT_THROW(add_disk_markers(m, -1, 10.0, 60, {}), std::invalid_argument);
  EXPECT_EQ(m.size(), 0u);
}

TEST(Markers, MaskLeavesOutMarkersInsideAnotherDisk) {
  const Grid grid{100, 100, false, false};
  Markers m;
  const double R = 10.0;
  // Two disks overlapping by 2 lattice units along x.
  const std::vector<Disk> disks = {Disk{Vec2(40.0, 50.0), R}, Disk{Vec2(58.0, 50.0), R}};
  for (int k = 0; k < 2; ++k)
    add_disk_markers(m, k, R, 64, RigidMotion{disks[k].centre, 0.0, Vec2::Zero(), 0.0});
  mask_markers_inside_disks(m, disks, grid);
  int masked = 0;
  for (std::size_t b = 0; b < m.size(); ++b) {
    const Disk& other = disks[1 - m.owner[b]];
    const bool inside = std::hypot(m.x[b] - other.centre.x(), m.y[b] - other.centre.y()) < R;
    EXPECT_EQ(m.active[b], inside ? 0 : 1) << "marker " << b;
    masked += inside;
  }
  // Each disk has the arc |phi| < acos(0.9) inside the other (the chord is at 9 = R - overlap/2):
  // about 64 * 2 acos(0.9) / (2 pi) = 9.2 markers each, give or take one from the discrete spacing.
  EXPECT_NEAR(masked, 2.0 * 64.0 * std::acos(0.9) / std::numbers::pi, 2.0);
  // Separated disks: every marker is active again.
  const std::vector<Disk> apart = {disks[0], Disk{Vec2(70.0, 50.0), R}};
  move_markers(m, 1, RigidMotion{apart[1].centre, 0.0, Vec2::Zero(), 0.0});
  mask_markers_inside_disks(m, apart, grid);
  for (auto a : m.active) EXPECT_EQ(a, 1);
}

TEST(Markers, MaskUsesMinimumImageAcrossPeriodicSeam) {
  const Grid grid{100, 60, true, false};
  Markers m;
  const std::vector<Disk> disks = {Disk{Vec2(5.0, 30.0), 8.0}, Disk{Vec2(91.0, 30.0), 8.0}};
  for (int k = 0; k < 2; ++k)
    add_disk_markers(m, k, 8.0, 48, RigidMotion{disks[k].centre, 0.0, Vec2::Zero(), 0.0});
  mask_markers_inside_disks(m, disks, grid);
  int masked = 0;
  for (auto a : m.active) masked += a == 0;
  EXPECT_GT(masked, 0);  // centres 14 apart through the seam, radii sum 16
}

// Spheres: the cap of each inside the other (beyond the plane halfway between equal spheres, of
// height h = R - d / 2 and area 2 pi R h, h / 2R of the sphere) is left out, here across a
// periodic seam; apart, every marker is active again.
TEST(Markers, MaskLeavesOutMarkersInsideAnotherSphere) {
  const Grid grid = Grid::box(64, 48, 48, true, false, false);
  const double R = 8.0;
  const std::vector<Sphere> spheres = {Sphere{Vec3(4.0, 24.0, 24.0), R}, Sphere{Vec3(62.0, 24.0, 24.0), R}};
  Markers m;
  for (int k = 0; k < 2; ++k) add_sphere_markers(m, k, R, 1.0, RigidMotion3{spheres[k].centre});
  mask_markers_inside_spheres(m, spheres, grid);
  int masked = 0;
  for (std::size_t b = 0; b < m.size(); ++b) {
    const Vec3& other = spheres[1 - m.owner[b]].centre;
    double dx = m.x[b] - other.x();
    dx -= 64.0 * std::round(dx / 64.0);
    const bool inside = Vec3(dx, m.y[b] - other.y(), m.z[b] - other.z()).norm() < R;
    EXPECT_EQ(m.active[b], inside ? 0 : 1) << "marker " << b;
    masked += inside;
  }
  // Centres 6 apart through the seam: h = 5, 5 / 16 of each sphere's markers.
  EXPECT_NEAR(masked, static_cast<double>(m.size()) * 5.0 / 16.0, 0.02 * static_cast<double>(m.size()));
  move_markers(m, 1, RigidMotion3{Vec3(30.0, 24.0, 24.0)});
  const std::vector<Sphere> apart = {spheres[0], Sphere{Vec3(30.0, 24.0, 24.0), R}};
  mask_markers_inside_spheres(m, apart, grid);
  for (auto a : m.active) EXPECT_EQ(a, 1);
}

// The binned mask must leave out exactly the markers its all-pairs twin leaves out (STYLE.md:
// fast path, reference path, equivalence test): random polydisperse disks, many overlapping,
// in walled and periodic grids, some pressed beyond a wall, with retracted markers.
TEST(Markers, BinnedMaskEqualsAllPairsMask) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const Grid grids[] = {{120, 90, false, false}, {120, 90, true, false}, {90, 120, true, true},
                        {40, 40, true, true}, {400, 300, false, false}};
  int masked_total = 0;
  for (const Grid& g : grids) {
    for (int rep = 0; rep < 4; ++rep) {
      const int n = g.nx == 400 ? 12 : 60;
      std::vector<Disk> disks;
      Markers m;
      for (int k = 0; k < n; ++k) {
        const double r = 2.0 + 6.0 * uni(rng);
        const Vec2 c(-2.0 + (g.nx + 4.0) * uni(rng), -2.0 + (g.ny + 4.0) * uni(rng));
        disks.push_back({c, r});
        add_disk_markers(m, k, r - 0.4 * uni(rng), 8 + static_cast<int>(40 * uni(rng)),
                         RigidMotion{c, 6.0 * uni(rng), Vec2::Zero(), 0.0});
      }
      Markers fast = m, plain = m;
      std::fill(fast.active.begin(), fast.active.end(), std::uint8_t{0});  // every marker is decided anew
      mask_markers_inside_disks(fast, disks, g);
      mask_markers_inside_disks_reference(plain, disks, g);
      ASSERT_EQ(fast.active, plain.active) << "grid " << g.nx << " x " << g.ny << ", repetition " << rep;
      for (auto a : plain.active) masked_total += a == 0;
    }
  }
  EXPECT_GT(masked_total, 500);  // the configurations overlap enough to test the mask
}

}  // namespace
}  // namespace ibdem::ib
