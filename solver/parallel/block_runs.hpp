#pragma once
// Values at the nodes of runs along x of the whole lattice (the patch about immersed bodies),
// each node's computed by the rank whose block owns it and all-gathered, so that every rank holds
// the values of every run: what the immersed boundary reads of the fluid on several processes
// (the coupled solver of disks, the patches of spheres).  A node's values are the arithmetic of
// its own populations, so they are the serial run's bit for bit whoever computes them.

#include <algorithm>
#include <cstddef>
#include <vector>

#include "solver/parallel/block_lattice.hpp"
#include "solver/parallel/communicator.hpp"

namespace ibdem::parallel {

// Nodes x0 .. x1 of the whole lattice's row (y, z), whose values go to entries first ..
// first + x1 - x0 of the caller's arrays.
struct RunExtent {
  int y = 0, z = 0, x0 = 0, x1 = -1;
  std::size_t first = 0;
};

// What one gather sends and receives, kept from one step to the next.
struct RunBuffers {
  std::vector<double> mine;
  std::vector<std::vector<double>> all;
};

// For runs 0 .. runs - 1 (`extent(k)`: run k's RunExtent): `compute(ly, lz, lx0, width, out)`
// writes `fields` values of `width` consecutive own nodes of the block's lattice from (lx0, ly,
// lz), field by field (out[f * width + i]); then every rank's values reach every rank, and
// `store(entry, width, values)` receives those of entries entry .. entry + width - 1 in the same
// layout, run by run and along each run by the blocks that hold it.  Collective.
template <class L, class Extent, class Compute, class Store>
void all_gather_runs(const BlockLattice<L>& b, std::size_t runs, int fields, Extent extent, Compute compute,
                     Store store, RunBuffers& buf) {
  const std::array<int, 3>& o = b.origin();
  const int ox1 = o[0] + b.extent(0) - 1;
  std::vector<double>& mine = buf.mine;
  mine.clear();
  for (std::size_t k = 0; k < runs; ++k) {
    const RunExtent r = extent(k);
    const int x0 = std::max(r.x0, o[0]), x1 = std::min(r.x1, ox1);
    if (x0 > x1 || !b.owns(x0, r.y, r.z)) continue;
    const int width = x1 - x0 + 1;
    const std::size_t at = mine.size();
    mine.resize(at + static_cast<std::size_t>(fields) * static_cast<std::size_t>(width));
    compute(b.local_coordinate(1, r.y), L::D == 3 ? b.local_coordinate(2, r.z) : 0, b.local_coordinate(0, x0), width,
            mine.data() + at);
  }
  parallel::all_gather(mine, buf.all);
  const Decomposition& d = b.decomposition();
  std::vector<std::size_t> next(buf.all.size(), 0);
  for (std::size_t k = 0; k < runs; ++k) {
    const RunExtent r = extent(k);
    const int by = d.block_of(1, r.y), bz = L::D == 3 ? d.block_of(2, r.z) : 0;
    for (int bx = d.block_of(0, r.x0); bx < d.blocks[0] && d.start(0, bx) <= r.x1; ++bx) {
      const int x0 = std::max(r.x0, d.start(0, bx)), x1 = std::min(r.x1, d.start(0, bx) + d.extent(0, bx) - 1);
      const int owner = d.rank_of({bx, by, bz});
      const int width = x1 - x0 + 1;
      store(r.first + static_cast<std::size_t>(x0 - r.x0), width, buf.all[owner].data() + next[owner]);
      next[owner] += static_cast<std::size_t>(fields) * static_cast<std::size_t>(width);
    }
  }
}

}  // namespace ibdem::parallel
