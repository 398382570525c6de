#include "verification/analytic/terminal_velocity.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "verification/analytic/brent.hpp"

namespace ibdem::analytic {

double schiller_naumann_terminal_velocity(double weight, double mu, double nu, double diameter) {
  if (!(weight > 0.0) || !(mu > 0.0) || !(nu > 0.0) || !(diameter > 0.0))
    throw std::domain_error("terminal velocity: weight, viscosities and diameter must be positive");
  const double stokes = weight / (3.0 * std::numbers::pi * mu * diameter), d_over_nu = diameter / nu;
  // f(0) = -U_Stokes < 0 and f(U_Stokes) > 0: the root is bracketed, f rises monotonically.
  return brent_root([&](double u) { return u * (1.0 + 0.15 * std::pow(u * d_over_nu, 0.687)) - stokes; }, 0.0, stokes,
                    1e-12 * stokes, 0.0);
}

}  // namespace ibdem::analytic
