#pragma once
// The pressure on the surface of a diffuse-interface body, extrapolated from the fluid outside
// the band that the immersed-boundary forcing smears (BENCHMARKS.md B4: Delta p of Schäfer &
// Turek at the front and rear points of a cylinder).

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "solver/core/grid.hpp"

namespace ibdem {

// A lattice field f (f(i, j): the value at node (i, j), lattice units) extrapolated to the point where the
// horizontal line through `centre` meets the circle of `radius`: in front (side = -1, at
// centre.x - radius) or behind it (side = +1, at centre.x + radius).
//
// Why not read f there: the kernel spreads the markers' forces over `d_min` lattice spacings on
// either side of the surface, and inside that band f blends the flow outside with the fluid at
// rest inside the body.  Outside it the field is the smooth exterior flow, which continued to
// the surface gives the surface value.
//
// Points used: along the normal (the horizontal line), the node columns x_i = i + 1/2 whose
// distance from the surface d_i = side (x_i - cx) - radius exceeds d_min, the nearest `order + 1`
// of them after skipping `skip`.  Taking node columns, f needs no interpolation along the normal;
// across it f is interpolated linearly between the two rows around cy.  The Lagrange polynomial
// of degree `order` through (d_k, f_k) is evaluated at d = 0: it reproduces a field of that
// degree along the normal exactly, and its error falls as h^(order + 1) since the d_k scale with
// the spacing in physical units.
template <class Field>
double extrapolate_to_surface(const Grid& g, const Field& f, double cx, double cy, double radius, int side,
                              double d_min, int order, int skip = 0) {
  // Row below the line, and the weight of the row above.
  const int j = static_cast<int>(std::floor(cy - 0.5));
  const double b = (cy - 0.5) - j;
  // First column outside the band: side (i + 1/2 - cx) - radius > d_min.
  const double edge = cx + side * (radius + d_min) - 0.5;
  int i0 = side > 0 ? static_cast<int>(std::floor(edge)) + 1 : static_cast<int>(std::ceil(edge)) - 1;
  i0 += side * skip;
  const int n = order + 1;
  const int i_last = i0 + side * (n - 1);
  if (order < 0 || j < 0 || j + 1 >= g.ny || std::min(i0, i_last) < 0 || std::max(i0, i_last) >= g.nx)
    throw std::invalid_argument("extrapolate_to_surface: the stencil leaves the lattice");
  std::vector<double> d(n), v(n);
  for (int k = 0; k < n; ++k) {
    const int i = i0 + side * k;
    d[k] = side * (Grid::node_position(i) - cx) - radius;
    v[k] = (1 - b) * f(i, j) + b * f(i, j + 1);
  }
  double value = 0.0;  // sum_k v_k prod_{m != k} (0 - d_m) / (d_k - d_m)
  for (int k = 0; k < n; ++k) {
    double w = 1.0;
    for (int m = 0; m < n; ++m)
      if (m != k) w *= -d[m] / (d[k] - d[m]);
    value += w * v[k];
  }
  return value;
}

}  // namespace ibdem
