// Tangential contact law (METHOD.md §4, Eqs. 22–28): the Coulomb bound on the elastic normal
// force, sliding and sticking oblique impacts on a wall against their analytical outcomes, the
// reset of the tangential history when a contact ends, and a disk that slides until it rolls.
//
// Disk on the bottom wall: n = −e_y, t = e_z × n = +e_x, the contact point moves at
// U_t = u + ω R (arm R − δ/2), and a tangential impulse J on the disk changes u by J/m and ω by
// (R − δ/2) J/I, so U_t by 3 J/m for a uniform disk (I = m R²/2).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "solver/dem/system.hpp"

namespace ibdem::dem {
namespace {

constexpr double kR = 10.0, kM = 20.0;

struct Oblique {
  double restitution = 1.0;
  double friction = 0.1;
  double alpha = 1.0;  // k_t / k_n
  double u_n = 1.0;    // approach speed
  double u_t = 1.0;    // tangential velocity of the centre
  double omega = 0.0;
  int steps_per_contact = 100;
};

struct ObliqueResult {
  double u = 0.0, v = 0.0, omega = 0.0;
  int contact_steps = 0, sliding_steps = 0;
  int sliding_before_last = 0;  // sliding steps other than the final one of the contact
  double worst_ratio = 0.0;  // max over steps of |F_t| / (μ k_n δ)
  double omega0_dt = 0.0;
  double delta_max_over_radius = 0.0;
};

ObliqueResult oblique_wall_impact(const Oblique& c) {
  ContactParameters cp;
  cp.delta_max_over_radius = 0.003;
  cp.restitution = c.restitution;
  cp.friction = c.friction;
  cp.impact_velocity = c.u_n;
  cp.tangential_stiffness_ratio = c.alpha;
  Box box{1000.0, 1000.0, false, false, false, false, true, false};
  System s(ContactModel(cp), box);
  const double dt = s.model().contact_duration(kR) / c.steps_per_contact;
  ParticleSpec a;
  a.radius = kR;
  a.mass = kM;
  a.position = Vec2(100.0, kR + 2.37 * c.u_n * dt);
  a.velocity = Vec2(c.u_t, -c.u_n);
  a.angular_velocity = c.omega;
  s.add_particle(a);
  ObliqueResult r;
  bool touched = false, previous_sliding = false;
  for (int k = 0; k < 10 * c.steps_per_contact; ++k) {
    s.step(dt);
    for (const ContactSnapshot& x : s.contacts()) {
      ++r.contact_steps;
      r.sliding_before_last += previous_sliding ? 1 : 0;
      previous_sliding = x.sliding;
      r.sliding_steps += x.sliding ? 1 : 0;
      r.worst_ratio = std::max(r.worst_ratio, std::abs(x.tangential_force) / (c.friction * x.elastic_normal));
    }
    if (s.active_contacts() > 0) touched = true;
    else if (touched) break;
  }
  const Particles& p = s.particles();
  r.u = p.u[0];
  r.v = p.v[0];
  r.omega = p.omega[0];
  r.omega0_dt = s.model().natural_frequency(kR) * dt;
  r.delta_max_over_radius = cp.delta_max_over_radius;
  return r;
}

// |F_t| ≤ μ |F_res,n| = μ k_n δ at every step (Eq. 26, elastic part), for disk–wall and
// disk–disk oblique impacts that slide; the only slack is round-off in the truncation.
TEST(Friction, SlipLimitHoldsAtEveryStep) {
  for (double e : {0.3, 1.0}) {
    for (double mu : {0.05, 0.3, 1.0}) {
      Oblique c;
      c.restitution = e;
      c.friction = mu;
      c.u_t = 2.0;
      c.omega = 0.05;
      const ObliqueResult r = oblique_wall_impact(c);
      EXPECT_GT(r.contact_steps, 50);
      EXPECT_GT(r.sliding_steps, 0);
      EXPECT_LE(r.worst_ratio, 1.0 + 1e-12) << "e_n " << e << " mu " << mu;
    }
  }
  // Disk–disk, random oblique impacts with tangential damping, which the bound also covers.
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  int sliding = 0, contact_steps = 0;
  for (int trial = 0; trial < 40; ++trial) {
    ContactParameters cp;
    cp.restitution = 0.2 + 0.8 * uni(rng);
    cp.friction = 0.05 + 0.5 * uni(rng);
    cp.impact_velocity = 1.0;
    cp.tangential_damping = 0.02 * uni(rng);
    Box box{400.0, 400.0, false, false, false, false, false, false};
    System s(ContactModel(cp), box);
    ParticleSpec a, b;
    a.radius = b.radius = kR;
    a.mass = b.mass = kM;
    const double offset = (2.0 * uni(rng) - 1.0) * 15.0;  // impact parameter, R_a + R_b = 20
    b.position = Vec2(200.0, 200.0 + offset);
    a.position = Vec2(200.0 - std::sqrt(20.5 * 20.5 - offset * offset), 200.0);
    a.velocity = Vec2(1.0, 0.0);
    a.angular_velocity = 0.1 * (2.0 * uni(rng) - 1.0);
    s.add_particle(a);
    s.add_particle(b);
    const double dt = s.time_step(100);
    bool touched = false;
    for (int k = 0; k < 2000; ++k) {
      s.step(dt);
      for (const ContactSnapshot& x : s.contacts()) {
        sliding += x.sliding ? 1 : 0;
        ++contact_steps;
        EXPECT_LE(std::abs(x.tangential_force), cp.friction * x.elastic_normal * (1.0 + 1e-12));
      }
      if (s.active_contacts() > 0) touched = true;
      else if (touched) break;
    }
    EXPECT_TRUE(touched);
  }
  // A good part of the sample slid (the bound was active, not merely satisfied).
  EXPECT_GT(sliding, contact_steps / 5);
}

// Sliding throughout (U_t keeps its sign): the friction impulse is μ ∫ k_n δ dt, and for the
// linear spring–dashpot ∫ k_n δ dt = m (1 + e_n) U_n over a contact (the dashpot's impulse
// 2 γ_n m [δ] vanishes), so Δu = −μ (1 + e_n) U_n and Δω = −⟨arm⟩ μ (1 + e_n) U_n m / I
// (the rigid-body result for a sliding impact, e.g. Brach, Mechanical Impact Dynamics, 1991,
// with the impulse ratio μ).  The impulse error is the quadrature error of ∫δ dt, second order:
// bounded by (ω_0 Δt)².  The arm R − δ/2 lies in [R(1 − δ_max/2R), R], so the torque impulse
// over the force impulse, I Δω/(m Δu), must lie there too.
TEST(Friction, SlidingObliqueImpactMatchesCoulombImpulse) {
  for (double e : {0.5, 0.75, 1.0}) {
    for (double alpha : {1.0 / 3.0, 1.0}) {
      SCOPED_TRACE("e_n = " + std::to_string(e) + ", alpha = " + std::to_string(alpha));
      Oblique c;
      c.restitution = e;
      c.friction = 0.1;
      c.alpha = alpha;
      const ObliqueResult r = oblique_wall_impact(c);
      ASSERT_GT(r.contact_steps, 90);
      EXPECT_EQ(r.sliding_steps, r.contact_steps);  // it slides at every step
      const double du_exact = -c.friction * (1.0 + e) * c.u_n;
      const double scale = r.omega0_dt * r.omega0_dt;
      EXPECT_NEAR(r.u - c.u_t, du_exact, std::abs(du_exact) * scale);
      EXPECT_NEAR(r.v / c.u_n, e, 2.0 * scale * e);  // the normal rebound is unaffected
      const double inertia = 0.5 * kM * kR * kR;
      const double mean_arm = (r.omega - c.omega) * inertia / (kM * (r.u - c.u_t));
      EXPECT_LE(mean_arm, kR * (1.0 + 1e-12));
      EXPECT_GE(mean_arm, kR * (1.0 - 0.5 * r.delta_max_over_radius));
      EXPECT_GT(r.u + kR * r.omega, 0.0);  // still sliding forward at the exit
    }
  }
}

// Sticking.  With e_n = 1 and α = k_t/k_n = 1/3 the stuck contact point is a harmonic
// oscillator of frequency sqrt(3 k_t/m) = ω_0 (an effective mass m/3 for a uniform disk), in
// phase with the normal one: ε(t) = (U_t0/ω_0) sin ω_0 t, δ(t) = (U_n/ω_0) sin ω_0 t.  The stick
// condition k_t |ε| ≤ μ k_n δ is then μ ≥ α U_t0/U_n at every instant, and a stuck contact
// leaves after half a period with the contact-point velocity reversed: U_t' = −U_t0,
// J = −(2/3) m U_t0, u' = U_t0/3, ω' = −(4/3) U_t0/R for a disk without initial spin
// (Maw, Barber & Fawcett 1976 describe this tangential rebound of a compliant contact).
// Tolerance: (ω_0 Δt)² for the integrator plus δ_max/R for the arm R − δ/2 that the closed
// form takes as R.  That arm also makes the stuck oscillation slightly slower than the normal
// one (ω_t² ∝ 1 + 2 arm²/R²), so ε is not quite zero when δ returns to zero: in the final step
// of the contact, where δ → 0, k_t |ε| exceeds μ k_n δ for any finite μ and the contact may
// slide there, and only there.
TEST(Friction, StickingWhenFrictionIsLargeAndSlidingWhenSmall) {
  const double threshold = 1.0 / 3.0;  // α U_t0 / U_n
  for (double mu : {0.37, 0.5, 2.0, 100.0}) {
    SCOPED_TRACE("mu = " + std::to_string(mu));
    Oblique c;
    c.restitution = 1.0;
    c.friction = mu;
    c.alpha = 1.0 / 3.0;
    const ObliqueResult r = oblique_wall_impact(c);
    ASSERT_GT(r.contact_steps, 90);
    EXPECT_EQ(r.sliding_before_last, 0);
    EXPECT_LE(r.sliding_steps, 1);
    const double tol = c.u_t * (r.omega0_dt * r.omega0_dt + r.delta_max_over_radius);
    EXPECT_NEAR(r.u, c.u_t / 3.0, tol);
    EXPECT_NEAR(r.omega * kR, -4.0 / 3.0 * c.u_t, 2.0 * tol);
    EXPECT_NEAR(r.u + kR * r.omega, -c.u_t, 2.0 * tol);
    EXPECT_NEAR(r.v, c.u_n, c.u_n * r.omega0_dt * r.omega0_dt);
  }
  for (double mu : {0.1, 0.2, 0.3}) {
    SCOPED_TRACE("mu = " + std::to_string(mu));
    ASSERT_LT(mu, threshold);
    Oblique c;
    c.restitution = 1.0;
    c.friction = mu;
    c.alpha = 1.0 / 3.0;
    const ObliqueResult r = oblique_wall_impact(c);
    EXPECT_GT(r.sliding_steps, r.contact_steps / 2);
  }
}

// A contact that ends forgets its spring: the next contact of the same pair starts with ε = 0.
// The disk leaves the wall, is sent back, and the second contact must be exactly the contact
// of a fresh system started from the same state (which has no history at all).
TEST(Friction, TangentialHistoryResetsWhenContactEnds) {
  ContactParameters cp;
  cp.restitution = 0.5;
  cp.friction = 0.5;
  cp.impact_velocity = 1.0;
  Box box{1000.0, 1000.0, false, false, false, false, true, false};
  System s(ContactModel(cp), box);
  ParticleSpec a;
  a.radius = kR;
  a.mass = kM;
  a.position = Vec2(100.0, kR + 0.013);
  a.velocity = Vec2(0.7, -1.0);
  a.angular_velocity = 0.03;
  s.add_particle(a);
  const double dt = s.time_step(100);
  double last_history = 0.0;
  bool touched = false;
  for (int k = 0; k < 1000; ++k) {
    s.step(dt);
    if (s.active_contacts() > 0) {
      touched = true;
      last_history = s.contacts()[0].history;
    } else if (touched) {
      break;
    }
  }
  ASSERT_TRUE(touched);
  ASSERT_EQ(s.active_contacts(), 0);
  // The first contact ended with a loaded spring: keeping it would change the second contact.
  EXPECT_GT(std::abs(last_history), 1e-6 * kR * cp.delta_max_over_radius);
  for (int k = 0; k < 5; ++k) s.step(dt);  // clear of the wall
  Particles& p = s.particles();
  p.v[0] = -p.v[0];
  s.refresh();

  System fresh(ContactModel(cp), box);
  ParticleSpec b = a;
  b.position = Vec2(p.x[0], p.y[0]);
  b.velocity = Vec2(p.u[0], p.v[0]);
  b.angular_velocity = p.omega[0];
  b.angle = p.theta[0];
  fresh.add_particle(b);
  fresh.set_time(s.time());
  const Particles& q = fresh.particles();
  bool first = true;
  touched = false;
  for (int k = 0; k < 1000; ++k) {
    s.step(dt);
    fresh.step(dt);
    if (s.active_contacts() > 0) {
      touched = true;
      if (first) {
        // ε after the first step of the new contact is at most Δt |U_t|.
        const double ut = std::abs(p.u[0] + kR * p.omega[0]);
        EXPECT_LE(std::abs(s.contacts()[0].history), 1.01 * dt * ut);
        first = false;
      }
    }
    ASSERT_EQ(p.x[0], q.x[0]) << k;
    ASSERT_EQ(p.y[0], q.y[0]) << k;
    ASSERT_EQ(p.u[0], q.u[0]) << k;
    ASSERT_EQ(p.v[0], q.v[0]) << k;
    ASSERT_EQ(p.omega[0], q.omega[0]) << k;
    if (touched && s.active_contacts() == 0) break;
  }
  ASSERT_TRUE(touched);
  const auto log = s.contact_log();
  ASSERT_EQ(log.size(), 1u);
  EXPECT_EQ(log[0].count, 2);
  EXPECT_EQ(fresh.contact_log()[0].count, 1);
}

// A disk thrown along a wall without spin slides under gravity until it rolls: Coulomb
// friction μ m g decelerates it while spinning it up, and rolling (u = −ω R) starts at
// t = u_0/(3 μ g) with u = 2u_0/3 (BENCHMARKS.md A6; e.g. Goldstein-type textbook problem of
// a bowling ball).  After that the stuck spring oscillates about zero load with velocity
// amplitude at most μ g/ω_t (ω_t = sqrt(3 k_t/m)), which bounds the error of u, and the contact
// point velocity.
TEST(Friction, DiskSlidesUntilItRolls) {
  const double g = 1e-3, u0 = 0.1, mu = 0.2;
  ContactParameters cp;
  cp.restitution = 0.3;  // damps the normal settling quickly
  cp.friction = mu;
  cp.impact_velocity = 0.05;
  Box box{1000.0, 1000.0, false, false, false, false, true, false};
  System s(ContactModel(cp), box);
  const PairCoefficients k = s.model().pair(kR, kM);
  ParticleSpec a;
  a.radius = kR;
  a.mass = kM;
  a.position = Vec2(100.0, kR - kM * g / k.k_n);  // at the static overlap
  a.velocity = Vec2(u0, 0.0);
  s.add_particle(a);
  s.set_external_load(0, Vec2(0.0, -kM * g), 0.0);
  const double dt = s.time_step(100);
  const double t_roll = u0 / (3.0 * mu * g);
  const Particles& p = s.particles();
  double t_stick = std::numeric_limits<double>::quiet_NaN();
  bool slid = false;
  const int n = static_cast<int>(1.5 * t_roll / dt);
  for (int i = 0; i < n; ++i) {
    s.step(dt);
    ASSERT_EQ(s.active_contacts(), 1) << "the disk left the wall at step " << i;
    const bool sliding = s.contacts()[0].sliding;
    if (sliding) slid = true;
    if (slid && std::isnan(t_stick) && !sliding) t_stick = s.time();
  }
  EXPECT_TRUE(slid);
  const double w_t = std::sqrt(3.0 * k.k_t / kM);
  const double amplitude = mu * g / w_t;
  EXPECT_NEAR(p.u[0], 2.0 * u0 / 3.0, 2.0 * amplitude);
  EXPECT_NEAR(p.u[0] + kR * p.omega[0], 0.0, 4.0 * amplitude);
  // The slip ends when U_t reaches zero: within the time the slip velocity 3 μ g t needs to
  // cross the spring's velocity amplitude, and a step.
  EXPECT_NEAR(t_stick, t_roll, amplitude / (3.0 * mu * g) + 2.0 * dt);
}

}  // namespace
}  // namespace ibdem::dem
