#include "solver/ib/solid_fraction.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <vector>

namespace ibdem::ib {
namespace {


double total_fraction(const Grid& g, const Vec2& c, double R) {
  std::vector<double> alpha(g.cells(), 0.0);
  add_disk_solid_fraction(g, c, R, alpha);
  double s = 0.0;
  for (double a : alpha) {
    EXPECT_GE(a, 0.0);
    EXPECT_LE(a, 1.0);
    s += a;
  }
  return s;
}

TEST(SolidFraction, TotalIsTheDiskAreaAtRandomSubCellCentres) {
  const Grid g{64, 64, false, false};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  double worst = 0.0;
  for (double R : {10.0, 12.5}) {
    for (int k = 0; k < 50; ++k) {
      const Vec2 c(32.0 + u01(rng), 31.0 + u01(rng));
      const double rel = std::abs(total_fraction(g, c, R) / (std::numbers::pi * R * R) - 1.0);
      worst = std::max(worst, rel);
      // The corner formula errs by a fraction of a cell on each of the ~2 pi R cut cells and the
      // errors largely cancel; 0.2 % of the area is ~1 cell of 314 (R = 10).
      EXPECT_LT(rel, 2e-3) << "R = " << R << " centre " << c.transpose();
    }
  }
  std::cout << "worst relative area error (corner formula, R = 10 and 12.5): " << worst << "\n";
}

TEST(SolidFraction, CornerFormulaAgreesWithSubSampling) {
  const Vec2 c(20.37, 19.81);
  const double R = 10.0;
  double max_cell = 0.0, sum_level = 0.0, sum_sampled = 0.0;
  for (int j = 5; j < 35; ++j)
    for (int i = 5; i < 35; ++i) {
      const double a = cell_solid_fraction(c, R, i, j);
      const double b = cell_solid_fraction_sampled(c, R, i, j, 200);
      max_cell = std::max(max_cell, std::abs(a - b));
      sum_level += a;
      sum_sampled += b;
    }
  // Per cell the corner formula is only first-order accurate in how a curved or corner-cutting
  // interface is split; it stays within a few hundredths of a cell.
  EXPECT_LT(max_cell, 0.06);
  EXPECT_NEAR(sum_sampled, std::numbers::pi * R * R, 0.05);  // sampling error O(1/n^2) per cut cell
  EXPECT_NEAR(sum_level, sum_sampled, 0.5);
}

TEST(SolidFraction, ExactForAStraightInterfaceAndTrivialCells) {
  // A huge disk is locally a straight line: x = X0 - R + ... ; the cell [0,1]^2 is cut by the
  // vertical line x = 0.3 through two opposite edges.
  const double R = 1e7;
  const Vec2 c(0.3 + R, 0.5);
  EXPECT_NEAR(cell_solid_fraction(c, R, 0, 0), 0.7, 1e-6);
  const Vec2 small(10.5, 10.5);
  EXPECT_EQ(cell_solid_fraction(small, 5.0, 10, 10), 1.0);
  EXPECT_EQ(cell_solid_fraction(small, 5.0, 17, 10), 0.0);
}

TEST(SolidFraction, WrapsAcrossPeriodicSeamAndStopsAtWalls) {
  const double R = 10.0;
  const Grid periodic{50, 50, true, true};
  const double interior = total_fraction(periodic, Vec2(25.2, 25.7), R);
  EXPECT_NEAR(total_fraction(periodic, Vec2(1.2, 49.7), R), interior, 1e-9);
  // Against a wall, the part of the disk beyond it (half the disk here) is not counted.
  const Grid walled{50, 50, false, false};
  EXPECT_NEAR(total_fraction(walled, Vec2(0.0, 25.0), R), 0.5 * interior, 0.5);
}

TEST(SolidFraction, FluidMomentsOfUniformAndRigidlyRotatingFields) {
  for (bool periodic : {false, true}) {
    const Grid g{60, 60, periodic, periodic};
    const Vec2 c = periodic ? Vec2(2.3, 58.6) : Vec2(30.3, 29.6);
    const double R = 12.5, omega = 0.003, rho0 = 1.02;
    const Vec2 U(0.01, -0.02);
    std::vector<double> rho(g.cells(), rho0), ux(g.cells()), uy(g.cells());
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        ux[g.index(i, j)] = U.x();
        uy[g.index(i, j)] = U.y();
      }
    const DiskFluidMoments m = disk_fluid_moments(g, c, R, rho, ux, uy);
    EXPECT_NEAR(m.volume, std::numbers::pi * R * R, 2e-3 * std::numbers::pi * R * R);
    EXPECT_NEAR((m.momentum - rho0 * m.volume * U).norm(), 0.0, 1e-12);
    // Uniform flow carries angular momentum rho V (centroid - X_p) x U, and the centroid of the
    // alpha-weighted cells lies within a hundredth of a cell of X_p.
    EXPECT_NEAR(m.angular_momentum, 0.0, 1e-2 * rho0 * U.norm() * m.volume);

    // Rigid rotation about the disk centre, u = omega x (x - X_p), written with the minimum image.
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        double dx = i + 0.5 - c.x(), dy = j + 0.5 - c.y();
        if (periodic) {
          dx -= g.nx * std::round(dx / g.nx);
          dy -= g.ny * std::round(dy / g.ny);
        }
        ux[g.index(i, j)] = -omega * dy;
        uy[g.index(i, j)] = omega * dx;
      }
    const DiskFluidMoments r = disk_fluid_moments(g, c, R, {}, ux, uy);
    // int (x - X_p) x (omega x (x - X_p)) dA = omega pi R^4 / 2; the lattice sum weights cut
    // cells at their centres, an O(dx / R) relative error.
    const double exact = omega * std::numbers::pi * std::pow(R, 4) / 2.0;
    EXPECT_NEAR(r.angular_momentum, exact, 1e-2 * exact) << "periodic " << periodic;
    EXPECT_NEAR(r.momentum.norm(), 0.0, 1e-3 * omega * R * r.volume);
  }
}

}  // namespace
}  // namespace ibdem::ib

namespace ibdem::ib {
namespace {

// The eight-corner formula for a sphere: 1 deep inside, 0 far outside, the cells' fractions near
// the sampled ones, and their sum the sphere's volume, wherever the sphere sits (and across seams).
// The formula misses the volume by a curvature term, -3 % at 3.3 cells of radius; from 6 cells
// up the sum is within 1 %.
TEST(SphereSolidFraction, CellsSumToTheVolumeOfTheSphere) {
  const Grid g = Grid::box(24, 24, 24, true, true, true);
  for (const Vec3& c : {Vec3(12.0, 12.0, 12.0), Vec3(11.37, 12.81, 12.05), Vec3(0.4, 23.7, 5.2)})
    for (double R : {6.0, 8.7, 12.2}) {
      double volume = 0.0, worst = 0.0;
      for_each_sphere_cell(g, c, R, [&](std::size_t, double a, const Vec3& arm) {
        volume += a;
        const Vec3 corner = c + arm - Vec3(0.5, 0.5, 0.5);
        const int i = static_cast<int>(std::lround(corner.x())), j = static_cast<int>(std::lround(corner.y())),
                  k = static_cast<int>(std::lround(corner.z()));
        worst = std::max(worst, std::abs(a - cell_solid_fraction_sampled(c, R, i, j, k, 16)));
        if (arm.norm() + 0.87 < R) {
          EXPECT_DOUBLE_EQ(a, 1.0);
        }
      });
      const double exact = 4.0 * std::numbers::pi * R * R * R / 3.0;
      EXPECT_NEAR(volume, exact, 0.01 * exact) << "R = " << R;
      EXPECT_LT(worst, 0.2) << "R = " << R;
    }
  EXPECT_DOUBLE_EQ(cell_solid_fraction(Vec3(12.0, 12.0, 12.0), 3.0, 20, 20, 20), 0.0);
}

// The sweep over a sphere's cells takes each corner's distance once for the eight cubes that
// share it: its fractions are cell_solid_fraction's to the bit, each cell visited once and none
// with alpha > 0 left out, also where a wall cuts the sphere and where it wraps.
TEST(SphereSolidFraction, SweepGivesTheCellFormulasBitsForEveryCoveredCell) {
  for (const bool periodic : {true, false}) {
    const Grid g = Grid::box(20, 22, 24, periodic, periodic, periodic);
    for (const Vec3& c : {Vec3(11.37, 12.81, 12.05), Vec3(0.4, 21.7, 5.2)}) {
      const double R = 6.3;
      std::vector<int> visits(g.cells(), 0);
      std::size_t seen = 0;
      for_each_sphere_cell(g, c, R, [&](std::size_t n, double a, const Vec3& arm) {
        const Vec3 corner = c + arm - Vec3(0.5, 0.5, 0.5);
        const int i = static_cast<int>(std::lround(corner.x())), j = static_cast<int>(std::lround(corner.y())),
                  k = static_cast<int>(std::lround(corner.z()));
        EXPECT_EQ(a, cell_solid_fraction(c, R, i, j, k)) << i << " " << j << " " << k;
        ++visits[n];
        ++seen;
      });
      std::size_t covered = 0;
      for (int k = -8; k < 32; ++k)
        for (int j = -8; j < 30; ++j)
          for (int i = -8; i < 28; ++i) {
            const bool in = i >= 0 && i < g.nx && j >= 0 && j < g.ny && k >= 0 && k < g.nz;
            if ((periodic || in) && cell_solid_fraction(c, R, i, j, k) > 0.0) ++covered;
          }
      EXPECT_EQ(seen, covered) << "periodic " << periodic;
      EXPECT_LE(*std::max_element(visits.begin(), visits.end()), 1);
    }
  }
}

}  // namespace
}  // namespace ibdem::ib
