#include "verification/analytic/brenner.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ibdem::analytic {

namespace {

// (4/3) sinh(alpha) sum_n n (n + 1) / ((2n - 1)(2n + 3)) bracket(X_n), with X_n the ratio
// (2 sinh((2n + 1) alpha) + (2n + 1) sinh(2 alpha)) / (4 sinh^2((n + 1/2) alpha) - (2n + 1)^2 sinh^2(alpha)).
template <class Bracket>
double bispherical_series(double alpha, Bracket bracket) {
  const double s1 = std::sinh(alpha), s2 = std::sinh(2.0 * alpha);
  double sum = 0.0;
  for (long n = 1; n < 100000000; ++n) {
    const double k = 2.0 * n + 1.0;
    const double sh = std::sinh(0.5 * k * alpha);
    const double term = n * (n + 1.0) / ((2.0 * n - 1.0) * (2.0 * n + 3.0)) *
                        bracket((2.0 * std::sinh(k * alpha) + k * s2) / (4.0 * sh * sh - k * k * s1 * s1));
    if (!std::isfinite(term)) break;  // sinh overflows only once the terms are far below the sum
    sum += term;
    if (n > 3 && std::abs(term) < 1e-16 * std::abs(sum)) break;
  }
  return 4.0 / 3.0 * s1 * sum;
}

}  // namespace

double brenner_wall_correction(double h_over_a) {
  if (!(h_over_a > 1.0) || !std::isfinite(h_over_a))
    throw std::invalid_argument("brenner_wall_correction: h/a must be > 1 and finite, got " + std::to_string(h_over_a));
  return bispherical_series(std::acosh(h_over_a), [](double x) { return x - 1.0; });
}

double stimson_jeffery_correction(double l_over_a) {
  if (!(l_over_a > 2.0) || !std::isfinite(l_over_a))
    throw std::invalid_argument("stimson_jeffery_correction: l/a must be > 2 and finite, got " +
                                std::to_string(l_over_a));
  return bispherical_series(std::acosh(0.5 * l_over_a), [](double x) { return 1.0 - 1.0 / x; });
}

}  // namespace ibdem::analytic
