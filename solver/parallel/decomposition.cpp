#include "solver/parallel/decomposition.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace ibdem::parallel {

namespace {


// Every block along every axis at least `halo` nodes wide.
bool fits(const Grid& g, const std::array<int, 3>& blocks) {
  const auto n = grid_sizes(g);
  for (int a = 0; a < 3; ++a)
    if (blocks[a] < 1 || (blocks[a] > 1 && n[a] / blocks[a] < halo)) return false;
  return true;
}

Decomposition cut(const Grid& g, const std::array<int, 3>& blocks) {
  Decomposition d;
  d.blocks = blocks;
  const auto n = grid_sizes(g);
  for (int a = 0; a < 3; ++a) {
    const int base = n[a] / blocks[a], extra = n[a] % blocks[a];
    d.starts[a].assign(1, 0);
    for (int i = 0; i < blocks[a]; ++i) d.starts[a].push_back(d.starts[a].back() + base + (i < extra ? 1 : 0));
  }
  return d;
}

std::string counts(const std::array<int, 3>& b, int dimension) {
  std::string s = std::to_string(b[0]) + " x " + std::to_string(b[1]);
  if (dimension == 3) s += " x " + std::to_string(b[2]);
  return s;
}

}  // namespace

std::string Decomposition::describe(int dimension) const { return counts(blocks, dimension); }

int Decomposition::block_of(int axis, int node) const {
  const auto& s = starts[axis];
  return static_cast<int>(std::upper_bound(s.begin() + 1, s.end() - 1, node) - (s.begin() + 1));
}

double cut_area(const Grid& g, const std::array<int, 3>& blocks) {
  const auto n = grid_sizes(g);
  const auto p = grid_periodic(g);
  double area = 0.0;
  for (int a = 0; a < 3; ++a) {
    if (blocks[a] <= 1) continue;
    const double section = static_cast<double>(n[(a + 1) % 3]) * n[(a + 2) % 3];
    area += section * (p[a] ? blocks[a] : blocks[a] - 1);
  }
  return area;
}

Decomposition decompose(const Grid& g, int ranks, const std::array<int, 3>& blocks) {
  const int dimension = g.nz > 1 ? 3 : 2;
  if (ranks < 1) throw std::invalid_argument("the number of ranks is " + std::to_string(ranks) + ", allowed >= 1");
  if (blocks != std::array<int, 3>{0, 0, 0}) {
    if (blocks[0] * blocks[1] * blocks[2] != ranks)
      throw std::invalid_argument("blocks " + counts(blocks, 3) + " are not one per rank of " + std::to_string(ranks));
    if (dimension == 2 && blocks[2] != 1) throw std::invalid_argument("a plane lattice cannot be cut along z");
    if (!fits(g, blocks))
      throw std::invalid_argument("blocks " + counts(blocks, dimension) + " of a " + counts(grid_sizes(g), dimension) +
                                  " lattice would be thinner than " + std::to_string(halo) + " nodes");
    return cut(g, blocks);
  }
  std::array<int, 3> best{0, 0, 0};
  double best_area = std::numeric_limits<double>::infinity();
  // z outermost and x innermost in preference: on equal area the first found has the most cuts
  // along z, then y.
  for (int bx = 1; bx <= ranks; ++bx) {
    if (ranks % bx != 0) continue;
    for (int by = 1; by <= ranks / bx; ++by) {
      if ((ranks / bx) % by != 0) continue;
      const std::array<int, 3> b{bx, by, ranks / (bx * by)};
      if ((dimension == 2 && b[2] != 1) || !fits(g, b)) continue;
      const double area = cut_area(g, b);
      if (area < best_area) {
        best_area = area;
        best = b;
      }
    }
  }
  if (best[0] == 0)
    throw std::invalid_argument(std::to_string(ranks) + " ranks cannot cut a " + counts(grid_sizes(g), dimension) +
                                " lattice into blocks at least " + std::to_string(halo) + " nodes wide");
  return cut(g, best);
}

}  // namespace ibdem::parallel
