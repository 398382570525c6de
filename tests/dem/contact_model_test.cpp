// ContactModel: range checks on every input (ParameterError naming the case-file key), the
// recommendation warning, and the closed-form calibration of METHOD.md §4 checked against the
// damped-oscillator solution it comes from (Eqs. 30–38).

#include "solver/dem/contact_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

namespace ibdem::dem {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

ContactParameters valid() {
  ContactParameters p;
  p.delta_max_over_radius = 0.003;
  p.restitution = 0.75;
  p.friction = 0.3;
  p.impact_velocity = 1.0;
  return p;
}

// Builds a model from `p` and expects a ParameterError naming `key`, with the value and the
// allowed range in the message.
void expect_rejected(const ContactParameters& p, const std::string& key, const std::string& what) {
  SCOPED_TRACE(what);
  try {
    ContactModel m(p);
    ADD_FAILURE() << "no ParameterError for " << what;
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.key(), key);
    const std::string msg = e.what();
    EXPECT_NE(msg.find(key), std::string::npos) << msg;
    EXPECT_NE(msg.find("allowed range"), std::string::npos) << msg;
    EXPECT_FALSE(e.allowed().empty());
  }
}

TEST(ContactModel, RejectsRestitutionOutsideZeroOne) {
  for (double e : {0.0, -0.5, 1.0 + 1e-12, 2.0, kNaN, kInf}) {
    ContactParameters p = valid();
    p.restitution = e;
    expect_rejected(p, keys::restitution, "e_n = " + std::to_string(e));
  }
}

TEST(ContactModel, AcceptsRestitutionInHalfOpenInterval) {
  for (double e : {1e-6, 0.1, 0.5, 1.0}) {
    ContactParameters p = valid();
    p.restitution = e;
    EXPECT_NO_THROW(ContactModel m(p)) << e;
  }
}

TEST(ContactModel, RejectsNegativeOrNonFiniteFriction) {
  for (double mu : {-1e-12, -0.3, kNaN, kInf}) {
    ContactParameters p = valid();
    p.friction = mu;
    expect_rejected(p, keys::friction, "mu = " + std::to_string(mu));
  }
  ContactParameters p = valid();
  p.friction = 0.0;  // frictionless is allowed
  EXPECT_NO_THROW(ContactModel m(p));
}

TEST(ContactModel, RejectsOverlapRatioOutsideOpenInterval) {
  for (double r : {0.0, -0.003, 0.1, 0.2, kNaN, kInf}) {
    ContactParameters p = valid();
    p.delta_max_over_radius = r;
    expect_rejected(p, keys::delta_max_over_radius, "delta_max/R = " + std::to_string(r));
  }
  for (double r : {1e-6, 0.0999}) {
    ContactParameters p = valid();
    p.delta_max_over_radius = r;
    EXPECT_NO_THROW(ContactModel m(p)) << r;
  }
}

TEST(ContactModel, RejectsNonPositiveImpactVelocity) {
  for (double u : {0.0, -1.0, kNaN, kInf}) {
    ContactParameters p = valid();
    p.impact_velocity = u;
    expect_rejected(p, keys::impact_velocity, "U_0 = " + std::to_string(u));
  }
}

TEST(ContactModel, RejectsNegativeOrNaNTangentialParameters) {
  for (double a : {-0.1, kNaN}) {
    ContactParameters p = valid();
    p.tangential_stiffness_ratio = a;
    expect_rejected(p, keys::tangential_stiffness_ratio, "alpha = " + std::to_string(a));
    p = valid();
    p.tangential_damping = a;
    expect_rejected(p, keys::tangential_damping, "gamma_t = " + std::to_string(a));
  }
}

TEST(ContactModel, WarnsOutsideRecommendedOverlapRangeOnly) {
  for (double r : {0.001, 0.003, 0.005}) {
    ContactParameters p = valid();
    p.delta_max_over_radius = r;
    EXPECT_TRUE(ContactModel(p).warnings().empty()) << r;
  }
  for (double r : {0.0009, 0.0051, 0.05}) {
    ContactParameters p = valid();
    p.delta_max_over_radius = r;
    const ContactModel m(p);
    ASSERT_EQ(m.warnings().size(), 1u) << r;
    EXPECT_NE(m.warnings()[0].find(keys::delta_max_over_radius), std::string::npos);
    EXPECT_NE(m.warnings()[0].find("0.001-0.005"), std::string::npos);
  }
}

// The closed form must be the inverse of the oscillator it was derived from: with k_n = m ω_0²
// and γ_n = ξ ω_0, δ(t) = (U_0/ω_d) e^{−γ_n t} sin(ω_d t) (Eq. 31) must peak at T_max with the
// value (δ_max/R) R and return to zero at T_c with δ'(T_c)/U_0 = −e_n.  These are identities:
// the tolerance is round-off (a few ulps through exp, atan, sqrt).
TEST(ContactModel, CalibrationInvertsTheDampedOscillator) {
  for (double e : {0.05, 0.1, 0.25, 0.5, 0.75, 0.9, 1.0}) {
    for (double u0 : {0.01, 1.0, 10.0}) {
      SCOPED_TRACE("e_n = " + std::to_string(e) + ", U_0 = " + std::to_string(u0));
      ContactParameters p = valid();
      p.restitution = e;
      p.impact_velocity = u0;
      const ContactModel m(p);
      const double r_eq = 10.0, mass = 20.0;
      const PairCoefficients k = m.pair(r_eq, mass);
      const double w0 = std::sqrt(k.k_n / k.m_eff);
      EXPECT_NEAR(w0, m.natural_frequency(r_eq), 1e-13 * w0);
      const double wd = std::sqrt(w0 * w0 - k.gamma_n * k.gamma_n);
      EXPECT_NEAR(wd, m.damped_frequency(r_eq), 1e-13 * wd);
      auto delta = [&](double t) { return u0 / wd * std::exp(-k.gamma_n * t) * std::sin(wd * t); };
      auto delta_rate = [&](double t) {
        return u0 * std::exp(-k.gamma_n * t) * (std::cos(wd * t) - k.gamma_n / wd * std::sin(wd * t));
      };
      const double tc = m.contact_duration(r_eq), tmax = m.time_of_max_overlap(r_eq);
      const double dmax = p.delta_max_over_radius * r_eq;
      EXPECT_NEAR(m.max_overlap(r_eq), dmax, 1e-13 * dmax);
      EXPECT_NEAR(delta(tmax), dmax, 1e-12 * dmax);
      EXPECT_NEAR(delta_rate(tmax), 0.0, 1e-12 * u0);  // T_max is the peak
      EXPECT_NEAR(delta(tc), 0.0, 1e-12 * dmax);
      EXPECT_NEAR(-delta_rate(tc) / u0, e, 1e-12);
      EXPECT_NEAR(std::exp(-k.gamma_n * tc), e, 1e-13);
      // The peak is a maximum: the overlap is smaller a little before and after it.
      EXPECT_LT(delta(0.9 * tmax), dmax);
      EXPECT_LT(delta(1.1 * tmax), dmax);
    }
  }
}

TEST(ContactModel, PairCoefficientsScaleWithReducedMassAndRadius) {
  ContactParameters p = valid();
  p.tangential_stiffness_ratio = 0.8;
  p.tangential_damping = 0.02;
  const ContactModel m(p);
  EXPECT_DOUBLE_EQ(ContactModel::reduced_mass(20.0, 20.0), 10.0);
  EXPECT_DOUBLE_EQ(ContactModel::reduced_mass(20.0, ContactModel::infinite_mass), 20.0);
  EXPECT_DOUBLE_EQ(ContactModel::reduced_mass(ContactModel::infinite_mass, 5.0), 5.0);
  EXPECT_DOUBLE_EQ(ContactModel::equivalent_radius(10.0, 4.0), 4.0);
  const PairCoefficients a = m.pair(10.0, 10.0), b = m.pair(10.0, 20.0), c = m.pair(5.0, 10.0);
  // Same ω_0 and damping rate for any mass at one radius: k_n ∝ m_ij.
  EXPECT_NEAR(b.k_n / a.k_n, 2.0, 1e-14);
  EXPECT_DOUBLE_EQ(a.gamma_n, b.gamma_n);
  // ω_0 ∝ 1/R_eq, so k_n ∝ 1/R_eq² and T_c ∝ R_eq.
  EXPECT_NEAR(c.k_n / a.k_n, 4.0, 1e-13);
  EXPECT_NEAR(m.contact_duration(5.0) / m.contact_duration(10.0), 0.5, 1e-14);
  EXPECT_NEAR(a.k_t, 0.8 * a.k_n, 1e-14 * a.k_n);
  EXPECT_EQ(a.gamma_t, 0.02);
  EXPECT_EQ(a.mu, 0.3);
}

TEST(ContactModel, TimeStepAndSubsteps) {
  EXPECT_DOUBLE_EQ(time_step(2.0, 100), 0.02);
  EXPECT_THROW(time_step(0.0, 100), std::invalid_argument);
  EXPECT_THROW(time_step(1.0, 0), std::invalid_argument);
  // δt = 3 T_c/25 exactly needs 3 sub-steps, a hair more needs 4.
  EXPECT_EQ(substeps(3.0 * 0.04, 1.0, 25), 3);
  EXPECT_EQ(substeps(3.0 * 0.04 * (1.0 + 1e-9), 1.0, 25), 4);
  EXPECT_EQ(substeps(1e-6, 1.0, 25), 1);
}

}  // namespace
}  // namespace ibdem::dem
