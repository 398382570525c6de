#pragma once
// Stokes flow through a square array of circular cylinders (BENCHMARKS.md B5), physical units.
//
// A cylinder of radius a in each square cell of side L, solid fraction c = pi a^2 / L^2, the
// fluid driven through the array by a mean pressure gradient (or a uniform body force) G: each
// cylinder resists the whole cell's load, F = G L^2 per unit depth, and the superficial velocity
// U (the flux per unit width) follows from the drag law of Sangani & Acrivos (1982),
// Int. J. Multiphase Flow 8, 193-206, their dilute expansion for the square array (extending
// Hasimoto 1959, J. Fluid Mech. 5, 317-328):
//
//     F / (4 pi mu U) = 1 / K(c),   K(c) = -1/2 ln c - 0.738 + c - 0.887 c^2 + 2.039 c^3 + O(c^4)
//
// At c = 0.07 the neglected O(c^4) term is a few 1e-5 of K.

namespace ibdem::analytic {

// K(c) of the expansion above, for 0 < c < pi/4.
double square_array_resistance(double solid_fraction);

// The cylinder radius a (same units as `cell`) whose square array gives F / (4 pi mu U) = 1 / k:
// the inverse of K(c) on the dilute branch (c < 0.3, where K falls monotonically), found with
// GSL's Brent solver. Throws std::domain_error when k lies outside K's range there.
double square_array_radius(double k, double cell);

}  // namespace ibdem::analytic
