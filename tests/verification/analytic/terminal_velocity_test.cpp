#include "verification/analytic/terminal_velocity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace {

using ibdem::analytic::schiller_naumann_terminal_velocity;

// The buoyant weight of a sphere of diameter d and density difference drho under g.
double buoyant_weight(double d, double drho, double g) { return drho * g * std::numbers::pi * d * d * d / 6.0; }

TEST(SchillerNaumann, BalancesTheWeightWithTheCorrelationsDrag) {
  // ten Cate et al.'s E4: D = 15 mm, rho_p - rho_f = 160 kg/m^3, mu = 0.058 Pa s, rho_f = 960.
  const double d = 0.015, mu = 0.058, nu = mu / 960.0, w = buoyant_weight(d, 160.0, 9.81);
  const double u = schiller_naumann_terminal_velocity(w, mu, nu, d);
  const double re = u * d / nu;
  EXPECT_NEAR(3.0 * std::numbers::pi * mu * d * u * (1.0 + 0.15 * std::pow(re, 0.687)) / w, 1.0, 1e-10);
  EXPECT_LT(u, w / (3.0 * std::numbers::pi * mu * d));  // below the Stokes speed
}

TEST(SchillerNaumann, TendsToStokesAtSmallReynoldsNumber) {
  const double d = 1e-4, mu = 1.0, nu = 1.0, w = buoyant_weight(d, 1000.0, 9.81);
  const double stokes = w / (3.0 * std::numbers::pi * mu * d);  // Re about 5e-10
  EXPECT_NEAR(schiller_naumann_terminal_velocity(w, mu, nu, d) / stokes, 1.0, 1e-6);
}

TEST(SchillerNaumann, RefusesNonPositiveInputs) {
  EXPECT_THROW(schiller_naumann_terminal_velocity(0.0, 1.0, 1.0, 1.0), std::domain_error);
  EXPECT_THROW(schiller_naumann_terminal_velocity(1.0, 1.0, -1.0, 1.0), std::domain_error);
}

}  // namespace
