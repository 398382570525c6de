#pragma once
// The fluid's load on a body from a momentum balance over a control surface around it
// (BENCHMARKS.md B4: an independent check of the loads that the sum of the IB forces gives).

#include <array>
#include <cmath>

#include "solver/core/vec2.hpp"
#include "solver/lbm/d2q9.hpp"

namespace ibdem {

// In a steady flow the load on the body is minus the momentum flux through any closed surface
// around it: F = -(surface integral of Pi . n), n outward. Pi at a node is the lattice's momentum
// flux to second order, Pi = Pi_eq + (1 - 1/(2 tau)) Pi_neq, with Pi_eq = rho c_s^2 I + rho u u and
// Pi_neq the second moment of f - f_eq (the Chapman-Enskog stress; TRT's symmetric part relaxes
// at tau as BGK's does); it holds where no force acts, i.e. outside the kernel's reach.
//
// The surface: the square of the node rows and columns nearest to `half_side` (lattice
// spacings) from (cx, cy) (lattice coordinates, node i at i + 1/2), integrated by the
// trapezoidal rule along each side. pop(q, x, y) gives the pre-collision population q at a node.
// Lattice units: the load per unit depth.
template <class Populations>
Vec2 control_surface_load(const Populations& pop, double cx, double cy, double half_side, double tau) {
  const double keep = 1.0 - 0.5 / tau;
  const auto flux = [&](int x, int y) {  // {Pi_xx, Pi_xy, Pi_yy}
    double rho = 0, jx = 0, jy = 0, pxx = 0, pxy = 0, pyy = 0;
    for (int q = 0; q < d2q9::Q; ++q) {
      const double f = pop(q, x, y);
      rho += f;
      jx += d2q9::ex[q] * f;
      jy += d2q9::ey[q] * f;
      pxx += d2q9::ex[q] * d2q9::ex[q] * f;
      pxy += d2q9::ex[q] * d2q9::ey[q] * f;
      pyy += d2q9::ey[q] * d2q9::ey[q] * f;
    }
    const double exx = d2q9::cs2 * rho + jx * jx / rho, exy = jx * jy / rho, eyy = d2q9::cs2 * rho + jy * jy / rho;
    return std::array<double, 3>{exx + keep * (pxx - exx), exy + keep * (pxy - exy), eyy + keep * (pyy - eyy)};
  };
  const auto node = [](double X) { return static_cast<int>(std::lround(X - 0.5)); };
  const int x0 = node(cx - half_side), x1 = node(cx + half_side);
  const int y0 = node(cy - half_side), y1 = node(cy + half_side);
  Vec2 through(0.0, 0.0);
  for (int y = y0; y <= y1; ++y) {
    const double w = (y == y0 || y == y1) ? 0.5 : 1.0;
    const auto l = flux(x0, y), r = flux(x1, y);
    through += w * Vec2(r[0] - l[0], r[1] - l[1]);
  }
  for (int x = x0; x <= x1; ++x) {
    const double w = (x == x0 || x == x1) ? 0.5 : 1.0;
    const auto bot = flux(x, y0), top = flux(x, y1);
    through += w * Vec2(top[1] - bot[1], top[2] - bot[2]);
  }
  return -through;
}

}  // namespace ibdem
