// Moment conditions of the D2Q9 table (METHOD.md Eq. 2): the equilibrium of Eq. 3 recovers the
// Navier-Stokes equations only if the weights reproduce the isotropic Gaussian moments up to
// fourth order.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "solver/lbm/d2q9.hpp"

namespace {

using ibdem::d2q9::cs2;
using ibdem::d2q9::ex;
using ibdem::d2q9::ey;
using ibdem::d2q9::opposite;
using ibdem::d2q9::Q;

using Weights = std::array<double, Q>;

int e(int q, int a) { return a == 0 ? ex[q] : ey[q]; }
int delta(int a, int b) { return a == b ? 1 : 0; }

// Every violated moment condition of the velocity set with weights w, one line each.
std::vector<std::string> table_violations(const Weights& w) {
  constexpr double tol = 1e-15;  // sums of nine exact-fraction doubles: a few ulps of 1
  std::vector<std::string> bad;
  const auto check = [&](double got, double want, const std::string& what) {
    if (std::abs(got - want) > tol) bad.push_back(what + " = " + std::to_string(got));
  };
  double s0 = 0.0;
  for (int q = 0; q < Q; ++q) s0 += w[q];
  check(s0, 1.0, "sum w");
  for (int a = 0; a < 2; ++a) {
    double s1 = 0.0;
    for (int q = 0; q < Q; ++q) s1 += w[q] * e(q, a);
    check(s1, 0.0, "sum w e_" + std::to_string(a));
    for (int b = 0; b < 2; ++b) {
      double s2 = 0.0;
      for (int q = 0; q < Q; ++q) s2 += w[q] * e(q, a) * e(q, b);
      check(s2, cs2 * delta(a, b), "sum w e_a e_b");
      for (int c = 0; c < 2; ++c) {
        double s3 = 0.0;
        for (int q = 0; q < Q; ++q) s3 += w[q] * e(q, a) * e(q, b) * e(q, c);
        check(s3, 0.0, "sum w e_a e_b e_c");
        for (int d = 0; d < 2; ++d) {
          double s4 = 0.0;
          for (int q = 0; q < Q; ++q) s4 += w[q] * e(q, a) * e(q, b) * e(q, c) * e(q, d);
          const double iso = cs2 * cs2 *
                             (delta(a, b) * delta(c, d) + delta(a, c) * delta(b, d) +
                              delta(a, d) * delta(b, c));
          check(s4, iso, "sum w e_a e_b e_c e_d (isotropy)");
        }
      }
    }
  }
  for (int q = 0; q < Q; ++q) {
    const int o = opposite[q];
    if (ex[o] != -ex[q] || ey[o] != -ey[q] || opposite[o] != q)
      bad.push_back("opposite of " + std::to_string(q));
    if (w[o] != w[q]) bad.push_back("w of opposite of " + std::to_string(q));
  }
  return bad;
}

TEST(D2Q9, TableSatisfiesMomentConditions) {
  const std::vector<std::string> bad = table_violations(ibdem::d2q9::w);
  EXPECT_TRUE(bad.empty()) << bad.front();
}

TEST(D2Q9, CheckFiresWhenOneWeightIsPerturbed) {
  for (int q = 0; q < Q; ++q) {
    Weights w = ibdem::d2q9::w;
    w[q] *= 1.0 + 1e-6;
    EXPECT_FALSE(table_violations(w).empty()) << "perturbing w[" << q << "] went unnoticed";
  }
}

TEST(D2Q9, CheckFiresWhenMassIsMovedBetweenShells) {
  // Sum w stays 1 and the odd moments stay zero, but the second and fourth moments break.
  Weights w = ibdem::d2q9::w;
  w[0] -= 4e-3;
  for (int q = 1; q <= 4; ++q) w[q] += 1e-3;
  EXPECT_FALSE(table_violations(w).empty());
}

TEST(D2Q9, VelocitiesAreUnitAxisAndDiagonal) {
  EXPECT_EQ(ex[0], 0);
  EXPECT_EQ(ey[0], 0);
  for (int q = 1; q < Q; ++q) {
    const int n2 = ex[q] * ex[q] + ey[q] * ey[q];
    EXPECT_EQ(n2, q <= 4 ? 1 : 2) << "direction " << q;
  }
}

}  // namespace
