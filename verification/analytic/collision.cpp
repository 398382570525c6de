#include "verification/analytic/collision.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ibdem::analytic {

namespace {
constexpr double pi = std::numbers::pi;
double sign(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }
}  // namespace

// ----- head-on impact --------------------------------------------------------------------------

double HeadOnImpact::u1_after() const { return (m1 * u1 + m2 * u2 - m2 * e * (u1 - u2)) / (m1 + m2); }
double HeadOnImpact::u2_after() const { return (m1 * u1 + m2 * u2 + m1 * e * (u1 - u2)) / (m1 + m2); }
double HeadOnImpact::kinetic_energy_before() const { return 0.5 * (m1 * u1 * u1 + m2 * u2 * u2); }
double HeadOnImpact::kinetic_energy_after() const {
  const double a = u1_after(), b = u2_after();
  return 0.5 * (m1 * a * a + m2 * b * b);
}
double HeadOnImpact::relative_energy_loss() const {
  return (kinetic_energy_before() - kinetic_energy_after()) / kinetic_energy_before();
}

// ----- spring–dashpot normal contact -----------------------------------------------------------

double SpringDashpot::damping_ratio(double e) {
  if (!(e > 0.0 && e <= 1.0)) throw std::invalid_argument("restitution must be in (0, 1]");
  const double l = std::log(e);
  return -l / std::sqrt(pi * pi + l * l);
}

SpringDashpot SpringDashpot::calibrated(double delta_max, double e, double u0) {
  // δ_max = (u0/ω_0) exp(−γ T_max) with γ = ξ ω_0 and ω_0 T_max = atan(√(1−ξ²)/ξ)/√(1−ξ²):
  // γ T_max does not depend on ω_0, so ω_0 follows in closed form (METHOD.md §4).
  const double xi = damping_ratio(e);
  const double s = std::sqrt(1.0 - xi * xi);
  const double gamma_tmax = xi * std::atan2(s, xi) / s;  // atan2 keeps ξ = 0 (e = 1) exact
  SpringDashpot c;
  c.omega0 = u0 / delta_max * std::exp(-gamma_tmax);
  c.gamma = xi * c.omega0;
  c.u0 = u0;
  return c;
}

double SpringDashpot::damped_frequency() const {
  const double w2 = omega0 * omega0 - gamma * gamma;
  if (!(w2 > 0.0)) throw std::domain_error("spring-dashpot is not underdamped");
  return std::sqrt(w2);
}
double SpringDashpot::contact_time() const { return pi / damped_frequency(); }
double SpringDashpot::time_of_max() const {
  const double wd = damped_frequency();
  return std::atan2(wd, gamma) / wd;
}
double SpringDashpot::max_overlap() const { return u0 / omega0 * std::exp(-gamma * time_of_max()); }
double SpringDashpot::restitution() const { return std::exp(-gamma * contact_time()); }
double SpringDashpot::overlap(double t) const {
  const double wd = damped_frequency();
  return u0 / wd * std::exp(-gamma * t) * std::sin(wd * t);
}
double SpringDashpot::overlap_rate(double t) const {
  const double wd = damped_frequency();
  return u0 * std::exp(-gamma * t) * (std::cos(wd * t) - gamma / wd * std::sin(wd * t));
}

double calibrated_contact_time(double delta_max, double e, double u0) {
  return SpringDashpot::calibrated(delta_max, e, u0).contact_time();
}

// ----- sliding to rolling ----------------------------------------------------------------------

double SlidingToRolling::rolling_time() const {
  return std::abs(initial_slip()) / (mu * g * (1.0 + 1.0 / inertia_ratio));
}
double SlidingToRolling::velocity(double t) const {
  const double tt = std::min(t, rolling_time());
  return u0 - sign(initial_slip()) * mu * g * tt;
}
double SlidingToRolling::angular_velocity(double t) const {
  const double tt = std::min(t, rolling_time());
  return omega0 - sign(initial_slip()) * mu * g * tt / (inertia_ratio * radius);
}

// ----- oblique impact, gross sliding -----------------------------------------------------------

bool ObliqueImpact::gross_sliding() const {
  return mu * (1.0 + e) * u_n * (1.0 + 1.0 / inertia_ratio) < std::abs(initial_slip());
}
double ObliqueImpact::sliding_tangential_velocity_after() const {
  return u_t - sign(initial_slip()) * mu * (1.0 + e) * u_n;
}
double ObliqueImpact::sliding_angular_velocity_after() const {
  return omega - sign(initial_slip()) * mu * (1.0 + e) * u_n / (inertia_ratio * radius);
}

// ----- oblique impact, sticking tangential spring ----------------------------------------------

double StickingImpact::tangential_frequency() const {
  const double kappa = 1.0 + 1.0 / impact.inertia_ratio;
  const double beta = gamma_t * kappa;
  const double w2 = stiffness_ratio * omega0 * omega0 * kappa - beta * beta;
  if (!(w2 > 0.0)) throw std::domain_error("tangential oscillator is not underdamped");
  return std::sqrt(w2);
}

double StickingImpact::contact_time() const {
  return SpringDashpot{omega0, gamma_n, impact.u_n}.contact_time();
}

double StickingImpact::slip_after() const {
  const double kappa = 1.0 + 1.0 / impact.inertia_ratio;
  const double beta = gamma_t * kappa;
  const double w = tangential_frequency();
  const double tc = contact_time();
  return impact.initial_slip() * std::exp(-beta * tc) * (std::cos(w * tc) - beta / w * std::sin(w * tc));
}

double StickingImpact::tangential_velocity_after() const {
  const double kappa = 1.0 + 1.0 / impact.inertia_ratio;
  return impact.u_t + (slip_after() - impact.initial_slip()) / kappa;  // J/m
}

double StickingImpact::angular_velocity_after() const {
  const double kappa = 1.0 + 1.0 / impact.inertia_ratio;
  const double j_over_m = (slip_after() - impact.initial_slip()) / kappa;
  return impact.omega + j_over_m / (impact.inertia_ratio * impact.radius);  // J R / I
}

double StickingImpact::friction_needed() const {
  const double kappa = 1.0 + 1.0 / impact.inertia_ratio;
  const double beta = gamma_t * kappa;
  const double w = tangential_frequency();
  const SpringDashpot normal{omega0, gamma_n, impact.u_n};
  const double tc = contact_time();
  const double s0 = impact.initial_slip();
  double worst = 0.0;
  const int n = 2000;
  for (int i = 1; i < n; ++i) {
    const double t = tc * i / n;
    const double eps = s0 / w * std::exp(-beta * t) * std::sin(w * t);
    worst = std::max(worst, stiffness_ratio * std::abs(eps) / normal.overlap(t));
  }
  return worst;
}

}  // namespace ibdem::analytic
