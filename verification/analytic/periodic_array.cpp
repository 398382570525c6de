#include "verification/analytic/periodic_array.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>

namespace ibdem::analytic {

double square_array_resistance(double c) {
  if (!(c > 0.0) || !(c < std::numbers::pi / 4)) throw std::domain_error("solid fraction outside (0, pi/4)");
  return -0.5 * std::log(c) - 0.738 + c - 0.887 * c * c + 2.039 * c * c * c;
}

double square_array_radius(double k, double cell) {
  // K decreases monotonically from +inf at c -> 0 to K(0.3) on the dilute branch.
  const double c_lo = 1e-8, c_hi = 0.3;
  if (!(k < square_array_resistance(c_lo)) || !(k > square_array_resistance(c_hi)))
    throw std::domain_error("square-array resistance outside the dilute branch");
  struct Target {
    double k;
  } target{k};
  gsl_function fn;
  fn.function = [](double c, void* p) { return square_array_resistance(c) - static_cast<Target*>(p)->k; };
  fn.params = &target;
  std::unique_ptr<gsl_root_fsolver, decltype(&gsl_root_fsolver_free)> s(gsl_root_fsolver_alloc(gsl_root_fsolver_brent),
                                                                       gsl_root_fsolver_free);
  gsl_root_fsolver_set(s.get(), &fn, c_lo, c_hi);
  double c = 0.0;
  for (int it = 0; it < 200; ++it) {
    gsl_root_fsolver_iterate(s.get());
    c = gsl_root_fsolver_root(s.get());
    if (gsl_root_test_interval(gsl_root_fsolver_x_lower(s.get()), gsl_root_fsolver_x_upper(s.get()), 0.0, 1e-14) ==
        GSL_SUCCESS)
      break;
  }
  return cell * std::sqrt(c / std::numbers::pi);
}

}  // namespace ibdem::analytic
