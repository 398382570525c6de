#pragma once
// Analytical solutions of the fluid verification cases (BENCHMARKS.md B1, B2), physical units.

#include <cmath>
#include <numbers>

#include "solver/core/vec2.hpp"

namespace ibdem::analytic {

// Body-force driven flow between two parallel no-slip walls a distance `gap` apart:
// u(s) = g s (gap - s) / (2 nu), s the distance from one wall, along the periodic axis.
struct Poiseuille {
  double gap = 1.0;
  double acceleration = 0.0;  // body force per unit mass along the flow
  double viscosity = 1.0;
  bool flow_along_y = true;   // walls at x = 0, x = gap

  double profile(double s) const { return acceleration * s * (gap - s) / (2.0 * viscosity); }
  // The slip of the lattice solution between halfway bounce-back walls at spacing dx: the steady
  // state of the scheme is exactly profile(s) + slip at every node, with
  //   slip = g dx^2 (16 Lambda - 3) / (24 nu),
  // Lambda = (tau+ - 1/2)(tau- - 1/2): (tau - 1/2)^2 for BGK, the magic parameter for TRT.  The
  // bulk reproduces a parabola exactly (its third derivative vanishes, so the Chapman-Enskog
  // expansion of the populations terminates); the bounce-back closure at the wall adds the
  // constant, which vanishes at Lambda = 3/16 (Ginzburg & d'Humieres 2003, Phys. Rev. E 68,
  // 066614; He, Zou, Luo & Dembo 1997, J. Stat. Phys. 87, 115, for BGK).
  double bounce_back_slip(double dx, double magic) const {
    return acceleration * dx * dx * (16.0 * magic - 3.0) / (24.0 * viscosity);
  }
  double centreline_velocity() const { return std::abs(acceleration) * gap * gap / (8.0 * viscosity); }
  Vec2 velocity(double x, double y) const {
    return flow_along_y ? Vec2(0.0, profile(x)) : Vec2(profile(y), 0.0);
  }
};

// The channel of a case: walls across the non-periodic axis, flow along the periodic one.
inline Poiseuille poiseuille_for_case(double width, double height, bool periodic_x, bool periodic_y,
                                      const Vec2& body_force, double nu) {
  Poiseuille p;
  p.viscosity = nu;
  p.flow_along_y = periodic_y && !periodic_x;
  p.gap = p.flow_along_y ? width : height;
  p.acceleration = p.flow_along_y ? body_force.y() : body_force.x();
  return p;
}

// Decaying Taylor-Green vortex in a periodic box lx x ly with one wavelength per side:
// u = -U (ky/k) cos(kx x) sin(ky y) e^{-r t}, v = U (kx/k) sin(kx x) cos(ky y) e^{-r t},
// r = nu (kx^2 + ky^2), p = -rho U^2/4 [(ky/k)^2 cos 2kx x + (kx/k)^2 cos 2ky y] e^{-2 r t}.
struct TaylorGreen {
  double lx = 1.0;
  double ly = 1.0;
  double viscosity = 1.0;
  double amplitude = 0.0;

  double kx() const { return 2.0 * std::numbers::pi / lx; }
  double ky() const { return 2.0 * std::numbers::pi / ly; }
  double decay_rate() const { return viscosity * (kx() * kx() + ky() * ky()); }
  Vec2 velocity(double x, double y, double t) const {
    const double k = std::hypot(kx(), ky()) / std::sqrt(2.0);
    const double a = amplitude * std::exp(-decay_rate() * t);
    return {-a * (ky() / k) * std::cos(kx() * x) * std::sin(ky() * y),
            a * (kx() / k) * std::sin(kx() * x) * std::cos(ky() * y)};
  }
  double pressure(double x, double y, double t, double rho) const {
    const double k2 = 0.5 * (kx() * kx() + ky() * ky());
    const double a = amplitude * std::exp(-decay_rate() * t);
    return -rho * a * a / 4.0 *
           (ky() * ky() / k2 * std::cos(2 * kx() * x) + kx() * kx() / k2 * std::cos(2 * ky() * y));
  }
};

}  // namespace ibdem::analytic
