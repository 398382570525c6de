#pragma once
// Analytical references of the dry collision benchmarks (BENCHMARKS.md A1–A6), in whatever
// consistent units the caller uses.  These are independent of solver/dem: they restate the
// equations, they do not call the solver's calibration.
//
// Sources:
//  - Head-on impact with a restitution coefficient: momentum conservation plus Newton's impact
//    law V'_2 − V'_1 = −e (V_2 − V_1) (paper Eqs. 41–43; BENCHMARKS.md §A).
//  - Linear spring–dashpot normal contact, paper Eqs. 30–38 as repaired in METHOD.md §4: the
//    overlap is a damped oscillator δ'' + 2 γ_n δ' + ω_0² δ = 0, δ(0) = 0, δ'(0) = U_0.
//  - Friction (A6): rigid-disk dynamics under Coulomb friction; the sliding phases follow from
//    Newton–Euler with |F_t| = μ F_n, the impact results from the impulse form of the same laws
//    (e.g. W. J. Stronge, "Impact Mechanics", Cambridge University Press 2000, ch. 5 for the
//    rigid-body impact with friction; the billiard-ball slide-to-roll problem in any
//    rigid-body dynamics text).  The sticking impact is the tangential spring–dashpot of
//    METHOD.md §4 (Eqs. 22–25) without slip, solved here in closed form.  Single-impact tests of
//    this kind are the particle-level DEM benchmarks of H. Chung & J. Y. Ooi, "Benchmark tests
//    for verifying discrete element modelling codes at particle impact level", Granular Matter
//    13 (2011) 643–656; the closed forms below are derived for the 2D linear model of this
//    project, not copied from there.

namespace ibdem::analytic {

// ---------------------------------------------------------------------------------------------
// Head-on impact of two bodies on a line (rigid-body impact law).
struct HeadOnImpact {
  double m1 = 1.0, m2 = 1.0;  // masses
  double u1 = 0.0, u2 = 0.0;  // velocities before, u1 > u2 for an impact
  double e = 1.0;             // normal restitution coefficient

  double u1_after() const;  // (m1 u1 + m2 u2 − m2 e (u1 − u2)) / (m1 + m2)
  double u2_after() const;  // (m1 u1 + m2 u2 + m1 e (u1 − u2)) / (m1 + m2)
  double kinetic_energy_before() const;
  double kinetic_energy_after() const;
  // (KE_before − KE_after) / KE_before; (1 − e²)/2 for equal masses with u2 = 0.
  double relative_energy_loss() const;
};

// ---------------------------------------------------------------------------------------------
// Linear spring–dashpot normal contact (Eqs. 30–38).
struct SpringDashpot {
  double omega0 = 1.0;  // ω_0 = sqrt(k_n / m_ij)
  double gamma = 0.0;   // γ_n, the damping rate (F_damp = −2 γ_n m_ij δ')
  double u0 = 1.0;      // δ'(0): the normal approach speed at first touch

  // ξ = −ln e / sqrt(π² + ln² e), so that a contact with γ_n = ξ ω_0 restitutes e.
  static double damping_ratio(double e);
  // The calibration of paper §2.4: ω_0 and γ_n such that an impact at u0 reaches the overlap
  // delta_max and rebounds with restitution e.
  static SpringDashpot calibrated(double delta_max, double e, double u0);

  double damped_frequency() const;   // ω_d = sqrt(ω_0² − γ_n²)
  double contact_time() const;       // T_c = π / ω_d                          (Eq. 32)
  double time_of_max() const;        // T_max = atan(ω_d / γ_n) / ω_d           (Eq. 33)
  double max_overlap() const;        // δ(T_max) = (u0/ω_0) exp(−γ_n T_max)    (Eq. 34)
  double restitution() const;        // exp(−γ_n T_c)                           (Eq. 36)
  double overlap(double t) const;    // (u0/ω_d) e^{−γ t} sin(ω_d t) on [0, T_c]  (Eq. 31)
  double overlap_rate(double t) const;  // dδ/dt
};

// T_c of the calibrated contact as a function of the restitution (paper Fig. 5): δ_max and the
// impact speed held fixed.
double calibrated_contact_time(double delta_max, double e, double u0);

// ---------------------------------------------------------------------------------------------
// A disk thrown along a horizontal wall under gravity: it slides, friction μ m g slows the
// centre and spins the disk up until the contact point stops slipping; from then on it rolls.
// Sign convention: x along the wall, the wall below the disk, ω counter-clockwise; the contact
// point moves at s = u + ω R, rolling is s = 0 (ω = −u/R).
struct SlidingToRolling {
  double u0 = 1.0;             // initial centre velocity along the wall
  double omega0 = 0.0;         // initial angular velocity
  double radius = 1.0;
  double mu = 0.3;
  double g = 9.81;             // gravity magnitude (pressing the disk on the wall)
  double inertia_ratio = 0.5;  // j = I / (m R²); 1/2 for a uniform disk

  double initial_slip() const { return u0 + omega0 * radius; }
  // t_roll = |s_0| / (μ g (1 + 1/j)); u0/(3 μ g) for a disk starting without spin.
  double rolling_time() const;
  double velocity(double t) const;          // u(t), constant once rolling
  double angular_velocity(double t) const;  // ω(t)
  double rolling_velocity() const { return velocity(rolling_time()); }  // 2 u0/3 for a disk
  double rolling_angular_velocity() const { return angular_velocity(rolling_time()); }
};

// ---------------------------------------------------------------------------------------------
// Oblique impact of a disk on a plane wall at rest (no gravity).  Frame: n from the disk into
// the wall, t = e_z × n; u_n > 0 is the approach speed, u_t the centre velocity along t and ω
// the angular velocity, so the contact point slips at s = u_t + ω R.
struct ObliqueImpact {
  double u_n = 1.0;
  double u_t = 0.0;
  double omega = 0.0;
  double radius = 1.0;
  double inertia_ratio = 0.5;  // j = I/(m R²)
  double e = 1.0;              // normal restitution of the contact
  double mu = 0.0;

  double initial_slip() const { return u_t + omega * radius; }
  double normal_velocity_after() const { return -e * u_n; }  // −e u_n (away from the wall)

  // Gross sliding: the contact point slips in one direction over the whole contact, so the
  // tangential impulse is μ times the normal one, J_n = m (1 + e) u_n (for the linear
  // spring–dashpot ∫ k_n δ dt = J_n exactly because δ vanishes at both ends).  Valid when the
  // slip does not reverse: μ (1 + e) u_n (1 + 1/j) < |s_0|.
  bool gross_sliding() const;
  double sliding_tangential_velocity_after() const;  // u_t − sgn(s0) μ (1 + e) u_n
  double sliding_angular_velocity_after() const;     // ω − sgn(s0) μ (1 + e) u_n / (j R)
};

// The tangential spring–dashpot of METHOD.md §4 while the contact sticks (|F_t| < μ k_n δ
// throughout): the slip s of the contact point obeys
//     ε' = s,   s' = (F_t / m)(1 + 1/j),   F_t = −k_t ε − 2 γ_t m s,
// a damped oscillator ε'' + 2 β ε' + ω_t² ε = 0 with ω_t² = α ω_0² (1 + 1/j), β = γ_t (1 + 1/j)
// (k_t = α k_n, k_n = m ω_0², m_ij = m against a wall; the lever arm is taken as R, an
// O(δ/R) approximation of the arm R − δ/2).  After the contact time T_c the slip is
//     s(T_c) = s0 e^{−β T_c} (cos ω_td T_c − (β/ω_td) sin ω_td T_c),
// the tangential impulse is m (s(T_c) − s0) / (1 + 1/j), and u_t, ω change accordingly.  With
// γ_t = 0, e = 1 and α (1 + 1/j) = 1 the spring is slack again when the contact ends and the ratio
// k_t ε / (k_n δ) = α s0/u_n is constant, so the contact sticks throughout if μ ≥ α |s0| / u_n.
struct StickingImpact {
  ObliqueImpact impact;         // u_n, u_t, ω, R, j, e (μ is not used)
  double omega0 = 1.0;          // ω_0 of the normal contact
  double gamma_n = 0.0;         // γ_n (sets T_c)
  double stiffness_ratio = 1.0;  // α = k_t / k_n
  double gamma_t = 0.0;         // γ_t

  double tangential_frequency() const;  // damped ω_td
  double contact_time() const;          // T_c = π / sqrt(ω_0² − γ_n²)
  double slip_after() const;
  double tangential_velocity_after() const;
  double angular_velocity_after() const;
  // max over the contact of k_t |ε| / (k_n δ): the smallest μ that keeps the contact stuck
  // (sampled on 2000 points of the open interval (0, T_c)).
  double friction_needed() const;
};

}  // namespace ibdem::analytic
