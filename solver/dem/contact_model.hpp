#pragma once
// The soft-sphere contact law of METHOD.md §4 as a value: built once from the user's physical
// targets (δ_max/R, e_n, μ, U_0, k_t/k_n, γ_t), validated, then asked for the coefficients of
// any pair.  The arithmetic of a contact lives in contact_kernel.hpp.
//
// Per-pair coefficients.  The calibration fixes the natural frequency ω_0 and the damping ratio
// ξ = γ_n/ω_0 so that a normal impact at U_0 reaches δ_max and rebounds with e_n (Eqs. 30–38).
// For a pair the stiffness then follows from its own reduced mass, k_n = m_ij ω_0²,
// γ_n = ξ ω_0, so every pair, whatever its masses, has the calibrated e_n and reaches the same
// δ_max/R_eq at the impact speed U_0.  The choices:
//   m_ij  = m_i m_j / (m_i + m_j) for two free disks; m_i alone against a wall or a body whose
//           motion is prescribed (infinite mass), METHOD.md §4.
//   R_eq  = min(R_i, R_j) for two disks and R_i against a wall, δ_max = (δ_max/R) R_eq.  This
//           gives δ_max = (δ_max/R) R for two equal disks and for a disk on a wall, as in the
//           paper's dry tests, and keeps the overlap a fraction of the smaller body's radius
//           for unequal pairs (a harmonic-mean radius would tend to twice the smaller radius).
//   Since ω_0 ∝ 1/R_eq, T_c = π/ω_d depends on R_eq only, not on the masses.

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace ibdem::dem {

// Names of the case-file keys that the parameters come from (INTERFACE.md).
namespace keys {
inline constexpr const char* delta_max_over_radius = "contact.delta_max_over_radius";
inline constexpr const char* restitution = "contact.restitution";
inline constexpr const char* friction = "contact.friction";
inline constexpr const char* impact_velocity = "contact.impact_velocity";
inline constexpr const char* tangential_stiffness_ratio = "contact.tangential_stiffness_ratio";
inline constexpr const char* tangential_damping = "contact.tangential_damping";
}  // namespace keys

struct ContactParameters {
  double delta_max_over_radius = 0.003;  // [-]   δ_max / R_eq at the impact speed U_0
  double restitution = 1.0;              // [-]   e_n in (0, 1]
  double friction = 0.0;                 // [-]   Coulomb μ ≥ 0
  double impact_velocity = 0.0;          // [L/T] U_0 > 0, the expected normal impact speed
  double tangential_stiffness_ratio = 1.0;  // [-] α = k_t/k_n ≥ 0 (α = 1 for disks, §4)
  double tangential_damping = 0.0;       // [1/T] γ_t ≥ 0, F_t ∋ −2 γ_t m_ij U_t (Eq. 25)
};

// A parameter outside its allowed range.  Carries the case-file key and the range so that the
// CLI can print one line naming both (INTERFACE.md, exit code 2).
class ParameterError : public std::invalid_argument {
 public:
  ParameterError(std::string key, double value, std::string allowed);
  const std::string& key() const { return key_; }
  double value() const { return value_; }
  const std::string& allowed() const { return allowed_; }

 private:
  std::string key_;
  double value_;
  std::string allowed_;
};

// Coefficients of one pair, ready for the kernels.
struct PairCoefficients {
  double k_n = 0.0;      // [M/T²] normal stiffness (per unit depth)
  double gamma_n = 0.0;  // [1/T]  normal damping rate, F ∋ −2 γ_n m_ij U_n
  double k_t = 0.0;      // [M/T²] tangential stiffness
  double gamma_t = 0.0;  // [1/T]  tangential damping rate
  double mu = 0.0;       // [-]    Coulomb friction
  double m_eff = 0.0;    // [M]    m_ij
};

class ContactModel {
 public:
  // Throws ParameterError on a value outside its range; values that are allowed but outside
  // the paper's recommendation are listed in warnings() (never printed here).
  explicit ContactModel(const ContactParameters& p);

  const ContactParameters& parameters() const { return p_; }
  const std::vector<std::string>& warnings() const { return warnings_; }

  // ξ = −ln e / sqrt(π² + ln² e), so that γ_n = ξ ω_0 (METHOD.md §4).
  double damping_ratio() const { return xi_; }
  // ω_0 of a pair with equivalent radius r_eq: (U_0/δ_max) exp(−ξ atan(√(1−ξ²)/ξ)/√(1−ξ²)).
  double natural_frequency(double r_eq) const { return omega0_r_ / r_eq; }
  double damped_frequency(double r_eq) const;         // ω_d = ω_0 √(1 − ξ²)
  double contact_duration(double r_eq) const;         // T_c = π/ω_d            (Eq. 32)
  double time_of_max_overlap(double r_eq) const;      // T_max = atan(ω_d/γ_n)/ω_d (Eq. 33)
  double max_overlap(double r_eq) const;              // δ_max at U_0 = (δ_max/R) r_eq (Eq. 34)

  PairCoefficients pair(double r_eq, double m_eff) const;

  static double equivalent_radius(double r_i, double r_j);   // min(R_i, R_j)
  static double wall_equivalent_radius(double r_i) { return r_i; }
  // m_i m_j/(m_i + m_j); an infinite mass (wall, prescribed body) gives the other mass.
  static double reduced_mass(double m_i, double m_j);
  static constexpr double infinite_mass = std::numeric_limits<double>::infinity();

 private:
  ContactParameters p_;
  std::vector<std::string> warnings_;
  double xi_ = 0.0;
  double omega0_r_ = 0.0;  // ω_0 · R_eq [L/T]: the calibration without the pair's size
};

// dt = T_c / steps_per_contact: the paper resolves a contact with 100 steps in the dry tests
// and asks 10–50 at least (METHOD.md §4).
double time_step(double contact_duration, int steps_per_contact = 100);

// DEM sub-steps inside one fluid step δt: n_sub = ceil(δt / (T_c / steps_per_contact)), at
// least 1.  METHOD.md §4 asks n_sub ≥ ceil(δt / (T_c/25)), hence the default.
int substeps(double fluid_dt, double contact_duration, int steps_per_contact = 25);

}  // namespace ibdem::dem
