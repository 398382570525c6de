#pragma once
// The terminal velocity of a sphere settling alone in an unbounded fluid at finite Reynolds number,
// from the standard drag correlation of Schiller & Naumann (1933), Z. Ver. Dtsch. Ing. 77, 318-320
// (within about 5 % of measured drag for Re < 800, Clift, Grace & Weber 1978, Table 5.2):
//
//     F = 3 pi mu D U (1 + 0.15 Re^0.687),   Re = U D / nu,
//
// balanced against the buoyant weight (rho_p - rho_f) g pi D^3 / 6.  An estimate of the speed a
// settling run reaches (for its lattice Mach number), not a reference any check judges against.

namespace ibdem::analytic {

// U (units of nu / diameter) for a buoyant weight w, dynamic viscosity mu, kinematic viscosity nu
// and diameter d: the root of U (1 + 0.15 (U d / nu)^0.687) = w / (3 pi mu d) with GSL's Brent
// solver.  Throws std::domain_error unless all four are positive.
double schiller_naumann_terminal_velocity(double weight, double mu, double nu, double diameter);

}  // namespace ibdem::analytic
