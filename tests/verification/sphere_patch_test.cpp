// The patch of nodes about spheres (verification/run/sphere_patch.hpp): about several balls it
// holds every node near any of them once, in runs of consecutive x that the slots agree with; about
// one ball it is the one-centre patch; rebuilt elsewhere it forgets the old nodes.

#include "verification/run/sphere_patch.hpp"

#include <gtest/gtest.h>

#include <set>
#include <vector>

namespace ibdem {
namespace {

// Whether node (x, y, z) is within `reach` of a shell of `b` or, with `inside`, inside its largest
// (the minimum image along periodic axes).
bool near_ball(const Grid& g, const Patch::Ball& b, double reach, bool inside, int x, int y, int z) {
  const int n[3] = {g.nx, g.ny, g.nz};
  const bool periodic[3] = {g.periodic_x, g.periodic_y, g.periodic_z};
  const int at[3] = {x, y, z};
  Vec3 d;
  for (int a = 0; a < 3; ++a) {
    d[a] = Grid::node_position(at[a]) - b.centre[a];
    if (periodic[a]) d[a] -= n[a] * std::round(d[a] / n[a]);
  }
  double largest = 0.0;
  bool near = false;
  for (double r : b.shells) largest = std::max(largest, r), near = near || std::abs(d.norm() - r) <= reach;
  return near || (inside && d.norm() <= largest);
}

// Every node of the grid is in the patch exactly when it is near a ball, each once, and the runs
// cover the slots entry by entry.
void expect_patch_is_the_union(const Patch& p, const std::vector<Patch::Ball>& balls, double reach, bool inside) {
  const Grid& g = p.grid;
  std::size_t count = 0;
  for (int z = 0; z < g.nz; ++z)
    for (int y = 0; y < g.ny; ++y)
      for (int x = 0; x < g.nx; ++x) {
        bool near = false;
        for (const auto& b : balls) near = near || near_ball(g, b, reach, inside, x, y, z);
        EXPECT_EQ(p.slot[g.index(x, y, z)] != Patch::none, near) << x << " " << y << " " << z;
        count += near;
      }
  EXPECT_EQ(p.size, count);
  std::set<std::size_t> entries;
  for (const Patch::Run& r : p.runs)
    for (int i = 0; i < r.count; ++i) {
      EXPECT_EQ(p.slot[g.index(r.x0 + i, r.y, r.z)], r.first + i);
      entries.insert(r.first + i);
    }
  EXPECT_EQ(entries.size(), p.size);
  EXPECT_EQ(p.rho.size(), p.size);
}

TEST(SpherePatch, SeveralBallsGiveTheUnionOfTheirNodesOnce) {
  const Grid g = Grid::box(40, 30, 36, true, false, false);
  Patch p(g);
  const double reach = stencil_reach(ib::Kernel::Peskin4);
  // Two overlapping balls, one across the periodic seam in x, one against the wall z = 0.
  const std::vector<Patch::Ball> balls = {{Vec3(2.0, 15.0, 18.0), {5.0}}, {Vec3(37.0, 13.0, 20.0), {4.5}},
                                          {Vec3(20.0, 15.0, 2.5), {4.0}}};
  p.build(balls, reach, true);
  expect_patch_is_the_union(p, balls, reach, true);
  // Rebuilt about one ball elsewhere (two shells, not the inside): the old nodes are gone.
  const std::vector<Patch::Ball> one = {{Vec3(20.0, 15.0, 18.0), {3.0, 9.0}}};
  p.build(one, reach, false);
  expect_patch_is_the_union(p, one, reach, false);
}

TEST(SpherePatch, OneBallIsTheOneCentrePatch) {
  const Grid g = Grid::box(24, 24, 24, true, true, true);
  const double reach = stencil_reach(ib::Kernel::Peskin4);
  // The ball wraps through every seam.
  const Patch::Ball ball{Vec3(1.0, 23.0, 12.0), {6.0}};
  Patch a(g), b(g);
  a.build(ball.centre, ball.shells, reach, true);
  b.build(std::vector<Patch::Ball>{ball}, reach, true);
  expect_patch_is_the_union(a, {ball}, reach, true);
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (std::size_t k = 0; k < a.runs.size(); ++k) {
    EXPECT_EQ(a.runs[k].x0, b.runs[k].x0);
    EXPECT_EQ(a.runs[k].y, b.runs[k].y);
    EXPECT_EQ(a.runs[k].z, b.runs[k].z);
    EXPECT_EQ(a.runs[k].count, b.runs[k].count);
  }
}

}  // namespace
}  // namespace ibdem
