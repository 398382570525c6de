// The bins must offer every point within reach of a query (minimum image along periodic axes),
// in walled and periodic boxes, boxes one or two cells wide, sparse boxes (coarsened cells) and
// positions beyond an edge; compared with the plain distance test over all points.

#include "solver/core/point_bins.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace ibdem {
namespace {

double min_image(double d, bool periodic, double length) {
  return periodic ? d - length * std::nearbyint(d / length) : d;
}

TEST(PointBins, OffersEveryPointWithinReach) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  struct Case {
    double w, h;
    bool px, py;
    int n;
    double reach, outside;
  };
  const Case cases[] = {
      {100.0, 80.0, false, false, 300, 4.0, 3.0},  // walled, positions beyond the edges
      {100.0, 80.0, true, false, 300, 4.0, 0.0},   // periodic in x
      {100.0, 80.0, true, true, 300, 9.0, 0.0},    // doubly periodic
      {20.0, 100.0, true, true, 100, 9.0, 0.0},    // two cells across x
      {9.5, 9.5, true, true, 10, 4.6, 0.0},        // one cell each way
      {400.0, 300.0, false, false, 20, 5.0, 1.0},  // sparse: coarsened cells
  };
  int found_total = 0, seam_total = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE("box " + std::to_string(c.w) + " x " + std::to_string(c.h));
    std::vector<double> x(c.n), y(c.n);
    for (int i = 0; i < c.n; ++i) {
      x[i] = -c.outside + (c.w + 2.0 * c.outside) * uni(rng);
      y[i] = -c.outside + (c.h + 2.0 * c.outside) * uni(rng);
    }
    PointBins bins;
    bins.build(x, y, c.w, c.h, c.px, c.py, c.reach);
    EXPECT_LE(bins.cells_x() * bins.cells_y(), 4 * c.n + 64);
    for (int q = 0; q < 200; ++q) {
      const double qx = -c.outside + (c.w + 2.0 * c.outside) * uni(rng);
      const double qy = -c.outside + (c.h + 2.0 * c.outside) * uni(rng);
      std::set<int> offered;
      bins.for_each_near(qx, qy, [&](int i) { offered.insert(i); });
      for (int i = 0; i < c.n; ++i) {
        const double dx = min_image(x[i] - qx, c.px, c.w), dy = min_image(y[i] - qy, c.py, c.h);
        if (dx * dx + dy * dy >= c.reach * c.reach) continue;
        ++found_total;
        if (std::abs(x[i] - qx) > c.reach || std::abs(y[i] - qy) > c.reach) ++seam_total;
        EXPECT_TRUE(offered.count(i)) << "point " << i << " within reach of (" << qx << ", " << qy << ")";
      }
    }
  }
  // The sample must exercise the search, across periodic seams too.
  EXPECT_GT(found_total, 1000);
  EXPECT_GT(seam_total, 20);
}

TEST(PointBins, NonFinitePositionsAreNotBinnedAndFindNothing) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> x = {1.0, nan, 2.0}, y = {1.0, 1.0, std::numeric_limits<double>::infinity()};
  PointBins bins;
  bins.build(x, y, 10.0, 10.0, false, false, 3.0);
  std::vector<int> offered;
  bins.for_each_near(1.5, 1.5, [&](int i) { offered.push_back(i); });
  EXPECT_EQ(offered, std::vector<int>{0});
  offered.clear();
  bins.for_each_near(nan, 1.5, [&](int i) { offered.push_back(i); });
  EXPECT_TRUE(offered.empty());
}

}  // namespace
}  // namespace ibdem
