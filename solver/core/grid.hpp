#pragma once
// Cartesian grid indexing, two or three dimensions.  Node (x, y, z) sits at the cell centre
// ((x + 1/2) dx, (y + 1/2) dx, (z + 1/2) dx), so that halfway bounce-back puts a wall exactly on
// the domain boundary x = 0, x = nx dx (METHOD.md §1).  A plane grid has nz = 1 and z = 0.

#include <cstddef>

namespace ibdem {

struct Grid {
  int nx = 0;
  int ny = 0;
  bool periodic_x = false;
  bool periodic_y = false;
  int nz = 1;
  bool periodic_z = false;

  // A three-dimensional grid (the aggregate order above keeps Grid{nx, ny, px, py} a plane one).
  static Grid box(int nx, int ny, int nz, bool px, bool py, bool pz) { return Grid{nx, ny, px, py, nz, pz}; }

  std::size_t cells() const {
    return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) * static_cast<std::size_t>(nz);
  }
  // Rows along x: one per (y, z), numbered y + ny z.
  std::size_t rows() const { return static_cast<std::size_t>(ny) * static_cast<std::size_t>(nz); }
  // Row-major in x, then y: consecutive x are contiguous in memory.
  std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(x);
  }
  std::size_t index(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * static_cast<std::size_t>(ny) + static_cast<std::size_t>(y)) *
               static_cast<std::size_t>(nx) +
           static_cast<std::size_t>(x);
  }
  int wrap_x(int x) const { return x < 0 ? x + nx : (x >= nx ? x - nx : x); }
  int wrap_y(int y) const { return y < 0 ? y + ny : (y >= ny ? y - ny : y); }
  int wrap_z(int z) const { return z < 0 ? z + nz : (z >= nz ? z - nz : z); }
  // Lattice coordinate of node x (the physical position divided by dx).
  static double node_position(int x) { return x + 0.5; }
};

}  // namespace ibdem
