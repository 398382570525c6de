#include "solver/dem/contact_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace ibdem::dem {

namespace {

std::string describe(const std::string& key, double value, const std::string& allowed) {
  std::ostringstream s;
  s << key << " = " << value << " is outside the allowed range " << allowed;
  return s.str();
}

// Each check rejects NaN as well: the comparisons are written so that NaN fails them.
void require(bool ok, const char* key, double value, const char* allowed) {
  if (!ok) throw ParameterError(key, value, allowed);
}

}  // namespace

ParameterError::ParameterError(std::string key, double value, std::string allowed)
    : std::invalid_argument(describe(key, value, allowed)),
      key_(std::move(key)),
      value_(value),
      allowed_(std::move(allowed)) {}

ContactModel::ContactModel(const ContactParameters& p) : p_(p) {
  const double dr = p.delta_max_over_radius;
  require(dr > 0.0 && dr < 0.1, keys::delta_max_over_radius, dr, "0 < value < 0.1");
  require(p.restitution > 0.0 && p.restitution <= 1.0, keys::restitution, p.restitution,
          "0 < value <= 1");
  require(p.friction >= 0.0 && std::isfinite(p.friction), keys::friction, p.friction,
          "value >= 0");
  require(p.impact_velocity > 0.0 && std::isfinite(p.impact_velocity), keys::impact_velocity,
          p.impact_velocity, "value > 0");
  require(p.tangential_stiffness_ratio >= 0.0 && std::isfinite(p.tangential_stiffness_ratio),
          keys::tangential_stiffness_ratio, p.tangential_stiffness_ratio, "value >= 0");
  require(p.tangential_damping >= 0.0 && std::isfinite(p.tangential_damping),
          keys::tangential_damping, p.tangential_damping, "value >= 0");

  // The paper recommends 0.001–0.005 (§2.4); outside it the run is allowed but flagged.
  if (dr < 0.001 || dr > 0.005) {
    std::ostringstream s;
    s << keys::delta_max_over_radius << " = " << dr
      << " is outside the recommended range 0.001-0.005 (paper §2.4)";
    warnings_.push_back(s.str());
  }

  const double ln_e = std::log(p.restitution);
  xi_ = -ln_e / std::sqrt(std::numbers::pi * std::numbers::pi + ln_e * ln_e);
  // γ_n T_max = ξ atan(√(1−ξ²)/ξ)/√(1−ξ²); atan2 keeps the e_n = 1 limit (ξ = 0) exact.
  const double s = std::sqrt(1.0 - xi_ * xi_);
  const double gamma_t_max = xi_ * std::atan2(s, xi_) / s;
  omega0_r_ = p.impact_velocity / dr * std::exp(-gamma_t_max);
}

double ContactModel::damped_frequency(double r_eq) const {
  return natural_frequency(r_eq) * std::sqrt(1.0 - xi_ * xi_);
}

double ContactModel::contact_duration(double r_eq) const {
  return std::numbers::pi / damped_frequency(r_eq);
}

double ContactModel::time_of_max_overlap(double r_eq) const {
  const double wd = damped_frequency(r_eq);
  return std::atan2(wd, xi_ * natural_frequency(r_eq)) / wd;
}

double ContactModel::max_overlap(double r_eq) const {
  const double w0 = natural_frequency(r_eq);
  return p_.impact_velocity / w0 * std::exp(-xi_ * w0 * time_of_max_overlap(r_eq));
}

PairCoefficients ContactModel::pair(double r_eq, double m_eff) const {
  const double w0 = natural_frequency(r_eq);
  PairCoefficients c;
  c.m_eff = m_eff;
  c.k_n = m_eff * w0 * w0;
  c.gamma_n = xi_ * w0;
  c.k_t = p_.tangential_stiffness_ratio * c.k_n;
  c.gamma_t = p_.tangential_damping;
  c.mu = p_.friction;
  return c;
}

double ContactModel::equivalent_radius(double r_i, double r_j) { return std::min(r_i, r_j); }

double ContactModel::reduced_mass(double m_i, double m_j) {
  if (std::isinf(m_j)) return m_i;
  if (std::isinf(m_i)) return m_j;
  return m_i * m_j / (m_i + m_j);
}

double time_step(double contact_duration, int steps_per_contact) {
  if (!(contact_duration > 0.0)) throw std::invalid_argument("contact duration must be > 0");
  if (steps_per_contact < 1) throw std::invalid_argument("steps_per_contact must be >= 1");
  return contact_duration / steps_per_contact;
}

int substeps(double fluid_dt, double contact_duration, int steps_per_contact) {
  const double dt_max = time_step(contact_duration, steps_per_contact);
  if (!(fluid_dt > 0.0)) throw std::invalid_argument("fluid time step must be > 0");
  // The 1e-12 guard keeps δt = k·dt_max exactly (up to round-off) at k sub-steps, not k + 1.
  const double n = std::ceil(fluid_dt / dt_max * (1.0 - 1e-12));
  return std::max(1, static_cast<int>(n));
}

}  // namespace ibdem::dem
