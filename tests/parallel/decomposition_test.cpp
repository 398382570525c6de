// The cut of a lattice into blocks (solver/parallel/decomposition.hpp) and the lattice of one
// block (block_lattice.hpp's block_grid): sizes, uneven cuts, the choice of the counts, refusals.

#include "solver/parallel/decomposition.hpp"

#include <gtest/gtest.h>

#include <numeric>
#include <stdexcept>

#include "solver/parallel/block_lattice.hpp"

namespace ibdem::parallel {
namespace {

TEST(Decomposition, UnevenCutsGiveTheFirstBlocksOneNodeMore) {
  const Decomposition d = decompose(Grid{23, 10}, 3, {3, 1, 1});
  EXPECT_EQ(d.starts[0], (std::vector<int>{0, 8, 16, 23}));
  EXPECT_EQ(d.extent(0, 0), 8);
  EXPECT_EQ(d.extent(0, 2), 7);
  EXPECT_EQ(d.starts[1], (std::vector<int>{0, 10}));
  EXPECT_EQ(d.starts[2], (std::vector<int>{0, 1}));
}

TEST(Decomposition, RanksNumberTheBlocksXFastest) {
  const Decomposition d = decompose(Grid::box(8, 8, 8, false, false, false), 8, {2, 2, 2});
  for (int r = 0; r < 8; ++r) EXPECT_EQ(d.rank_of(d.coordinates(r)), r);
  EXPECT_EQ(d.coordinates(1), (std::array<int, 3>{1, 0, 0}));
  EXPECT_EQ(d.coordinates(2), (std::array<int, 3>{0, 1, 0}));
  EXPECT_EQ(d.coordinates(4), (std::array<int, 3>{0, 0, 1}));
}

TEST(Decomposition, EveryNodeHasOneOwner) {
  const Grid g = Grid::box(23, 10, 9, false, true, false);
  const Decomposition d = decompose(g, 12, {3, 2, 2});
  std::vector<int> nodes(12, 0);
  for (int z = 0; z < g.nz; ++z)
    for (int y = 0; y < g.ny; ++y)
      for (int x = 0; x < g.nx; ++x) {
        const int r = d.owner(x, y, z);
        ASSERT_GE(r, 0);
        ASSERT_LT(r, 12);
        const auto b = d.coordinates(r);
        // The owner's block holds the node along every axis.
        EXPECT_LE(d.start(0, b[0]), x);
        EXPECT_LT(x, d.start(0, b[0]) + d.extent(0, b[0]));
        EXPECT_LE(d.start(1, b[1]), y);
        EXPECT_LT(y, d.start(1, b[1]) + d.extent(1, b[1]));
        EXPECT_LE(d.start(2, b[2]), z);
        EXPECT_LT(z, d.start(2, b[2]) + d.extent(2, b[2]));
        ++nodes[r];
      }
  // Uneven along x (8, 8, 7), even along y (5, 5) and z (5, 4).
  EXPECT_EQ(nodes[d.rank_of({0, 0, 0})], 8 * 5 * 5);
  EXPECT_EQ(nodes[d.rank_of({2, 1, 1})], 7 * 5 * 4);
  EXPECT_EQ(std::accumulate(nodes.begin(), nodes.end(), 0), 23 * 10 * 9);
}

TEST(Decomposition, ChoosesTheLeastCutArea) {
  // A 400 x 100 plane: cutting x (faces of 100 nodes) beats cutting y (faces of 400).
  EXPECT_EQ(decompose(Grid{400, 100}, 4).blocks, (std::array<int, 3>{4, 1, 1}));
  // A square: 2 x 2 (two faces of 100) beats slabs (three faces of 100).
  EXPECT_EQ(decompose(Grid{100, 100}, 4).blocks, (std::array<int, 3>{2, 2, 1}));
  // A periodic axis has as many faces as blocks: along the walled axis one face fewer.
  EXPECT_EQ(decompose(Grid{100, 100, true, false}, 2).blocks, (std::array<int, 3>{1, 2, 1}));
  // A cube of 8 ranks: 2 x 2 x 2.
  EXPECT_EQ(decompose(Grid::box(64, 64, 64, false, false, false), 8).blocks, (std::array<int, 3>{2, 2, 2}));
}

TEST(Decomposition, TiesKeepRowsAlongXWhole) {
  // 2 ranks in a square box: x, y or z cut alike; z is chosen, then y.
  EXPECT_EQ(decompose(Grid::box(32, 32, 32, false, false, false), 2).blocks, (std::array<int, 3>{1, 1, 2}));
  EXPECT_EQ(decompose(Grid{32, 32}, 2).blocks, (std::array<int, 3>{1, 2, 1}));
}

TEST(Decomposition, CutAreaCountsTheFaces) {
  const Grid g = Grid::box(10, 20, 30, true, false, false);
  EXPECT_DOUBLE_EQ(cut_area(g, {1, 1, 1}), 0.0);
  EXPECT_DOUBLE_EQ(cut_area(g, {2, 1, 1}), 2.0 * 20 * 30);  // periodic: two faces
  EXPECT_DOUBLE_EQ(cut_area(g, {1, 3, 1}), 2.0 * 10 * 30);
  EXPECT_DOUBLE_EQ(cut_area(g, {1, 1, 2}), 1.0 * 10 * 20);
}

TEST(Decomposition, RefusesWhatDoesNotFit) {
  // Blocks thinner than the halo.
  EXPECT_THROW(decompose(Grid{7, 3}, 4, {4, 1, 1}), std::invalid_argument);
  EXPECT_NO_THROW(decompose(Grid{8, 3}, 4, {4, 1, 1}));
  // More ranks than blocks of two nodes.
  try {
    decompose(Grid{4, 4}, 5);
    FAIL() << "5 ranks on a 4 x 4 lattice";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "5 ranks cannot cut a 4 x 4 lattice into blocks at least 2 nodes wide");
  }
  // Counts that are not one block per rank, or a cut along z of a plane.
  EXPECT_THROW(decompose(Grid{40, 40}, 4, {2, 1, 1}), std::invalid_argument);
  EXPECT_THROW(decompose(Grid{40, 40}, 2, {1, 1, 2}), std::invalid_argument);
  EXPECT_THROW(decompose(Grid{40, 40}, 0), std::invalid_argument);
}

TEST(BlockGrid, HaloOnTheCutSidesOnly) {
  // 3 blocks along a walled x, 2 along a periodic y.
  const Grid whole{30, 20, false, true};
  const Decomposition d = decompose(whole, 6, {3, 2, 1});
  std::array<int, 3> below{}, above{};
  // The first block along x: no halo below (the wall), halo above; both sides along periodic y.
  Grid g = block_grid(whole, d, d.rank_of({0, 0, 0}), below, above);
  EXPECT_EQ(below, (std::array<int, 3>{0, halo, 0}));
  EXPECT_EQ(above, (std::array<int, 3>{halo, halo, 0}));
  EXPECT_EQ(g.nx, 10 + halo);
  EXPECT_EQ(g.ny, 10 + 2 * halo);
  EXPECT_EQ(g.nz, 1);
  // A cut axis is not periodic in the block: its halo sides are walls of the block's lattice.
  EXPECT_FALSE(g.periodic_x);
  EXPECT_FALSE(g.periodic_y);
  // The middle block: halo on both sides along x.
  g = block_grid(whole, d, d.rank_of({1, 1, 0}), below, above);
  EXPECT_EQ(below[0], halo);
  EXPECT_EQ(above[0], halo);
  EXPECT_EQ(g.nx, 10 + 2 * halo);
  // An axis that is not cut keeps its extent and periodicity.
  g = block_grid(whole, decompose(whole, 3, {3, 1, 1}), 0, below, above);
  EXPECT_EQ(g.ny, 20);
  EXPECT_TRUE(g.periodic_y);
}

}  // namespace
}  // namespace ibdem::parallel
