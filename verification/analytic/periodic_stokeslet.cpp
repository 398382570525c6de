#include "verification/analytic/periodic_stokeslet.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "verification/analytic/brenner.hpp"
#include "verification/analytic/brent.hpp"
#include "verification/analytic/periodic_array.hpp"

namespace ibdem::analytic {

namespace {

constexpr double cut = 6.0;  // erfc(6) and exp(-36) are below 1e-15: the sums' terms beyond

// One real-space term of Hasimoto's sum at s (s != 0).
Eigen::Matrix3d real_term(const Eigen::Vector3d& s, double xi) {
  const double d = s.norm(), e = 2.0 * xi * std::exp(-xi * xi * d * d) / std::sqrt(std::numbers::pi);
  const double c = std::erfc(xi * d) / d;
  return (c - e) * Eigen::Matrix3d::Identity() + (c + e) * (s * s.transpose()) / (d * d);
}

// The real-space sum over the cells whose term is not negligible, the one at the origin left out
// when r is (numerically) zero; minus the free Stokeslet at r, so the result is regular.
Eigen::Matrix3d real_sum(const Eigen::Vector3d& r, double cell, double xi) {
  const int n = static_cast<int>(std::ceil(cut / (xi * cell))) + 1;
  const bool origin = r.norm() < 1e-12 * cell;
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) {
        const Eigen::Vector3d s = r + cell * Eigen::Vector3d(i, j, k);
        if (i == 0 && j == 0 && k == 0) {
          if (origin) continue;
          const double d = s.norm();  // the free Stokeslet taken out of the nearest term
          sum += real_term(s, xi) - (Eigen::Matrix3d::Identity() + (s * s.transpose()) / (d * d)) / d;
        } else if (s.norm() * xi < cut) {
          sum += real_term(s, xi);
        }
      }
  return origin ? Eigen::Matrix3d(sum - 4.0 * xi / std::sqrt(std::numbers::pi) * Eigen::Matrix3d::Identity()) : sum;
}

// The Fourier sum (k != 0; the k = 0 term is the mean force density the fluid carries).
Eigen::Matrix3d fourier_sum(const Eigen::Vector3d& r, double cell, double xi) {
  const double k1 = 2.0 * std::numbers::pi / cell, k_max = 2.0 * xi * cut;
  const int n = static_cast<int>(std::ceil(k_max / k1));
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) {
        if (i == 0 && j == 0 && k == 0) continue;
        const Eigen::Vector3d kv = k1 * Eigen::Vector3d(i, j, k);
        const double k2 = kv.squaredNorm();
        if (k2 > k_max * k_max) continue;
        const double q = k2 / (4.0 * xi * xi);
        sum += (Eigen::Matrix3d::Identity() - kv * kv.transpose() / k2) * ((1.0 + q) * std::exp(-q) *
                                                                            std::cos(kv.dot(r)) / k2);
      }
  return 8.0 * std::numbers::pi / (cell * cell * cell) * sum;
}

double fraction_of(double a, double cell) { return 4.0 * std::numbers::pi * a * a * a / (3.0 * cell * cell * cell); }

// The a_h in [lo, hi] at which (a / a_h) mobility_of(a_h) equals `mobility`.
template <class F>
double hydrodynamic_radius(F mobility_of, double mobility, double a, double lo, double hi) {
  auto f = [&](double ah) { return a / ah * mobility_of(ah) - mobility; };
  if (!(f(lo) * f(hi) < 0.0))
    throw std::domain_error("hydrodynamic radius: no radius between " + std::to_string(lo / a) + " and " +
                            std::to_string(hi / a) + " times the sphere's gives the mobility " +
                            std::to_string(mobility));
  return brent_root(f, lo, hi, 0.0, 1e-13);
}

}  // namespace

Eigen::Matrix3d periodic_stokeslet_regular(const Eigen::Vector3d& r, double cell, double xi) {
  if (!(cell > 0.0) || !std::isfinite(cell))
    throw std::invalid_argument("periodic_stokeslet_regular: the cell must be > 0, got " + std::to_string(cell));
  if (xi == 0.0) xi = std::sqrt(std::numbers::pi) / cell;
  if (!(xi > 0.0)) throw std::invalid_argument("periodic_stokeslet_regular: xi must be > 0");
  return real_sum(r, cell, xi) + fourier_sum(r, cell, xi);
}

double periodic_pair_mobility(double a, double separation, double cell) {
  if (!(separation > 2.0 * a) || !(separation < cell) || !(fraction_of(a, cell) <= 0.25))
    throw std::invalid_argument("periodic_pair_mobility: needs 2a < l < L and c <= 0.25, got a = " +
                                std::to_string(a) + ", l = " + std::to_string(separation) +
                                ", L = " + std::to_string(cell));
  const double own = 1.0 - 1.0 / simple_cubic_resistance(fraction_of(a, cell));
  const double other = -0.75 * a * periodic_stokeslet_regular(Eigen::Vector3d(0.0, 0.0, separation), cell)(2, 2);
  return 1.0 / stimson_jeffery_correction(separation / a) - own - other;
}

double periodic_sphere_hydrodynamic_radius(double mobility, double a, double cell) {
  const double c_max = std::cbrt(0.25 * 3.0 / (4.0 * std::numbers::pi)) * cell;  // c = 0.25
  return hydrodynamic_radius([&](double ah) { return 1.0 / simple_cubic_resistance(fraction_of(ah, cell)); },
                             mobility, a, 0.5 * a, std::min(2.0 * a, c_max));
}

double periodic_pair_hydrodynamic_radius(double mobility, double a, double separation, double cell) {
  const double c_max = std::cbrt(0.25 * 3.0 / (4.0 * std::numbers::pi)) * cell;
  const double hi = std::min({2.0 * a, c_max, 0.5 * separation * (1.0 - 1e-6)});
  return hydrodynamic_radius([&](double ah) { return periodic_pair_mobility(ah, separation, cell); }, mobility, a,
                             0.5 * a, hi);
}

}  // namespace ibdem::analytic
