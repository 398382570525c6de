#pragma once
// The root of a function bracketed by [lo, hi] with GSL's Brent solver, for the analytic
// references and estimates of verification/analytic (a callable, not a C function pointer).

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include <memory>

namespace ibdem::analytic {

// f(lo) and f(hi) must differ in sign; iterates until the bracket is within epsabs + epsrel |x|
// (gsl_root_test_interval), at most 200 times, and returns the last estimate.
template <class F>
double brent_root(F f, double lo, double hi, double epsabs, double epsrel) {
  gsl_function fn;
  fn.function = [](double x, void* p) { return (*static_cast<F*>(p))(x); };
  fn.params = &f;
  std::unique_ptr<gsl_root_fsolver, decltype(&gsl_root_fsolver_free)> s(gsl_root_fsolver_alloc(gsl_root_fsolver_brent),
                                                                       gsl_root_fsolver_free);
  gsl_root_fsolver_set(s.get(), &fn, lo, hi);
  double x = hi;
  for (int it = 0; it < 200; ++it) {
    gsl_root_fsolver_iterate(s.get());
    x = gsl_root_fsolver_root(s.get());
    if (gsl_root_test_interval(gsl_root_fsolver_x_lower(s.get()), gsl_root_fsolver_x_upper(s.get()), epsabs, epsrel) ==
        GSL_SUCCESS)
      break;
  }
  return x;
}

}  // namespace ibdem::analytic
