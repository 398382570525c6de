#pragma once
// Point forces and spheres in Stokes flow through a periodic cube (BENCHMARKS.md S6 and S7).
//
// The periodic Stokeslet: the flow of a unit point force at the origin of every cell of a simple
// cubic lattice of side L, the mean force density removed (the fluid carries the forces, as in
// S6's and S7's periodic cubes), the velocity relative to the mean flux, u(r) = S(r) F / (8 pi mu),
// S = (I + r r / r^2) / r + regular part.  Hasimoto (1959), J. Fluid Mech. 5, 317-328, with his
// splitting of the lattice sum (Fourier factor (1 + k^2 / 4 xi^2) exp(-k^2 / 4 xi^2)):
//   S(r) = sum_n [ (erfc(xi s) / s - 2 xi exp(-xi^2 s^2) / sqrt(pi)) I
//                + (erfc(xi s) / s + 2 xi exp(-xi^2 s^2) / sqrt(pi)) s s / s^2 ],  s = r + n L
//        + (8 pi / L^3) sum_{k != 0} (I - k k / k^2) (1 + k^2 / 4 xi^2) exp(-k^2 / 4 xi^2) cos(k.r) / k^2,
// the same for every xi > 0 (xi = sqrt(pi) / L by default; both sums are cut where their terms
// are below 1e-16 of the largest).  At the origin, the regular part alone:
//   S(0) - S_free(0) = (sum_{n != 0} real terms + Fourier terms - 4 xi / sqrt(pi) I),
// whose magnitude times 3a/4 is Hasimoto's slowing of a dilute array, 2.8373 a / L.

#include <Eigen/Core>

namespace ibdem::analytic {

// S(r) - (I + r r / r^2) / r: the flow of every other point force of the lattice and the backflow,
// regular at r = 0 (then the periodic images of the force at the origin).  `r` in the units of
// `cell`; `xi` > 0 the splitting in 1 / (units of cell), 0 for sqrt(pi) / cell.
Eigen::Matrix3d periodic_stokeslet_regular(const Eigen::Vector3d& r, double cell, double xi = 0.0);

// Two equal spheres of radius a, their centres `separation` apart along the line of gravity, in
// every cell of a periodic cube of side `cell`, settling in Stokes flow relative to the mean flux:
// each one's velocity over the Stokes velocity of one sphere alone, (m - rho_f V) g / (6 pi mu a),
//   1 / lambda(l / a) - (1 - 1 / K(c)) - p,   p = -(3a / 4) e.(S(l e) - S_free(l e)).e :
// lambda Stimson & Jeffery's for the isolated pair (brenner.hpp), 1 - 1 / K(c) one sphere's
// slowing by its own images (Sangani & Acrivos' K at the fraction c of one sphere,
// periodic_array.hpp) and p the slowing by the other sphere's images and the backflow, point
// forces at their distance (errors O((a/L)^3), and O((a/L)^2 a/l) for the coupling of the two).
// Throws std::invalid_argument outside l > 2a, c <= 0.25, l < cell.
double periodic_pair_mobility(double a, double separation, double cell);

// The radius a_h for which the lattice of one sphere a cell settles at `mobility` times the
// Stokes velocity of the sphere of radius a: mobility = (a / a_h) / K(c(a_h)) (Brent's method on
// 0.5 a to 2 a); the hydrodynamic radius of a scheme's sphere.  Throws std::domain_error when no
// such radius lies there.
double periodic_sphere_hydrodynamic_radius(double mobility, double a, double cell);

// The same for the pair of periodic_pair_mobility: mobility = (a / a_h) periodic_pair_mobility(a_h,
// separation, cell).  A scheme whose pair settles as two spheres of its single sphere's
// hydrodynamic radius gets the same a_h from both.
double periodic_pair_hydrodynamic_radius(double mobility, double a, double separation, double cell);

}  // namespace ibdem::analytic
