#include "verification/analytic/terminal_velocity.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>

namespace ibdem::analytic {

double schiller_naumann_terminal_velocity(double weight, double mu, double nu, double diameter) {
  if (!(weight > 0.0) || !(mu > 0.0) || !(nu > 0.0) || !(diameter > 0.0))
    throw std::domain_error("terminal velocity: weight, viscosities and diameter must be positive");
  struct Params {
    double stokes, d_over_nu;
  } p{weight / (3.0 * std::numbers::pi * mu * diameter), diameter / nu};
  gsl_function fn;
  fn.function = [](double u, void* v) {
    const auto* q = static_cast<Params*>(v);
    return u * (1.0 + 0.15 * std::pow(u * q->d_over_nu, 0.687)) - q->stokes;
  };
  fn.params = &p;
  // f(0) = -U_Stokes < 0 and f(U_Stokes) > 0: the root is bracketed, f rises monotonically.
  std::unique_ptr<gsl_root_fsolver, decltype(&gsl_root_fsolver_free)> s(gsl_root_fsolver_alloc(gsl_root_fsolver_brent),
                                                                       gsl_root_fsolver_free);
  gsl_root_fsolver_set(s.get(), &fn, 0.0, p.stokes);
  double u = p.stokes;
  for (int it = 0; it < 200; ++it) {
    gsl_root_fsolver_iterate(s.get());
    u = gsl_root_fsolver_root(s.get());
    if (gsl_root_test_interval(gsl_root_fsolver_x_lower(s.get()), gsl_root_fsolver_x_upper(s.get()), 0.0,
                               1e-12 * p.stokes) == GSL_SUCCESS)
      break;
  }
  return u;
}

}  // namespace ibdem::analytic
