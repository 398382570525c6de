#include "verification/analytic/periodic_array.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "verification/analytic/brent.hpp"

namespace ibdem::analytic {

double square_array_resistance(double c) {
  if (!(c > 0.0) || !(c < std::numbers::pi / 4)) throw std::domain_error("solid fraction outside (0, pi/4)");
  return -0.5 * std::log(c) - 0.738 + c - 0.887 * c * c + 2.039 * c * c * c;
}

namespace {

// The root of f(c) = resistance(c) - k in [c_lo, c_hi] (a bracketing interval).
template <class Resistance>
double solve_fraction(Resistance resistance, double k, double c_lo, double c_hi) {
  return brent_root([&](double c) { return resistance(c) - k; }, c_lo, c_hi, 0.0, 1e-14);
}

}  // namespace

double square_array_radius(double k, double cell) {
  // K decreases monotonically from +inf at c -> 0 to K(0.3) on the dilute branch.
  const double c_lo = 1e-8, c_hi = 0.3;
  if (!(k < square_array_resistance(c_lo)) || !(k > square_array_resistance(c_hi)))
    throw std::domain_error("square-array resistance outside the dilute branch");
  const double c = solve_fraction([](double f) { return square_array_resistance(f); }, k, c_lo, c_hi);
  return cell * std::sqrt(c / std::numbers::pi);
}

double simple_cubic_resistance(double c) {
  if (!(c > 0.0) || !(c <= 0.25)) throw std::domain_error("solid fraction outside (0, 0.25] of the dilute expansion");
  const double t = std::cbrt(c);  // c^(1/3)
  const double c2 = c * c;
  return 1.0 / (1.0 - 1.7601 * t + c - 1.5593 * c2 + 3.9799 * c2 * t * t - 3.0734 * c2 * c * t);
}

double simple_cubic_radius(double k, double cell) {
  const double c_lo = 1e-9, c_hi = 0.25;
  if (!(k > simple_cubic_resistance(c_lo)) || !(k < simple_cubic_resistance(c_hi)))
    throw std::domain_error("simple-cubic resistance outside the range of the dilute expansion");
  const double c = solve_fraction([](double f) { return simple_cubic_resistance(f); }, k, c_lo, c_hi);
  return cell * std::cbrt(3.0 * c / (4.0 * std::numbers::pi));
}

}  // namespace ibdem::analytic
