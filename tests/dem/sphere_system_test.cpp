// The DEM system for spheres (SphereSystem, the same algorithm as the disks' System with vectors
// of three): a planar motion reproduces the disks' trajectory, head-on restitution along an
// arbitrary direction, conservation of momentum and angular momentum in a frictional collision,
// sliding to rolling on a wall (u -> 5 u_0/7, I = 2 m R^2/5) in a direction off the axes, the six
// walls, the cell list against brute force in a periodic box, and a bit-exact checkpoint restart.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "solver/dem/diagnostics.hpp"
#include "solver/dem/system.hpp"

namespace ibdem::dem {
namespace {

constexpr double kSphereR = 10.0, kSphereM = 20.0;

ContactParameters sphere_contact(double e, double mu, double u0) {
  ContactParameters cp;
  cp.delta_max_over_radius = 0.003;
  cp.restitution = e;
  cp.friction = mu;
  cp.impact_velocity = u0;
  return cp;
}

Box3 open_box(double L) {
  Box3 b = Box3::closed(L, L, L, false, false, false);
  b.wall_left = b.wall_right = b.wall_bottom = b.wall_top = b.wall_back = b.wall_front = false;
  return b;
}

SphereSpec sphere_at(const Vec3& x, const Vec3& u, const Vec3& w = Vec3::Zero()) {
  SphereSpec s;
  s.position = x;
  s.velocity = u;
  s.angular_velocity = w;
  s.radius = kSphereR;
  s.mass = kSphereM;
  return s;
}

// Runs until the pair's first contact has ended (or max_steps).
template <class S>
void run_through_contact(S& s, double dt, int max_steps) {
  for (int k = 0; k < max_steps; ++k) {
    s.step(dt);
    const auto log = s.contact_log();
    if (!log.empty() && !log[0].ongoing) return;
  }
}

TEST(SphereSystem, PlanarObliqueCollisionIsTheDisksTrajectory) {
  // Two bodies of the same mass and inertia, friction, spin about e_z, motion in the plane z = c:
  // the sphere system must follow the disk system to round-off (the cross products of the
  // vector relative velocity round differently from the plane's scalar form: ~1e-11 of the
  // closing speed after a stiff contact of 100 steps).
  const ContactParameters cp = sphere_contact(0.6, 0.3, 1.0);
  System disks(ContactModel(cp), Box{1000.0, 1000.0, false, false, false, false, false, false});
  SphereSystem spheres(ContactModel(cp), open_box(1000.0));
  const double inertia = 0.4 * kSphereM * kSphereR * kSphereR;
  const Vec2 xa(400.0, 500.0), xb(421.0, 507.0), ua(0.8, 0.3), ub(-0.2, -0.1);
  const double wa = 0.05, wb = -0.02;
  for (int i = 0; i < 2; ++i) {
    ParticleSpec d;
    d.position = i == 0 ? xa : xb;
    d.velocity = i == 0 ? ua : ub;
    d.angular_velocity = i == 0 ? wa : wb;
    d.radius = kSphereR;
    d.mass = kSphereM;
    d.inertia = inertia;
    disks.add_particle(d);
    SphereSpec q = sphere_at(Vec3(d.position.x(), d.position.y(), 300.0), Vec3(d.velocity.x(), d.velocity.y(), 0.0),
                             Vec3(0.0, 0.0, d.angular_velocity));
    spheres.add_particle(q);
  }
  const double dt = disks.time_step(100);
  for (int k = 0; k < 2000; ++k) {
    disks.step(dt);
    spheres.step(dt);
  }
  const Particles& d = disks.particles();
  const Particles3& s = spheres.particles();
  const double speed = (ua - ub).norm();
  ASSERT_EQ(disks.contact_log().size(), 1u);
  ASSERT_FALSE(disks.contact_log()[0].ongoing);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(s.u[i], d.u[i], 1e-10 * speed);
    EXPECT_NEAR(s.v[i], d.v[i], 1e-10 * speed);
    EXPECT_NEAR(s.omega_z[i], d.omega[i], 1e-10 * speed / kSphereR);
    EXPECT_EQ(s.w[i], 0.0);
    EXPECT_EQ(s.omega_x[i], 0.0);
    EXPECT_EQ(s.omega_y[i], 0.0);
  }
  // And the change is real: friction moved the spins.
  EXPECT_GT(std::abs(d.omega[0] - wa), 1e-3);
}

TEST(SphereSystem, HeadOnImpactAlongADiagonalReboundsWithTheCalibratedRestitution) {
  const double e = 0.75;
  SphereSystem s(ContactModel(sphere_contact(e, 0.0, 1.0)), open_box(1000.0));
  const Vec3 dir = Vec3(1.0, 2.0, -2.0).normalized();
  const Vec3 x0(500.0, 500.0, 500.0);
  s.add_particle(sphere_at(x0, dir));
  s.add_particle(sphere_at(x0 + (2.0 * kSphereR + 0.0137) * dir, Vec3::Zero()));
  const Vec3 p0 = total_momentum(s.particles());
  const double dt = s.time_step(100);
  run_through_contact(s, dt, 5000);
  const Particles3& p = s.particles();
  const double approach = 1.0, rebound = (p.velocity(1) - p.velocity(0)).dot(dir);
  EXPECT_NEAR(rebound / approach, e, 2e-3);
  EXPECT_LT((total_momentum(p) - p0).norm(), 1e-13);
  // Along the line of centres only: no transverse velocity, no spin.
  EXPECT_LT((p.velocity(0) - p.velocity(0).dot(dir) * dir).norm(), 1e-13);
  EXPECT_LT(p.angular_velocity(0).norm(), 1e-13);
  const auto log = s.contact_log();
  ASSERT_EQ(log.size(), 1u);
  EXPECT_NEAR(log[0].restitution, e, 2e-3);
  EXPECT_NEAR(log[0].max_overlap_over_radius, 0.003, 0.003 * 0.02);
}

TEST(SphereSystem, FrictionalOffCentreCollisionConservesMomentumAndAngularMomentum) {
  SphereSystem s(ContactModel(sphere_contact(0.5, 0.4, 1.0)), open_box(1000.0));
  s.add_particle(sphere_at(Vec3(500.0, 500.0, 500.0), Vec3(1.0, 0.0, 0.0), Vec3(0.01, -0.03, 0.02)));
  s.add_particle(sphere_at(Vec3(520.3, 506.0, 495.0), Vec3(-0.1, 0.05, 0.2), Vec3(0.0, 0.04, 0.0)));
  const Vec3 o(100.0, 200.0, 300.0);
  const Vec3 p0 = total_momentum(s.particles());
  const Vec3 l0 = total_angular_momentum(s.particles(), o);
  const double e0 = kinetic_energy(s.particles());
  const double dt = s.time_step(100);
  bool slid = false;
  for (int k = 0; k < 3000; ++k) {
    s.step(dt);
    for (const auto& c : s.contacts()) slid = slid || c.sliding;
  }
  const Particles3& p = s.particles();
  ASSERT_EQ(s.contact_log().size(), 1u);
  EXPECT_TRUE(slid);
  EXPECT_LT((total_momentum(p) - p0).norm(), 1e-12);
  EXPECT_LT((total_angular_momentum(p, o) - l0).norm(), 1e-12 * l0.norm());
  EXPECT_LT(kinetic_energy(p), e0);  // dissipation, never a gain
  EXPECT_GT((p.angular_velocity(0) - Vec3(0.01, -0.03, 0.02)).norm(), 1e-4);
}

TEST(SphereSystem, SphereSlidingOnAWallRollsAtFiveSeventhsOfItsSpeed) {
  // Rigid sphere, Coulomb friction: the slip u + ω a (arm a) decays at μ g (1 + m a²/I), so the
  // sphere rolls from t_r = u_0/(μ g (1 + m a²/I)) at u = u_0 (m a²/I)/(1 + m a²/I), 5 u_0/7 for
  // a = R (Stronge 2000).  The motion is along a direction in the x-z plane, so that the
  // tangential spring is a genuine vector; γ_t damps the stuck spring's oscillation once rolling.
  const double mu = 0.2, g = 0.01, u0 = 0.1;
  ContactParameters cp = sphere_contact(0.5, mu, std::sqrt(g * 0.003 * kSphereR));
  Box3 box = open_box(1000.0);
  box.wall_bottom = true;
  SphereSystem probe(ContactModel(cp), box);
  probe.add_particle(sphere_at(Vec3(100.0, 100.0, 100.0), Vec3::Zero()));
  const PairCoefficients k = probe.coefficients(0, wall_body(Wall::bottom));
  cp.tangential_damping = 0.5 * std::sqrt(k.k_n / k.m_eff);
  SphereSystem s(ContactModel(cp), box);
  const double static_overlap = kSphereM * g / k.k_n;
  const Vec3 dir = Vec3(3.0, 0.0, 4.0).normalized();
  s.add_particle(sphere_at(Vec3(100.0, kSphereR - static_overlap, 100.0), u0 * dir));
  s.set_external_load(0, Vec3(0.0, -kSphereM * g, 0.0), Vec3::Zero());
  const double a = kSphereR - 0.5 * static_overlap;
  const double ratio = kSphereM * a * a / s.particles().inertia[0];
  const double t_roll = u0 / (mu * g * (1.0 + ratio));
  const double dt = s.time_step(50);
  const Particles3& p = s.particles();
  while (s.time() < 0.5 * t_roll) s.step(dt);
  // Sliding: the centre decelerates at μ g.
  EXPECT_NEAR(p.velocity(0).dot(dir), u0 - mu * g * s.time(), 2e-3 * u0);
  while (s.time() < 3.0 * t_roll) s.step(dt);
  const Vec3 u = p.velocity(0);
  const double u_roll = u0 * ratio / (1.0 + ratio);
  EXPECT_NEAR(u.dot(dir), u_roll, 1e-3 * u_roll);
  EXPECT_LT((u - u.dot(dir) * dir).norm(), 1e-9 * u0);
  // Rolling: ω = (u/a) e_y × dir, and no slip at the contact point.
  const Vec3 axis = Vec3::UnitY().cross(dir);
  EXPECT_NEAR(p.angular_velocity(0).dot(axis), u.dot(dir) / a, 1e-3 * u_roll / a);
  const Vec3 slip = u + p.angular_velocity(0).cross(Vec3(0.0, -a, 0.0));
  EXPECT_LT(slip.norm(), 1e-3 * u_roll);
  EXPECT_EQ(s.contact_log().size(), 1u);
}

TEST(SphereSystem, EveryWallOfTheBoxReflectsASphere) {
  SphereSystem s(ContactModel(sphere_contact(1.0, 0.0, 1.0)), Box3::closed(100.0, 100.0, 100.0, false, false, false));
  const Vec3 c(50.0, 50.0, 50.0);
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {-1.0, 1.0}) {
      Vec3 x = c, u = Vec3::Zero();
      x[axis] += sign * (50.0 - kSphereR - 0.05);
      u[axis] = sign;
      s.add_particle(sphere_at(x, u));
    }
  const double dt = s.time_step(100);
  for (int k = 0; k < 1000; ++k) s.step(dt);
  const auto log = s.contact_log();
  ASSERT_EQ(log.size(), 6u);
  for (const auto& r : log) {
    EXPECT_TRUE(is_wall(r.body_b));
    EXPECT_FALSE(r.ongoing);
    EXPECT_NEAR(r.restitution, 1.0, 1e-4);
  }
  for (int i = 0; i < 6; ++i) {
    const int axis = i / 2;
    const double sign = i % 2 == 0 ? -1.0 : 1.0;
    EXPECT_NEAR(s.particles().velocity(i)[axis], -sign, 1e-4) << "sphere " << i;
  }
  EXPECT_EQ(body_name(wall_body(Wall::back)), "wall_back");
  EXPECT_EQ(body_name(wall_body(Wall::front)), "wall_front");
}

TEST(SphereSystem, CellListFindsThePairsOfBruteForceInAPeriodicBox) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(0.0, 60.0), rad(1.0, 4.0);
  Particles3 p;
  for (int i = 0; i < 300; ++i) {
    SphereSpec s;
    s.position = Vec3(pos(rng), pos(rng), pos(rng) * 0.5);
    s.radius = rad(rng);
    s.mass = 1.0;
    s.prescribed = i % 17 == 0;
    p.add(s);
  }
  for (bool periodic : {true, false}) {
    const Box3 box = Box3::closed(60.0, 60.0, 30.0, periodic, periodic, periodic);
    PairList brute, cells;
    brute_force_pairs(p, box, brute);
    SphereCellList list;
    list.build(p, box);
    list.pairs(p, box, cells);
    EXPECT_GT(brute.size(), 50u);
    EXPECT_EQ(cells, brute) << (periodic ? "periodic" : "walled");
    EXPECT_GT(list.cells_z(), 1);
  }
}

TEST(SphereSystem, CheckpointInsideAContactRestartsBitExactly) {
  const auto make = [] {
    SphereSystem s(ContactModel(sphere_contact(0.7, 0.3, 1.0)), Box3::closed(200.0, 100.0, 100.0, true, false, false));
    s.add_particle(sphere_at(Vec3(190.0, 40.0, 50.0), Vec3(1.0, 0.1, 0.2), Vec3(0.0, 0.1, 0.0)));
    s.add_particle(sphere_at(Vec3(9.5, 45.0, 53.0), Vec3(-0.5, 0.0, 0.0)));
    return s;
  };
  SphereSystem a = make();
  const double dt = a.time_step(100);
  while (a.active_contacts() == 0) a.step(dt);
  for (int k = 0; k < 20; ++k) a.step(dt);
  Archive out;
  a.save(out);
  SphereSystem b = make();
  const std::string bytes = out.finish();
  Reader in(bytes);
  b.load(in);
  for (int k = 0; k < 500; ++k) {
    a.step(dt);
    b.step(dt);
  }
  const Particles3 &pa = a.particles(), &pb = b.particles();
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(pa.position(i), pb.position(i));
    EXPECT_EQ(pa.velocity(i), pb.velocity(i));
    EXPECT_EQ(pa.angular_velocity(i), pb.angular_velocity(i));
    EXPECT_EQ(pa.orientation(i).coeffs(), pb.orientation(i).coeffs());
  }
  EXPECT_EQ(a.contact_log()[0].restitution, b.contact_log()[0].restitution);
  // A disk system's checkpoint is not a sphere system's.
  System disks(ContactModel(sphere_contact(0.7, 0.3, 1.0)), Box::closed(200.0, 100.0, true, false));
  Reader wrong(bytes);
  EXPECT_THROW(disks.load(wrong), ArchiveError);
}

TEST(SphereSystem, OrientationTurnsWithTheAngularVelocity) {
  SphereSystem s(ContactModel(sphere_contact(1.0, 0.0, 1.0)), open_box(1000.0));
  const Vec3 w = Vec3(0.3, -0.2, 0.6);
  s.add_particle(sphere_at(Vec3(500.0, 500.0, 500.0), Vec3::Zero(), w));
  const double dt = 0.01;
  for (int k = 0; k < 1000; ++k) s.step(dt);
  const Eigen::Quaterniond expected(Eigen::AngleAxisd(w.norm() * s.time(), w.normalized()));
  EXPECT_LT(s.particles().orientation(0).angularDistance(expected), 1e-10);
}

}  // namespace
}  // namespace ibdem::dem
