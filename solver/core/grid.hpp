#pragma once
// Cartesian grid indexing. Node (x, y) sits at the cell centre ((x + 1/2) dx, (y + 1/2) dx), so that
// halfway bounce-back puts a wall exactly on the domain boundary x = 0, x = nx dx (METHOD.md §1).

#include <cstddef>

namespace ibdem {

struct Grid {
  int nx = 0;
  int ny = 0;
  bool periodic_x = false;
  bool periodic_y = false;

  std::size_t cells() const { return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny); }
  // Row-major in x: consecutive x are contiguous in memory.
  std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(x);
  }
  int wrap_x(int x) const { return x < 0 ? x + nx : (x >= nx ? x - nx : x); }
  int wrap_y(int y) const { return y < 0 ? y + ny : (y >= ny ? y - ny : y); }
  // Lattice coordinate of node x (the physical position divided by dx).
  static double node_position(int x) { return x + 0.5; }
};

}  // namespace ibdem
