// The patch of nodes about spheres (verification/run/sphere_patch.hpp): it holds every node that
// a stencil of a marker on the balls' shells reaches and every cell a sphere covers, each once,
// in runs of consecutive x in the grid's order that the slots agree with, and hardly more; rebuilt
// elsewhere it forgets the old nodes.

#include "verification/run/sphere_patch.hpp"

#include <gtest/gtest.h>

#include <set>
#include <vector>

#include "solver/ib/solid_fraction.hpp"
#include "solver/ib/transfer.hpp"

namespace ibdem {
namespace {

// The nodes the patch must hold: the stencils of markers on every shell (spacing 1, the runs'
// spacing; the stencils as the forcing builds them) and the cells of a sphere of radius
// cover - sqrt(3) / 2 (the cells the fluid inside a sphere is summed over).
std::set<std::size_t> needed(const Grid& g, const std::vector<Patch::Ball>& balls, ib::Kernel kernel) {
  ib::Markers m;
  for (std::size_t k = 0; k < balls.size(); ++k)
    for (const double r : balls[k].shells)
      ib::add_sphere_markers(m, static_cast<int>(k), r, 1.0, ib::RigidMotion3{balls[k].centre});
  ib::Stencils st;
  ib::build_stencils(g, ib::TransferOptions{kernel}, m.x, m.y, m.z, st);
  std::set<std::size_t> nodes(st.node.begin(), st.node.end());
  for (const Patch::Ball& b : balls)
    if (b.cover > 0.0)
      ib::for_each_sphere_cell(g, b.centre, b.cover - 0.5 * std::sqrt(3.0),
                               [&](std::size_t n, double, const Vec3&) { nodes.insert(n); });
  return nodes;
}

// Every needed node has its slot, the patch is at most `slack` larger than that, each node is one
// entry, and the runs cover the slots entry by entry in the grid's order.
void expect_patch_holds(const Patch& p, const std::vector<Patch::Ball>& balls, ib::Kernel kernel, double slack) {
  const Grid& g = p.grid;
  const std::set<std::size_t> nodes = needed(g, balls, kernel);
  for (const std::size_t n : nodes) EXPECT_NE(p.slot[n], Patch::none) << "node " << n;
  EXPECT_LE(static_cast<double>(p.size), (1.0 + slack) * static_cast<double>(nodes.size()));
  std::size_t taken = 0;
  for (const std::uint32_t s : p.slot) taken += s != Patch::none;
  EXPECT_EQ(taken, p.size);
  std::size_t next = 0, previous = 0;
  for (const Patch::Run& r : p.runs) {
    EXPECT_EQ(r.first, next);
    for (int i = 0; i < r.count; ++i) {
      const std::size_t n = g.index(r.x0 + i, r.y, r.z);
      EXPECT_EQ(p.slot[n], r.first + i);
      if (next > 0) EXPECT_GT(n, previous);
      previous = n;
    }
    next += static_cast<std::size_t>(r.count);
  }
  EXPECT_EQ(next, p.size);
  EXPECT_EQ(p.rho.size(), p.size);
}

// The patch takes a node where the cube of half side n/2 about it meets a shell: on the sphere
// runs' spheres (16 cells across, markers one spacing apart) the few nodes between the markers'
// stencils are extra; on small shells with few markers, more (up to a fifth here).
TEST(SpherePatch, HoldsEveryStencilNodeAndCoveredCellOnceAndLittleElse) {
  const Grid g = Grid::box(40, 30, 36, true, false, false);
  Patch p(g);
  // Two overlapping balls, one across the periodic seam in x, one against the wall z = 0.
  const std::vector<Patch::Ball> balls = {{Vec3(2.0, 15.0, 18.0), {5.0}, 5.4 + 0.87},
                                          {Vec3(37.0, 13.0, 20.0), {4.5}, 4.8 + 0.87},
                                          {Vec3(20.0, 15.0, 2.5), {4.0}, 4.3 + 0.87}};
  p.build(balls, ib::Kernel::Peskin4);
  expect_patch_holds(p, balls, ib::Kernel::Peskin4, 0.2);
  // Rebuilt about one ball elsewhere (two shells, no cover, the 3-point kernel): the old nodes
  // are gone.
  const std::vector<Patch::Ball> one = {{Vec3(20.0, 15.0, 18.0), {3.0, 9.0}}};
  p.build(one, ib::Kernel::Roma3);
  expect_patch_holds(p, one, ib::Kernel::Roma3, 0.2);
  // A sphere of the runs' size, retracted as the calibration does, with its cover: the patch is
  // the needed nodes and 6 % more (every node within 2 sqrt(3) + 1/2 of the shell and all inside,
  // the patch before, is 4/3 pi 11.6^3, 1.4 times them).
  const std::vector<Patch::Ball> runs_size = {{Vec3(20.3, 15.2, 18.1), {7.62}, 8.0 + 0.87}};
  p.build(runs_size, ib::Kernel::Peskin4);
  expect_patch_holds(p, runs_size, ib::Kernel::Peskin4, 0.1);
}

TEST(SpherePatch, OneBallWrappingThroughEverySeam) {
  const Grid g = Grid::box(24, 24, 24, true, true, true);
  const Patch::Ball ball{Vec3(1.0, 23.0, 12.0), {6.0}, 6.4 + 0.87};
  Patch p(g);
  p.build(ball, ib::Kernel::Peskin4);
  expect_patch_holds(p, {ball}, ib::Kernel::Peskin4, 0.2);
}

// The force density left in f is zero after every build: handed over (hand_force zeroes it) or
// not (a force computed and dropped), and as the patch grows.
TEST(SpherePatch, ForceFieldIsZeroAfterEveryBuild) {
  const Grid g = Grid::box(32, 32, 32, true, true, false);
  lbm::Lattice3 lat(g, 0.8, lbm::BoundarySpec::from_grid(g));
  lat.initialise_uniform(1.0, Vec3(0.0, 0.0, 0.0));
  ib::DirectForcing forcing(g, ib::ForcingOptions{});
  const auto all_zero = [](const Patch& p) {
    for (const auto& fa : p.f)
      for (std::size_t e = 0; e < p.size; ++e)
        if (fa[e] != 0.0) return false;
    return true;
  };
  Patch p(g);
  double radius = 4.0;
  for (const bool hand_over : {true, false, false, true}) {
    const Patch::Ball ball{Vec3(16.2, 15.7, 16.1), {radius}, radius + 0.87};
    p.build(ball, ib::Kernel::Peskin4);
    EXPECT_TRUE(all_zero(p)) << "radius " << radius;
    ib::Markers m;
    ib::add_sphere_markers(m, 0, radius, 1.0, ib::RigidMotion3{ball.centre, Eigen::Quaterniond::Identity(),
                                                              Vec3(0.0, 0.0, 0.01), Vec3::Zero()});
    p.read_moments(lat);
    p.force(forcing, m);
    EXPECT_FALSE(all_zero(p));  // the markers' force is in f
    if (hand_over) p.hand_force(lat);
    radius += 1.0;  // the next patch is larger
  }
  p.build(Patch::Ball{Vec3(16.2, 15.7, 16.1), {radius}, radius + 0.87}, ib::Kernel::Peskin4);
  EXPECT_TRUE(all_zero(p));
}

}  // namespace
}  // namespace ibdem
