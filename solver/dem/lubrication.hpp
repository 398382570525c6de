#pragma once
// The lubrication correction of METHOD.md §7 as a value: the normal force of the fluid film between
// two surfaces closer than the lattice resolves, from the leading-order resistance of the gap.
//
// Leading-order resistances along the line of centres, a* = a_i a_j / (a_i + a_j) the reduced radius
// (a* = a for a body and a wall, a/2 for two equal bodies), h the gap, mu the dynamic viscosity:
//   spheres:             R(h) = 6 pi mu a*^2 / h          (Cox & Brenner 1967, the first term of
//                        Brenner's 1961 series as the gap closes: 6 pi mu a^2/h at a wall, (3/2) pi
//                        mu a^2/h for two equal spheres);
//   disks (unit depth):  R(h) = 3 sqrt(2) pi mu (a*/h)^(3/2)   (Jeffrey & Onishi 1981; the Reynolds
//                        equation of the film H(x) = h + x^2/(2 a*): dp/dx = -12 mu U x / H^3, and
//                        F = int 12 mu U x^2 / H^3 dx = (3 pi / 2) mu U (2 a*/h)^(3/2)).
// The correction adds what the lattice misses below the cut-off h_c, continuously:
//   F = -(R(max(h, h_min)) - R(h_c)) u_n   for h < h_c, else 0,
// with u_n the approach speed (positive while closing), so that F opposes the relative normal
// motion and only dissipates; below h_min the resistance is held at R(h_min) and the contact law
// takes over.  h_c and h_min are in lattice spacings, one value for every case (the caller passes
// lattice units).

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace ibdem::dem {

struct LubricationParameters {
  bool enabled = false;   // off by default: the paper's method has no correction
  double cutoff = 1.0;    // h_c [lattice spacings]
  double minimum = 0.01;  // h_min [lattice spacings], 0 < h_min < h_c
  double viscosity = 0.0; // dynamic viscosity mu [lattice units]

  void validate() const {
    if (!enabled) return;
    if (!(cutoff > 0.0) || !std::isfinite(cutoff)) throw std::invalid_argument("lubrication cut-off h_c must be > 0");
    if (!(minimum > 0.0) || !(minimum < cutoff))
      throw std::invalid_argument("lubrication minimum gap h_min must be in (0, h_c)");
    if (!(viscosity > 0.0) || !std::isfinite(viscosity)) throw std::invalid_argument("lubrication viscosity must be > 0");
  }
};

inline double reduced_radius(double a_i, double a_j) { return a_i * a_j / (a_i + a_j); }

// The leading-order resistance of a gap h between bodies of reduced radius a_star (dimension 2:
// disks per unit depth; 3: spheres).
inline double lubrication_resistance(int dimension, double mu, double a_star, double gap) {
  if (dimension == 3) return 6.0 * std::numbers::pi * mu * a_star * a_star / gap;
  return 3.0 * std::numbers::sqrt2 * std::numbers::pi * mu * std::pow(a_star / gap, 1.5);
}

// The correction's force on body i along n (i -> j) for the gap h and the approach speed u_n.
inline double lubrication_force(const LubricationParameters& p, int dimension, double a_star, double gap, double u_n) {
  if (!p.enabled || !(gap < p.cutoff)) return 0.0;
  const double r = lubrication_resistance(dimension, p.viscosity, a_star, std::max(gap, p.minimum)) -
                   lubrication_resistance(dimension, p.viscosity, a_star, p.cutoff);
  return -r * u_n;
}

}  // namespace ibdem::dem
