// The closed forms of verification/analytic/collision.hpp against conservation laws and against a
// direct numerical integration of the same equations (GSL's rk8pd, tolerances 1e-12), so that a
// slip of sign or factor in a closed form shows up.

#include "verification/analytic/collision.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

namespace ibdem::analytic {
namespace {

int rhs(double t, const double y[], double dydt[], void* p) {
  (*static_cast<const std::function<void(double, const double*, double*)>*>(p))(t, y, dydt);
  return GSL_SUCCESS;
}

// Integrates y' = f(t, y) from 0 to t_end with GSL's adaptive rk8pd driver.
template <std::size_t N>
std::array<double, N> integrate(const std::function<void(double, const double*, double*)>& f,
                                std::array<double, N> y, double t_end) {
  gsl_odeiv2_system sys{rhs, nullptr, N, const_cast<void*>(static_cast<const void*>(&f))};
  gsl_odeiv2_driver* d = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, t_end * 1e-4, 1e-13, 1e-13);
  double t = 0.0;
  const int status = gsl_odeiv2_driver_apply(d, &t, t_end, y.data());
  gsl_odeiv2_driver_free(d);
  EXPECT_EQ(status, GSL_SUCCESS);
  return y;
}

// ----- head-on ---------------------------------------------------------------------------------

TEST(HeadOnImpact, ConservesMomentumAndObeysTheImpactLaw) {
  for (double e : {1.0, 0.75, 0.3}) {
    const HeadOnImpact h{20.0, 7.0, 1.3, -0.4, e};
    EXPECT_NEAR(h.m1 * h.u1_after() + h.m2 * h.u2_after(), h.m1 * h.u1 + h.m2 * h.u2, 1e-12);
    EXPECT_NEAR(h.u2_after() - h.u1_after(), -e * (h.u2 - h.u1), 1e-12);
  }
}

TEST(HeadOnImpact, EqualMassesTargetAtRestMatchBenchmarkFormulas) {
  // BENCHMARKS.md §A: V'_2 = (1 + e)/2 V_1, V'_1 = (1 − e)/2 V_1, loss (1 − e²)/2.
  for (double e : {1.0, 0.75, 0.5}) {
    const HeadOnImpact h{20.0, 20.0, 0.5, 0.0, e};
    EXPECT_NEAR(h.u2_after(), (1 + e) / 2 * 0.5, 1e-14);
    EXPECT_NEAR(h.u1_after(), (1 - e) / 2 * 0.5, 1e-14);
    EXPECT_NEAR(h.relative_energy_loss(), (1 - e * e) / 2, 1e-14);
  }
  EXPECT_NEAR(HeadOnImpact({20.0, 20.0, 1.0, 0.0, 0.75}).relative_energy_loss(), 0.21875, 1e-14);
}

TEST(HeadOnImpact, ElasticImpactKeepsEnergyForUnequalMasses) {
  const HeadOnImpact h{3.0, 11.0, 2.0, -1.0, 1.0};
  EXPECT_NEAR(h.relative_energy_loss(), 0.0, 1e-14);
}

// ----- spring–dashpot --------------------------------------------------------------------------

TEST(SpringDashpot, ClosedFormMatchesIntegratedOscillator) {
  for (double e : {1.0, 0.75, 0.25, 0.1}) {
    const SpringDashpot c = SpringDashpot::calibrated(0.03, e, 0.5);
    const double w0 = c.omega0, g = c.gamma;
    auto f = [&](double, const double* y, double* dy) {
      dy[0] = y[1];
      dy[1] = -2.0 * g * y[1] - w0 * w0 * y[0];  // Eq. 30
    };
    for (double frac : {0.1, 0.37, 0.5, 0.81, 1.0}) {
      const double t = frac * c.contact_time();
      const auto y = integrate<2>(f, {0.0, c.u0}, t);
      EXPECT_NEAR(y[0], c.overlap(t), 1e-10 * c.max_overlap()) << "e = " << e << ", t/Tc = " << frac;
      EXPECT_NEAR(y[1], c.overlap_rate(t), 1e-10 * c.u0);
    }
    // The contact ends with δ = 0 and rebounds at −e U_0 (Eq. 36).
    const auto end = integrate<2>(f, {0.0, c.u0}, c.contact_time());
    EXPECT_NEAR(end[0], 0.0, 1e-10 * c.max_overlap());
    EXPECT_NEAR(-end[1] / c.u0, e, 1e-9);
  }
}

TEST(SpringDashpot, CalibrationReachesTargetOverlapAndRestitution) {
  for (double e : {1.0, 0.9, 0.75, 0.5, 0.25, 0.1}) {
    const double delta_max = 0.003 * 10.0;
    const SpringDashpot c = SpringDashpot::calibrated(delta_max, e, 0.05);
    EXPECT_NEAR(c.restitution(), e, 1e-13);
    EXPECT_NEAR(c.max_overlap(), delta_max, 1e-13 * delta_max);
    // T_max is where the overlap stops growing, and no sampled overlap exceeds δ_max.
    EXPECT_NEAR(c.overlap_rate(c.time_of_max()), 0.0, 1e-12 * c.u0);
    double peak = 0.0;
    for (int i = 0; i <= 10000; ++i) peak = std::max(peak, c.overlap(c.contact_time() * i / 10000.0));
    EXPECT_LE(peak, delta_max * (1 + 1e-13));
    EXPECT_GT(peak, delta_max * (1 - 1e-6));
  }
}

TEST(SpringDashpot, ElasticLimitIsUndampedHalfPeriod) {
  const SpringDashpot c = SpringDashpot::calibrated(0.03, 1.0, 0.1);
  EXPECT_DOUBLE_EQ(c.omega0, 0.1 / 0.03);
  EXPECT_DOUBLE_EQ(c.gamma, 0.0);
  EXPECT_NEAR(c.time_of_max(), c.contact_time() / 2, 1e-15 * c.contact_time());
}

TEST(SpringDashpot, DampingMatchesTheMfixLigggthsForm) {
  // REFERENCES.md: η_n = 2 sqrt(k m) |ln e| / sqrt(π² + ln² e) equals 2 m γ_n.
  const double m = 20.0 / 2, pi = std::numbers::pi;
  for (double e : {0.9, 0.5, 0.1}) {
    const SpringDashpot c = SpringDashpot::calibrated(0.03, e, 1.0);
    const double k = m * c.omega0 * c.omega0;
    const double eta = 2 * std::sqrt(k * m) * std::abs(std::log(e)) / std::sqrt(pi * pi + std::log(e) * std::log(e));
    EXPECT_NEAR(eta, 2 * m * c.gamma, 1e-12 * eta);
  }
}

TEST(SpringDashpot, ContactLastsLongerAsRestitutionFalls) {
  // With δ_max held by the calibration the spring must soften as damping grows (paper Fig. 5).
  double previous = 0.0;
  for (double e : {1.0, 0.9, 0.7, 0.5, 0.3, 0.1}) {
    const double tc = calibrated_contact_time(0.03, e, 0.05);
    EXPECT_GT(tc, previous) << "e = " << e;
    previous = tc;
  }
  EXPECT_NEAR(calibrated_contact_time(0.03, 1.0, 0.05), std::numbers::pi * 0.03 / 0.05, 1e-14);
}

// ----- sliding to rolling ----------------------------------------------------------------------

TEST(SlidingToRolling, DiskRollsAtTwoThirdsAfterUOverThreeMuG) {
  const SlidingToRolling s{1.2, 0.0, 0.5, 0.3, 9.81, 0.5};
  EXPECT_NEAR(s.rolling_time(), 1.2 / (3 * 0.3 * 9.81), 1e-14);  // BENCHMARKS.md A6
  EXPECT_NEAR(s.rolling_velocity(), 2.0 / 3.0 * 1.2, 1e-14);
  EXPECT_NEAR(s.rolling_velocity() + s.rolling_angular_velocity() * s.radius, 0.0, 1e-14);
  EXPECT_DOUBLE_EQ(s.velocity(10 * s.rolling_time()), s.rolling_velocity());
}

TEST(SlidingToRolling, AngularMomentumAboutTheContactPointIsConserved) {
  // Friction acts at the contact point, weight and normal force on the vertical through it.
  for (double w0 : {0.0, 3.0, -8.0}) {
    const SlidingToRolling s{1.0, w0, 0.25, 0.2, 9.81, 0.5};
    const double m = 2.0, inertia = s.inertia_ratio * m * s.radius * s.radius;
    auto l = [&](double t) { return inertia * s.angular_velocity(t) - m * s.radius * s.velocity(t); };
    EXPECT_NEAR(l(s.rolling_time()), l(0.0), 1e-12);
    EXPECT_NEAR(s.rolling_velocity() + s.rolling_angular_velocity() * s.radius, 0.0, 1e-12) << w0;
  }
}

// ----- oblique impacts -------------------------------------------------------------------------

// Rigid disk on a linear spring–dashpot wall contact with a sliding Coulomb force μ k_n δ
// against the slip: state (δ, δ', u_t, ω).
std::array<double, 4> integrate_sliding(const ObliqueImpact& im, const SpringDashpot& c) {
  const double sgn = im.initial_slip() > 0 ? 1.0 : -1.0;
  auto f = [&](double, const double* y, double* dy) {
    const double ft = -sgn * im.mu * c.omega0 * c.omega0 * y[0];  // F_t / m
    dy[0] = y[1];
    dy[1] = -2.0 * c.gamma * y[1] - c.omega0 * c.omega0 * y[0];
    dy[2] = ft;
    dy[3] = ft / (im.inertia_ratio * im.radius);
  };
  return integrate<4>(f, {0.0, im.u_n, im.u_t, im.omega}, c.contact_time());
}

TEST(ObliqueImpact, GrossSlidingImpulseIsMuTimesNormalImpulse) {
  for (double e : {1.0, 0.6}) {
    ObliqueImpact im{1.0, 1.0, 0.0, 0.5, 0.5, e, 0.1};
    ASSERT_TRUE(im.gross_sliding());
    const SpringDashpot c = SpringDashpot::calibrated(0.0015, e, im.u_n);
    const auto y = integrate_sliding(im, c);
    EXPECT_NEAR(-y[1], -im.normal_velocity_after(), 1e-9);
    EXPECT_NEAR(y[2], im.sliding_tangential_velocity_after(), 1e-10);
    EXPECT_NEAR(y[3], im.sliding_angular_velocity_after(), 1e-9);
    // and the slip kept its sign, as the gross-sliding assumption needs
    EXPECT_GT(y[2] + y[3] * im.radius, 0.0);
  }
}

TEST(ObliqueImpact, GrossSlidingCriterion) {
  // Slip change over the impact is μ (1 + e) u_n (1 + 1/j) = 3 μ (1 + e) u_n for a disk.
  EXPECT_TRUE((ObliqueImpact{1.0, 0.61, 0.0, 1.0, 0.5, 1.0, 0.1}).gross_sliding());
  EXPECT_FALSE((ObliqueImpact{1.0, 0.59, 0.0, 1.0, 0.5, 1.0, 0.1}).gross_sliding());
  EXPECT_TRUE((ObliqueImpact{1.0, 0.0, -2.0, 0.5, 0.5, 1.0, 0.1}).gross_sliding());  // spin only
}

TEST(StickingImpact, ClosedFormMatchesIntegratedTangentialSpring) {
  for (double alpha : {1.0, 1.0 / 3.0, 0.7}) {
    for (double gamma_t : {0.0, 40.0}) {
      StickingImpact st;
      st.impact = ObliqueImpact{1.0, 0.8, 0.5, 0.5, 0.5, 1.0, 0.0};
      const SpringDashpot c = SpringDashpot::calibrated(0.0015, 0.8, 1.0);
      st.omega0 = c.omega0;
      st.gamma_n = c.gamma;
      st.stiffness_ratio = alpha;
      st.gamma_t = gamma_t;
      // state (ε, u_t, ω); F_t/m = −α ω_0² ε − 2 γ_t s
      auto f = [&](double, const double* y, double* dy) {
        const double s = y[1] + y[2] * st.impact.radius;
        const double ft = -alpha * c.omega0 * c.omega0 * y[0] - 2.0 * gamma_t * s;
        dy[0] = s;
        dy[1] = ft;
        dy[2] = ft / (st.impact.inertia_ratio * st.impact.radius);
      };
      const auto y = integrate<3>(f, {0.0, st.impact.u_t, st.impact.omega}, st.contact_time());
      EXPECT_NEAR(y[1], st.tangential_velocity_after(), 1e-10) << alpha << " " << gamma_t;
      EXPECT_NEAR(y[2], st.angular_velocity_after(), 1e-9);
      EXPECT_NEAR(y[1] + y[2] * st.impact.radius, st.slip_after(), 1e-10);
    }
  }
}

TEST(StickingImpact, TunedStiffnessReversesTheSlipAndNeedsConstantFriction) {
  // α (1 + 1/j) = 1, e = 1, γ_t = 0: ω_t = ω_0, so the slip reverses exactly at separation and
  // k_t ε / (k_n δ) = α s0 / u_n over the whole contact.
  StickingImpact st;
  st.impact = ObliqueImpact{1.0, 0.9, 0.0, 0.5, 0.5, 1.0, 0.0};
  const SpringDashpot c = SpringDashpot::calibrated(0.0015, 1.0, 1.0);
  st.omega0 = c.omega0;
  st.gamma_n = 0.0;
  st.stiffness_ratio = 1.0 / 3.0;
  EXPECT_NEAR(st.slip_after(), -0.9, 1e-12);
  EXPECT_NEAR(st.tangential_velocity_after(), 0.9 - 2 * 0.9 / 3, 1e-12);
  EXPECT_NEAR(st.friction_needed(), 0.9 / 3, 1e-9);
}

}  // namespace
}  // namespace ibdem::analytic
