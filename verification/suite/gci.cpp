#include "verification/suite/gci.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace ibdem {

namespace {

struct OrderEquation {
  double r21, r32, log_ratio, s;
};

double order_residual(double p, void* params) {
  const auto* e = static_cast<const OrderEquation*>(params);
  const double q = std::log((std::pow(e->r21, p) - e->s) / (std::pow(e->r32, p) - e->s));
  return p * std::log(e->r21) - std::abs(e->log_ratio + q);
}

}  // namespace

GciResult grid_convergence_index(const std::vector<double>& h, const std::vector<double>& f, double fs) {
  if (h.size() != f.size() || h.size() < 3) throw std::invalid_argument("GCI needs three or more (h, f) pairs");
  std::vector<std::size_t> idx(h.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return h[a] < h[b]; });
  const double h1 = h[idx[0]], h2 = h[idx[1]], h3 = h[idx[2]];
  const double f1 = f[idx[0]], f2 = f[idx[1]], f3 = f[idx[2]];
  GciResult r;
  r.r21 = h2 / h1;
  r.r32 = h3 / h2;
  const double e21 = f2 - f1, e32 = f3 - f2;
  if (!(std::isfinite(e21) && std::isfinite(e32)) || e21 == 0.0 || e32 == 0.0) return r;
  r.monotone = e32 / e21 > 0.0;
  const double s = r.monotone ? 1.0 : -1.0;
  const double log_ratio = std::log(std::abs(e32 / e21));
  double p = NAN;
  if (std::abs(r.r21 - r.r32) < 1e-9 * r.r21) {
    p = std::abs(log_ratio) / std::log(r.r21);
    if (!r.monotone) p = NAN;  // oscillatory convergence: no Richardson order
  } else {
    OrderEquation eq{r.r21, r.r32, log_ratio, s};
    gsl_function fn{&order_residual, &eq};
    const double lo = 1e-6, hi = 16.0;
    gsl_error_handler_t* old = gsl_set_error_handler_off();
    const double flo = order_residual(lo, &eq), fhi = order_residual(hi, &eq);
    if (std::isfinite(flo) && std::isfinite(fhi) && flo * fhi < 0.0) {
      gsl_root_fsolver* solver = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
      gsl_root_fsolver_set(solver, &fn, lo, hi);
      for (int it = 0; it < 200; ++it) {
        if (gsl_root_fsolver_iterate(solver) != GSL_SUCCESS) break;
        if (gsl_root_test_interval(gsl_root_fsolver_x_lower(solver), gsl_root_fsolver_x_upper(solver), 0.0, 1e-12) ==
            GSL_SUCCESS) {
          p = gsl_root_fsolver_root(solver);
          break;
        }
      }
      gsl_root_fsolver_free(solver);
    }
    gsl_set_error_handler(old);
  }
  if (!(p > 0.0)) return r;
  r.order = p;
  const double rp = std::pow(r.r21, p);
  r.extrapolated = (rp * f1 - f2) / (rp - 1.0);
  r.gci_fine = fs * std::abs(e21 / f1) / (rp - 1.0);
  r.gci_medium = fs * std::abs(e21 / f2) * rp / (rp - 1.0);
  return r;
}

}  // namespace ibdem
