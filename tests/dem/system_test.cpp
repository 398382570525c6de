// System bookkeeping and bodies of prescribed motion: the contact log (times, durations,
// episodes, restitution), overlap queries, and a fixed disk acting as an infinite mass.

#include <gtest/gtest.h>

#include <cmath>

#include "impact.hpp"
#include "solver/dem/diagnostics.hpp"
#include "solver/dem/system.hpp"

namespace ibdem::dem {
namespace {

ContactParameters params(double e) {
  ContactParameters cp;
  cp.restitution = e;
  cp.impact_velocity = 1.0;
  return cp;
}

// A disk on a fixed (prescribed) disk of the same radius sees m_ij = m_i and R_eq = R: the
// same oscillator as a wall, so the same e_n and T_c; the fixed disk does not move.
TEST(System, PrescribedBodyActsAsInfiniteMass) {
  const double e = 0.5, R = 10.0, M = 20.0;
  Box box{1000.0, 1000.0, false, false, false, false, false, false};
  System s(ContactModel(params(e)), box);
  const double dt = s.model().contact_duration(R) / 100.0;
  ParticleSpec a;
  a.radius = R;
  a.mass = M;
  a.position = Vec2(500.0, 500.0);
  a.velocity = Vec2(1.0, 0.0);
  ParticleSpec fixed = a;
  fixed.position = Vec2(520.0 + 2.5 * dt, 500.0);
  fixed.velocity = Vec2::Zero();
  fixed.prescribed = true;
  s.add_particle(a);
  s.add_particle(fixed);
  EXPECT_DOUBLE_EQ(s.effective_mass(0, 1), M);
  EXPECT_DOUBLE_EQ(s.equivalent_radius(0, 1), R);
  for (int k = 0; k < 300; ++k) s.step(dt);
  const Particles& p = s.particles();
  EXPECT_EQ(p.x[1], 520.0 + 2.5 * dt);
  EXPECT_EQ(p.u[1], 0.0);
  const double scale = std::pow(s.model().natural_frequency(R) * dt, 2);
  EXPECT_NEAR(-p.u[0] / e, 1.0, 2.0 * scale);  // same bound as the wall impacts
  const auto log = s.contact_log();
  ASSERT_EQ(log.size(), 1u);
  EXPECT_NEAR(log[0].duration / s.contact_duration(0, 1), 1.0, scale);
  // Prescribed bodies are outside the system: its momentum is the free disk's alone.
  EXPECT_NEAR(total_momentum(p).x(), M * p.u[0], 1e-15);
}

TEST(System, ContactLogRecordsEpisodeTimesAndRestitution) {
  const double e = 0.75;
  const testing::ImpactResult r = testing::head_on_impact(e, 100, 0.3, true);
  EXPECT_EQ(r.episodes, 1);
  EXPECT_NEAR(r.logged_restitution, r.restitution, 1e-12);

  Box box{100.0, 100.0, false, false, false, false, true, false};
  System s(ContactModel(params(e)), box);
  ParticleSpec a;
  a.radius = 10.0;
  a.mass = 20.0;
  a.position = Vec2(50.0, 10.05);
  a.velocity = Vec2(0.0, -1.0);
  s.add_particle(a);
  const double dt = s.time_step(100);
  const double t_touch = 0.05;  // gap / speed, no force before the touch
  bool ongoing_seen = false;
  for (int k = 0; k < 400; ++k) {
    s.step(dt);
    if (s.active_contacts() == 1) {
      const auto log = s.contact_log();
      ASSERT_EQ(log.size(), 1u);
      EXPECT_TRUE(log[0].ongoing);
      EXPECT_EQ(log[0].body_b, wall_body(Wall::bottom));
      EXPECT_EQ(body_name(log[0].body_b), "wall_bottom");
      EXPECT_NEAR(log[0].last_time, s.time(), 1e-12);
      EXPECT_NEAR(s.overlap(0, wall_body(Wall::bottom)), s.overlaps()[0].overlap, 1e-15);
      EXPECT_NEAR(s.overlap(wall_body(Wall::bottom), 0), s.overlaps()[0].overlap, 1e-15);
      ongoing_seen = true;
    }
  }
  ASSERT_TRUE(ongoing_seen);
  const auto log = s.contact_log();
  ASSERT_EQ(log.size(), 1u);
  const ContactRecord& c = log[0];
  EXPECT_FALSE(c.ongoing);
  EXPECT_EQ(c.count, 1);
  // Onset within a step of the free-flight prediction (the linear crossing is exact there).
  EXPECT_NEAR(c.first_time, t_touch, 1e-12);
  EXPECT_NEAR(c.last_time - c.first_time, c.duration, 1e-12);
  EXPECT_NEAR(c.normal_velocity_before, 1.0, 1e-12);
  EXPECT_NEAR(c.restitution, -c.normal_velocity_after / c.normal_velocity_before, 1e-15);
  EXPECT_NEAR(c.max_overlap_over_radius * 10.0, c.max_overlap, 1e-15);
  EXPECT_EQ(s.overlap(0, wall_body(Wall::bottom)), 0.0);
}

TEST(System, RejectsBadInput) {
  Box bad{10.0, 10.0, true, false, true, true, true, true};  // wall on a periodic axis
  EXPECT_THROW(System(ContactModel(params(1.0)), bad), std::invalid_argument);
  Box box{10.0, 10.0, false, false, true, true, true, true};
  System s(ContactModel(params(1.0)), box);
  ParticleSpec a;
  a.radius = 0.0;
  a.mass = 1.0;
  EXPECT_THROW(s.add_particle(a), std::invalid_argument);
  a.radius = 1.0;
  a.mass = -1.0;
  EXPECT_THROW(s.add_particle(a), std::invalid_argument);
  a.mass = 1.0;
  a.position = Vec2(5.0, 5.0);
  s.add_particle(a);
  EXPECT_THROW(s.step(0.0), std::invalid_argument);
  EXPECT_THROW(s.overlap(wall_body(Wall::left), wall_body(Wall::top)), std::invalid_argument);
}

}  // namespace
}  // namespace ibdem::dem
