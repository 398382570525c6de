// Checkpoint of dem::System (save/load through solver/core/archive.hpp): a run stopped half-way,
// saved, loaded into a freshly constructed system of the same configuration and continued ends
// in exactly the state of the run that went straight through — every particle array, the
// active contacts with their tangential histories and the contact log, bit for bit.  The
// moment of saving has a frictional contact with a non-zero tangential history active.
// Loading into another configuration (box, contact parameters, particles) throws.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "solver/core/archive.hpp"
#include "solver/dem/system.hpp"

namespace ibdem::dem {
namespace {

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

ContactParameters parameters() {
  ContactParameters cp;
  cp.delta_max_over_radius = 0.003;
  cp.restitution = 0.7;
  cp.friction = 0.3;
  cp.impact_velocity = 3.0;
  cp.tangential_damping = 0.5;
  return cp;
}

Box box() { return Box{200.0, 200.0, false, false, true, true, true, true}; }

// A small granular scene under gravity g = 5 (weights as external loads): a disk pushed along
// the floor by a horizontal load of half mu m g, which makes it roll on a sticking contact that
// carries a steady tangential force (F/3) and so a steady non-zero history; a disk resting on
// the floor with a smaller one falling on it off-centre; a spinning disk falling onto a fixed
// (prescribed) disk; one thrown at the left wall.
constexpr double R = 10.0, M = 20.0, g = 5.0;

void populate(System& s) {
  const double mu = parameters().friction;
  // Static overlap on the floor: m g / k_n with k_n = m omega_0^2 (contact_model.hpp).
  const double rest = g / std::pow(s.model().natural_frequency(R), 2);
  auto disk = [&](double x, double y, double u, double v, double w, double push = 0.0,
                  bool prescribed = false, double r = R) {
    ParticleSpec p;
    p.radius = r;
    p.mass = M * (r / R) * (r / R);
    p.position = Vec2(x, y);
    p.velocity = Vec2(u, v);
    p.angular_velocity = w;
    p.prescribed = prescribed;
    const int i = s.add_particle(p);
    if (!prescribed) s.set_external_load(i, Vec2(push * mu * p.mass * g, -p.mass * g), 0.0);
  };
  disk(40.0, R - rest, 0.0, 0.0, 0.0, 0.5);
  disk(100.0, R - rest, 0.0, 0.0, 0.0);
  disk(106.0, R + 17.0 + 1.5, 0.0, 0.0, 0.0, 0.0, false, 8.0);
  disk(160.0, 30.0, 0.0, 0.0, 0.0, 0.0, true);
  disk(158.0, 30.0 + 16.0 + 1.0, 0.0, 0.0, 0.3, 0.0, false, 6.0);
  disk(16.0, 60.0, -3.0, 0.0, -0.2);
}

System fresh() { return System(ContactModel(parameters()), box()); }

double dt_of(const System& s) { return s.time_step(25); }

void expect_identical(const System& a, const System& b) {
  const Particles &p = a.particles(), &q = b.particles();
  ASSERT_EQ(p.size(), q.size());
  const std::vector<double> Particles::*arrays[] = {
      &Particles::x,       &Particles::y,          &Particles::u,          &Particles::v,
      &Particles::omega,   &Particles::theta,      &Particles::radius,     &Particles::mass,
      &Particles::inertia, &Particles::fx_ext,     &Particles::fy_ext,     &Particles::torque_ext,
      &Particles::fx_contact, &Particles::fy_contact, &Particles::torque_contact};
  for (auto m : arrays)
    for (int i = 0; i < p.size(); ++i) ASSERT_TRUE(same_bits((p.*m)[i], (q.*m)[i])) << "particle " << i;
  EXPECT_EQ(p.prescribed, q.prescribed);
  EXPECT_TRUE(same_bits(a.time(), b.time()));

  const auto ca = a.contacts(), cb = b.contacts();
  ASSERT_EQ(ca.size(), cb.size());
  for (std::size_t i = 0; i < ca.size(); ++i) {
    EXPECT_EQ(ca[i].body_a, cb[i].body_a);
    EXPECT_EQ(ca[i].body_b, cb[i].body_b);
    EXPECT_EQ(ca[i].sliding, cb[i].sliding);
    for (auto m : {&ContactSnapshot::overlap, &ContactSnapshot::normal_force, &ContactSnapshot::tangential_force,
                   &ContactSnapshot::elastic_normal, &ContactSnapshot::history})
      EXPECT_TRUE(same_bits(ca[i].*m, cb[i].*m)) << "contact " << i;
  }

  const auto la = a.contact_log(), lb = b.contact_log();
  ASSERT_EQ(la.size(), lb.size());
  for (std::size_t i = 0; i < la.size(); ++i) {
    EXPECT_EQ(la[i].body_a, lb[i].body_a);
    EXPECT_EQ(la[i].body_b, lb[i].body_b);
    EXPECT_EQ(la[i].count, lb[i].count);
    EXPECT_EQ(la[i].ongoing, lb[i].ongoing);
    for (auto m : {&ContactRecord::first_time, &ContactRecord::last_time, &ContactRecord::duration,
                   &ContactRecord::max_overlap, &ContactRecord::max_overlap_over_radius,
                   &ContactRecord::normal_velocity_before, &ContactRecord::normal_velocity_after,
                   &ContactRecord::restitution})
      EXPECT_TRUE(same_bits(la[i].*m, lb[i].*m)) << "log entry " << i;
  }
}

// Steps of T_c/25: the falling disks land within the first 1000 steps; at kSteps/2 a disk
// slides on another and the pushed disk rolls on a sticking contact.
constexpr int kSteps = 6000;

struct Straight {
  System s = fresh();
  std::string at_half;  // checkpoint taken at kSteps/2
  Straight() {
    populate(s);
    const double dt = dt_of(s);
    for (int k = 0; k < kSteps; ++k) {
      if (k == kSteps / 2) {
        Archive ar;
        s.save(ar);
        at_half = ar.finish();
      }
      s.step(dt);
    }
  }
};

const Straight& straight() {
  static const Straight run;
  return run;
}

TEST(Checkpoint, StateAtSavingHasFrictionalHistoryAndFinishedEpisodes) {
  // What makes the restart test meaningful: a sticking or sliding contact whose history must
  // survive, and contact-log entries of episodes that already ended.
  System s = fresh();
  Reader in(straight().at_half);
  s.load(in);
  in.expect_end();
  bool sticking = false, sliding = false, disk_disk = false;
  for (const ContactSnapshot& c : s.contacts()) {
    const bool loaded = c.history != 0.0 && c.tangential_force != 0.0;
    sticking = sticking || (loaded && !c.sliding);
    sliding = sliding || (loaded && c.sliding);
    disk_disk = disk_disk || !is_wall(c.body_b);
  }
  EXPECT_TRUE(sticking);
  EXPECT_TRUE(sliding);
  EXPECT_TRUE(disk_disk);
  int ended = 0;
  for (const ContactRecord& r : s.contact_log()) ended += std::isnan(r.restitution) ? 0 : 1;
  EXPECT_GE(ended, 2);
  EXPECT_GE(s.active_contacts(), 2);
}

TEST(Checkpoint, ResumedRunIsBitIdenticalToStraightRun) {
  System s = fresh();  // no particles: they all come from the checkpoint
  Reader in(straight().at_half);
  s.load(in);
  const double dt = dt_of(s);
  for (int k = kSteps / 2; k < kSteps; ++k) s.step(dt);
  expect_identical(straight().s, s);
}

TEST(Checkpoint, LoadsOverTheSameParticlesAddedFromTheCase) {
  System s = fresh();
  populate(s);
  Reader in(straight().at_half);
  s.load(in);
  const double dt = dt_of(s);
  for (int k = kSteps / 2; k < kSteps; ++k) s.step(dt);
  expect_identical(straight().s, s);
}

TEST(Checkpoint, SaveOfLoadedSystemReproducesTheBytes) {
  System s = fresh();
  Reader in(straight().at_half);
  s.load(in);
  Archive again;
  s.save(again);
  EXPECT_EQ(again.finish(), straight().at_half);
}

TEST(Checkpoint, SavedBeforeTheFirstStep) {
  // dirty_ is set: the resumed system computes the initial contact forces itself.
  System a = fresh(), b = fresh();
  populate(a);
  Archive ar;
  a.save(ar);
  const std::string bytes = ar.finish();
  Reader in(bytes);
  b.load(in);
  const double dt = dt_of(a);
  for (int k = 0; k < 2000; ++k) {
    a.step(dt);
    b.step(dt);
  }
  expect_identical(a, b);
}

TEST(Checkpoint, ParticlesAloneDoNotReproduceTheRun) {
  // Control: restarting from the particle arrays without the contact states (histories, onset
  // times, forces, log) gives another trajectory, so the identity above depends on them.
  System from_checkpoint = fresh();
  Reader in(straight().at_half);
  from_checkpoint.load(in);
  const Particles& p = from_checkpoint.particles();
  System s = fresh();
  for (int i = 0; i < p.size(); ++i) {
    ParticleSpec spec;
    spec.position = Vec2(p.x[i], p.y[i]);
    spec.velocity = Vec2(p.u[i], p.v[i]);
    spec.angular_velocity = p.omega[i];
    spec.angle = p.theta[i];
    spec.radius = p.radius[i];
    spec.mass = p.mass[i];
    spec.inertia = p.inertia[i];
    spec.prescribed = p.prescribed[i] != 0;
    s.add_particle(spec);
    s.set_external_load(i, Vec2(p.fx_ext[i], p.fy_ext[i]), p.torque_ext[i]);
  }
  s.set_time(from_checkpoint.time());
  const double dt = dt_of(s);
  for (int k = kSteps / 2; k < kSteps; ++k) s.step(dt);
  const Particles& a = straight().s.particles();
  const Particles& b = s.particles();
  bool differs = false;
  for (int i = 0; i < a.size(); ++i) differs = differs || !same_bits(a.x[i], b.x[i]) || !same_bits(a.omega[i], b.omega[i]);
  EXPECT_TRUE(differs);
}

void expect_load_error(System& s, const std::string& bytes, const std::string& fragment) {
  Reader in(bytes);
  try {
    s.load(in);
    ADD_FAILURE() << "load did not throw; expected \"" << fragment << "\"";
  } catch (const ArchiveError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(Checkpoint, MismatchedConfigurationThrowsAndLeavesSystemUnchanged) {
  const std::string& bytes = straight().at_half;
  {
    Box other = box();
    other.width = 201.0;
    System s(ContactModel(parameters()), other);
    expect_load_error(s, bytes, "box width");
  }
  {
    Box other = box();
    other.wall_top = false;
    System s(ContactModel(parameters()), other);
    expect_load_error(s, bytes, "wall_top");
  }
  {
    ContactParameters cp = parameters();
    cp.friction = 0.31;
    System s(ContactModel(cp), box());
    expect_load_error(s, bytes, keys::friction);
  }
  {
    ContactParameters cp = parameters();
    cp.restitution = std::nextafter(cp.restitution, 1.0);  // one ulp is another model
    System s(ContactModel(cp), box());
    expect_load_error(s, bytes, keys::restitution);
  }
  {
    System s = fresh();
    ParticleSpec p;
    p.radius = 10.0;
    p.mass = 20.0;
    p.position = Vec2(50.0, 50.0);
    s.add_particle(p);
    expect_load_error(s, bytes, "particles in the checkpoint");
    EXPECT_EQ(s.particles().size(), 1);  // unchanged
    EXPECT_EQ(s.particles().x[0], 50.0);
  }
  {
    // Same count, one radius different: a different case.
    System ref = fresh();
    populate(ref);
    System s = fresh();
    const Particles& p = ref.particles();
    for (int i = 0; i < p.size(); ++i) {
      ParticleSpec spec;
      spec.position = Vec2(p.x[i], p.y[i]);
      spec.radius = i == 2 ? p.radius[i] * 1.01 : p.radius[i];
      spec.mass = p.mass[i];
      spec.inertia = p.inertia[i];
      spec.prescribed = p.prescribed[i] != 0;
      s.add_particle(spec);
    }
    expect_load_error(s, bytes, "particle 2 radius");
    EXPECT_EQ(s.time(), 0.0);
  }
}

TEST(Checkpoint, LatticeSectionIsNotASystem) {
  Archive ar;
  ar.section("lbm.Lattice", 1);
  const std::string bytes = ar.finish();
  System s = fresh();
  expect_load_error(s, bytes, "expected section \"dem.System\"");
}

}  // namespace
}  // namespace ibdem::dem
