#pragma once
// Solid volume fraction of lattice cells covered by a disk, and the fluid momentum inside the
// disk evaluated on the lattice: the internal-fluid terms of the hydrodynamic force and torque
// (METHOD.md §3, Kempe & Fröhlich 2012, J. Comput. Phys. 231, 3663-3684):
//   int_{V_p} rho u dV              ~ sum_cells alpha rho u
//   int_{V_p} rho (x - X_p) x u dV  ~ sum_cells alpha rho (x_cell - X_p) x u
// Cell (i, j) is the square [i, i+1] x [j, j+1] around node (i + 1/2, j + 1/2).

#include <cmath>
#include <cstddef>
#include <span>
#include <utility>
#include <vector>

#include "solver/core/grid.hpp"
#include "solver/core/mul_add.hpp"
#include "solver/core/vec2.hpp"
#include "solver/core/vec3.hpp"

namespace ibdem::ib {

// Level-set corner formula of Kempe & Fröhlich (2012): with phi the signed distance to the disk
// surface (negative inside) at the four cell corners,
//   alpha = sum_corners -phi H(-phi) / sum_corners |phi|.
// Exact for a straight interface that cuts the cell through two opposite edges; for a cut corner
// or a curved interface it is not, but the errors around a disk are of both signs and largely
// cancel in the total volume (tests/ib/solid_fraction_test.cpp bounds it).
double cell_solid_fraction(const Vec2& centre, double radius, int i, int j);

// Plain twin: the fraction of n x n sub-cell midpoints inside the disk (O(1/n^2) error).
double cell_solid_fraction_sampled(const Vec2& centre, double radius, int i, int j, int n);

// alpha[grid.index(i, j)] += fraction of cell (i, j) covered by the disk. Along periodic axes the
// disk wraps; along walled axes, cells beyond the domain are not counted.
void add_disk_solid_fraction(const Grid& grid, const Vec2& centre, double radius,
                             std::span<double> alpha);

struct DiskFluidMoments {
  double volume = 0.0;             // sum alpha (area per unit depth)
  Vec2 momentum = Vec2::Zero();    // sum alpha rho u
  double angular_momentum = 0.0;   // sum alpha rho (x - X_p) x u, about the disk centre
};

// rho may be empty, meaning rho = 1 (then the moments are int u dV and int (x - X_p) x u dV).
DiskFluidMoments disk_fluid_moments(const Grid& grid, const Vec2& centre, double radius,
                                    std::span<const double> rho, std::span<const double> ux,
                                    std::span<const double> uy);

// The same for a sphere and the cube [i, i+1] x [j, j+1] x [k, k+1] around node
// (i + 1/2, j + 1/2, k + 1/2): the formula over the cube's eight corners (Kempe & Fröhlich give it
// for any dimension), and its sampled twin with n^3 sub-cell midpoints.
double cell_solid_fraction(const Vec3& centre, double radius, int i, int j, int k);
double cell_solid_fraction_sampled(const Vec3& centre, double radius, int i, int j, int k, int n);

namespace detail {

// The signed distance to the sphere's surface at lattice point (x, y, z): one expression for the
// single cell and for the corner planes of for_each_sphere_cell, so both give the same bits; the
// squares rounded before they are summed, (dx^2 + dy^2) + dz^2, so that the bits do not hang on
// where the compiler contracts.
inline double corner_phi(const Vec3& centre, double radius, int x, int y, int z) {
  const double dx = x - centre.x(), dy = y - centre.y(), dz = z - centre.z();
  return std::sqrt((rounded_product(dx, dx) + rounded_product(dy, dy)) + rounded_product(dz, dz)) - radius;
}

// alpha of a cube from its eight corners' phi, in the order cz, cy, cx (cx fastest).
inline double fraction_of_corners(const double (&phi)[8]) {
  double inside = 0.0, total = 0.0;
  for (const double p : phi) {
    if (p < 0.0) inside -= p;
    total += std::abs(p);
  }
  return total > 0.0 ? inside / total : 0.0;
}

}  // namespace detail

// Calls visit(grid index, alpha, x_node - X_p) for every in-domain cell of a box grid that the
// sphere touches (alpha > 0), the sphere wrapping along periodic axes; the lever arm is measured
// from the unwrapped cell, so it is right across a seam.  The corners' phi a plane of corners at
// a time (each corner shared by eight cubes taken once); the fractions, cells and order those of
// cell_solid_fraction cube by cube.
template <class Visit>
void for_each_sphere_cell(const Grid& grid, const Vec3& c, double radius, Visit&& visit) {
  const int n[3] = {grid.nx, grid.ny, grid.nz};
  const bool periodic[3] = {grid.periodic_x, grid.periodic_y, grid.periodic_z};
  int lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<int>(std::floor(c[a] - radius));
    hi[a] = static_cast<int>(std::floor(c[a] + radius));
  }
  const auto wrap = [](int v, int m) { return ((v % m) + m) % m; };
  const auto outside = [&](int v, int a) { return !periodic[a] && (v < 0 || v >= n[a]); };
  // Corner (i, j) of a plane at [(j - lo[1]) * sx + i - lo[0]], for i in lo[0] .. hi[0] + 1.
  const int sx = hi[0] - lo[0] + 2, sy = hi[1] - lo[1] + 2;
  thread_local std::vector<double> below, above;
  below.resize(static_cast<std::size_t>(sx) * sy), above.resize(below.size());
  const auto corner_plane = [&](int z, std::vector<double>& plane) {
    for (int j = 0; j < sy; ++j)
      for (int i = 0; i < sx; ++i) plane[j * sx + i] = detail::corner_phi(c, radius, lo[0] + i, lo[1] + j, z);
  };
  corner_plane(lo[2], above);
  for (int k = lo[2]; k <= hi[2]; ++k) {
    std::swap(below, above);
    corner_plane(k + 1, above);
    if (outside(k, 2)) continue;
    for (int j = lo[1]; j <= hi[1]; ++j) {
      if (outside(j, 1)) continue;
      const std::size_t row = static_cast<std::size_t>(j - lo[1]) * sx;
      for (int i = lo[0]; i <= hi[0]; ++i) {
        if (outside(i, 0)) continue;
        const std::size_t e = row + (i - lo[0]);
        const double phi[8] = {below[e], below[e + 1], below[e + sx], below[e + sx + 1],
                               above[e], above[e + 1], above[e + sx], above[e + sx + 1]};
        const double alpha = detail::fraction_of_corners(phi);
        if (alpha <= 0.0) continue;
        const int iw = periodic[0] ? wrap(i, n[0]) : i, jw = periodic[1] ? wrap(j, n[1]) : j,
                  kw = periodic[2] ? wrap(k, n[2]) : k;
        visit(grid.index(iw, jw, kw), alpha, Vec3(i + 0.5, j + 0.5, k + 0.5) - c);
      }
    }
  }
}

}  // namespace ibdem::ib
