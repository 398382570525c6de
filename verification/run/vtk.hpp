#pragma once
// VTK XML ImageData (.vti) of fluid fields on the lattice, and the ParaView collection (.pvd)
// that lists the snapshots with their times.  Text only: the caller writes it (atomically).
// Points are the lattice nodes at cell centres, so the origin is (dx/2, dx/2) (and dx/2 in z in a
// box) and the spacing dx; every value is in the case's physical units.  A plane image has nz = 1.

#include <array>
#include <string>
#include <utility>
#include <vector>

namespace ibdem::vtk {

struct Field {
  std::string name;
  int components = 1;         // 1 (scalar) or 3 (vector)
  std::vector<double> values; // row-major in x, then y, components interleaved; nx * ny * nz * components
};

struct Image {
  int nx = 0;
  int ny = 0;
  int nz = 1;
  double origin_x = 0.0;
  double origin_y = 0.0;
  double origin_z = 0.0;
  double spacing = 1.0;
  double time = 0.0;
  std::vector<Field> fields;
};

// Throws std::invalid_argument if a field's size does not match nx * ny * nz * components.
std::string image_data(const Image& image);

// Collection of (time, file name relative to the .pvd) pairs.
std::string collection(const std::vector<std::pair<double, std::string>>& snapshots);

// Vorticity w = dv/dx - du/dy of a row-major velocity field with spacing h: central
// differences inside, one-sided at the edges (or wrapped along a periodic axis).
std::vector<double> vorticity(int nx, int ny, double h, const std::vector<double>& ux,
                              const std::vector<double>& uy, bool periodic_x, bool periodic_y);

// The vorticity vector curl u of a box's velocity field (components v, x fastest, n nodes along
// each axis), the same differences along each axis: three values per node, interleaved.
std::vector<double> vorticity(const int n[3], double h, const std::array<std::vector<double>, 3>& v,
                              const bool periodic[3]);

}  // namespace ibdem::vtk
