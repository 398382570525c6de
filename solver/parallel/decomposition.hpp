#pragma once
// The cut of a lattice into blocks, one per process: b_a blocks along axis a (slabs, pencils or
// boxes), their product the number of ranks.  Along an axis of n nodes in b blocks the first
// n mod b blocks have one node more than the others (floor(n / b)), so cuts are uneven whenever
// b does not divide n.  Ranks number the blocks x fastest, then y, then z.
//
// Every block is at least `halo` nodes wide along a cut axis: a block's halo (two layers, see
// block_lattice.hpp) then comes from its neighbour alone.

#include <array>
#include <string>
#include <vector>

#include "solver/core/grid.hpp"

namespace ibdem::parallel {

// Layers of nodes a block keeps of each neighbour (solver/parallel/block_lattice.hpp).
inline constexpr int halo = 2;

// A grid's node counts and periodic flags by axis (x, y, z).
inline std::array<int, 3> grid_sizes(const Grid& g) { return {g.nx, g.ny, g.nz}; }
inline std::array<bool, 3> grid_periodic(const Grid& g) { return {g.periodic_x, g.periodic_y, g.periodic_z}; }

struct Decomposition {
  std::array<int, 3> blocks{1, 1, 1};
  // starts[a][i]: the first node of block i along axis a; starts[a][blocks[a]] = n_a.
  std::array<std::vector<int>, 3> starts;

  int ranks() const { return blocks[0] * blocks[1] * blocks[2]; }
  std::array<int, 3> coordinates(int rank) const {
    return {rank % blocks[0], (rank / blocks[0]) % blocks[1], rank / (blocks[0] * blocks[1])};
  }
  int rank_of(const std::array<int, 3>& b) const { return b[0] + blocks[0] * (b[1] + blocks[1] * b[2]); }
  int start(int axis, int block) const { return starts[axis][block]; }
  // The block along `axis` that holds node `node`, and the rank of the block of a node.
  int block_of(int axis, int node) const;
  int owner(int x, int y, int z = 0) const { return rank_of({block_of(0, x), block_of(1, y), block_of(2, z)}); }
  int extent(int axis, int block) const { return starts[axis][block + 1] - starts[axis][block]; }
  // "2 x 1" or "1 x 2 x 2".
  std::string describe(int dimension) const;
};

// Nodes of the cut faces between blocks: along each cut axis its cross-section times the number
// of faces (b_a - 1, or b_a on a periodic axis, whose last block borders the first).
double cut_area(const Grid& g, const std::array<int, 3>& blocks);

// The decomposition of `g` into `ranks` blocks.  `blocks` all zero: chosen, the factorisation
// with the least cut area whose blocks are all at least `halo` wide, fewer cuts along x then y
// on a tie (rows along x stay whole); otherwise the given counts.  Throws std::invalid_argument
// with a one-line reason if none fits (more ranks than blocks of `halo` nodes) or the given
// counts do not multiply to `ranks`, cut z on a plane grid, or make a block thinner than `halo`.
Decomposition decompose(const Grid& g, int ranks, const std::array<int, 3>& blocks = {0, 0, 0});

}  // namespace ibdem::parallel
