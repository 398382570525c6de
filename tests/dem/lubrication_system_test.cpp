// The lubrication correction inside the DEM (METHOD.md §7, solver/dem/system.hpp): a body
// approaching a wall, or a pair approaching each other, with no other load loses speed as the
// film's resistance says, m du = (R(h) - R(h_c)) dh between h_c and h_min, integrated in closed
// form (spheres: R = 6 pi mu a*^2 / h; disks: 3 sqrt(2) pi mu (a*/h)^(3/2)); the correction only
// dissipates and conserves momentum; beyond h_c it changes nothing, bit for bit; and the step it
// asks for keeps the explicit damping monotone.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "solver/dem/system.hpp"

namespace ibdem::dem {
namespace {

constexpr double kLubA = 10.0, kLubMass = 20.0, kLubMu = 0.1;

LubricationParameters film_parameters() {
  LubricationParameters p;
  p.enabled = true;
  p.cutoff = 1.0;
  p.minimum = 0.01;
  p.viscosity = kLubMu;
  return p;
}

ContactModel lubrication_contact(double e = 1.0, double mu = 0.0) {
  ContactParameters cp;
  cp.delta_max_over_radius = 0.003;
  cp.restitution = e;
  cp.friction = mu;
  cp.impact_velocity = 5.0;
  return ContactModel(cp);
}

// int_h^{h_c} (R(s) - R(h_c)) ds for the leading-order resistance of the dimension, per mu.
double film_integral(int dimension, double a_star, double h, double h_c) {
  if (dimension == 3) return 6.0 * std::numbers::pi * a_star * a_star * (std::log(h_c / h) - (h_c - h) / h_c);
  const double c = 3.0 * std::numbers::sqrt2 * std::numbers::pi * std::pow(a_star, 1.5);
  return c * (2.0 * (1.0 / std::sqrt(h) - 1.0 / std::sqrt(h_c)) - (h_c - h) / std::pow(h_c, 1.5));
}

// Closing speed at gap h of a pair (reduced radius a*, reduced mass m*) that closed at u0 at h_c.
double film_speed(int dimension, double a_star, double m_star, double u0, double h) {
  return u0 - kLubMu * film_integral(dimension, a_star, h, 1.0) / m_star;
}

SphereSpec lub_sphere(const Vec3& x, const Vec3& u) {
  SphereSpec s;
  s.position = x;
  s.velocity = u;
  s.radius = kLubA;
  s.mass = kLubMass;
  return s;
}

struct FilmError {
  double max_relative = 0.0;
  double lowest_gap = 1e300;
};

// Steps the system while the gap (gap_of) shrinks, comparing the closing speed (speed_of) with the
// film's; from gap 1.5 the motion is free until h_c = 1, where the closing speed is still u0.
template <class S, class G, class U>
FilmError follow_film(S& s, int dimension, double a_star, double m_star, double u0, G gap_of, U speed_of) {
  FilmError e;
  const double dt = 0.05 * s.lubrication_time_step();
  for (int k = 0; k < 400000 && speed_of(s) > 0.05 * u0; ++k) {
    s.step(dt);
    const double h = gap_of(s);
    if (h > 1.0) {
      EXPECT_DOUBLE_EQ(speed_of(s), u0) << "the correction acts beyond h_c at gap " << h;
      continue;
    }
    const double expected = film_speed(dimension, a_star, m_star, u0, h);
    e.max_relative = std::max(e.max_relative, std::abs(speed_of(s) - expected) / u0);
    e.lowest_gap = std::min(e.lowest_gap, h);
  }
  EXPECT_EQ(s.active_contacts(), 0) << "the film should stop the body before it touches";
  return e;
}

TEST(DemLubrication, SphereApproachingAWallSlowsAsTheFilmSays) {
  SphereSystem s(lubrication_contact(), Box3::closed(100.0, 100.0, 100.0, false, false, false));
  s.set_lubrication(film_parameters());
  const double u0 = 5.0;  // stops near h = 0.29 (ln(1/h) - (1 - h) = u0 m / (6 pi mu a^2))
  s.add_particle(lub_sphere(Vec3(50.0, kLubA + 1.5, 50.0), Vec3(0.0, -u0, 0.0)));
  const FilmError e = follow_film(
      s, 3, kLubA, kLubMass, u0, [](const SphereSystem& q) { return q.particles().y[0] - kLubA; },
      [](const SphereSystem& q) { return -q.particles().v[0]; });
  EXPECT_LT(e.max_relative, 1e-4);
  EXPECT_LT(e.lowest_gap, 0.35);
  EXPECT_GT(e.lowest_gap, 0.25);
}

TEST(DemLubrication, TwoSpheresCloseWithTheReducedRadiusAndMass) {
  SphereSystem s(lubrication_contact(), Box3::closed(200.0, 200.0, 200.0, false, false, false));
  s.set_lubrication(film_parameters());
  const double u0 = 2.5;  // relative; a* = a/2, m* = m/2
  const Vec3 n = Vec3(1.0, 2.0, 2.0) / 3.0;
  const Vec3 c(100.0, 100.0, 100.0);
  s.add_particle(lub_sphere(c - (kLubA + 0.75) * n, 0.5 * u0 * n));
  s.add_particle(lub_sphere(c + (kLubA + 0.75) * n, -0.5 * u0 * n));
  const auto gap = [](const SphereSystem& q) {
    return (q.particles().position(1) - q.particles().position(0)).norm() - 2.0 * kLubA;
  };
  const auto speed = [n](const SphereSystem& q) {
    return (q.particles().velocity(0) - q.particles().velocity(1)).dot(n);
  };
  const FilmError e = follow_film(s, 3, 0.5 * kLubA, 0.5 * kLubMass, u0, gap, speed);
  EXPECT_LT(e.max_relative, 1e-4);
  EXPECT_LT(e.lowest_gap, 0.5);
  const Vec3 momentum = kLubMass * (s.particles().velocity(0) + s.particles().velocity(1));
  EXPECT_LT(momentum.norm(), 1e-12 * kLubMass * u0);
}

TEST(DemLubrication, DiskApproachingAWallFollowsTheCylinderResistance) {
  System s(lubrication_contact(), Box::closed(100.0, 100.0, false, false));
  s.set_lubrication(film_parameters());
  const double u0 = 3.0;
  ParticleSpec d;
  d.position = Vec2(50.0, kLubA + 1.5);
  d.velocity = Vec2(0.0, -u0);
  d.radius = kLubA;
  d.mass = kLubMass;
  s.add_particle(d);
  const FilmError e = follow_film(
      s, 2, kLubA, kLubMass, u0, [](const System& q) { return q.particles().y[0] - kLubA; },
      [](const System& q) { return -q.particles().v[0]; });
  EXPECT_LT(e.max_relative, 1e-4);
  EXPECT_LT(e.lowest_gap, 0.4);
}

double system_kinetic_energy(const SphereSystem& s) {
  const auto& p = s.particles();
  double e = 0.0;
  for (int i = 0; i < p.size(); ++i)
    e += 0.5 * p.mass[i] * p.velocity(i).squaredNorm() + 0.5 * p.inertia[i] * p.angular_velocity(i).squaredNorm();
  return e;
}

TEST(DemLubrication, OnlyDissipatesAndConservesMomentum) {
  // An off-centre frictional impact fast enough to touch: outside the contact the kinetic energy
  // never grows; the rebound is slower than without the film; momentum is conserved throughout.
  const auto run = [](bool lubricated) {
    SphereSystem s(lubrication_contact(1.0, 0.3), Box3::closed(200.0, 200.0, 200.0, false, false, false));
    if (lubricated) s.set_lubrication(film_parameters());
    s.add_particle(lub_sphere(Vec3(80.0, 100.0, 100.0), Vec3(30.0, 2.0, 0.0)));
    s.add_particle(lub_sphere(Vec3(101.5, 104.0, 101.0), Vec3(-30.0, 0.0, 1.0)));
    const Vec3 p0 = kLubMass * (s.particles().velocity(0) + s.particles().velocity(1));
    const double dt = 0.5 * std::min(s.time_step(100), s.lubrication_time_step());
    double e_prev = system_kinetic_energy(s);
    for (int k = 0; k < 20000; ++k) {
      s.step(dt);
      const double e = system_kinetic_energy(s);
      if (s.active_contacts() == 0) EXPECT_LE(e, e_prev * (1.0 + 1e-12)) << "step " << k;
      const Vec3 p = kLubMass * (s.particles().velocity(0) + s.particles().velocity(1));
      EXPECT_LT((p - p0).norm(), 1e-11 * p0.norm());
      e_prev = s.active_contacts() == 0 ? e : e_prev;
    }
    EXPECT_FALSE(s.contact_log().empty()) << "the pair must touch";
    return system_kinetic_energy(s);
  };
  const double dry = run(false), wet = run(true);
  EXPECT_LT(wet, 0.98 * dry);
}

TEST(DemLubrication, BeyondTheCutOffNothingChanges) {
  // Two spheres passing each other at a closest gap of 1.5 > h_c: bit for bit the dry run.
  SphereSystem dry(lubrication_contact(), Box3::closed(200.0, 200.0, 200.0, false, false, false));
  SphereSystem wet = dry;
  wet.set_lubrication(film_parameters());
  for (SphereSystem* s : {&dry, &wet}) {
    s->add_particle(lub_sphere(Vec3(60.0, 100.0, 100.0), Vec3(1.0, 0.0, 0.0)));
    s->add_particle(lub_sphere(Vec3(140.0, 100.0 + 2.0 * kLubA + 1.5, 100.0), Vec3(-1.0, 0.0, 0.0)));
  }
  for (int k = 0; k < 1000; ++k) {
    dry.step(0.1);
    wet.step(0.1);
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(dry.particles().position(i), wet.particles().position(i));
    EXPECT_EQ(dry.particles().velocity(i), wet.particles().velocity(i));
  }
}

TEST(DemLubrication, SubstepsResolveTheFilmAndBadParametersAreRefused) {
  SphereSystem s(lubrication_contact(), Box3::closed(100.0, 100.0, 100.0, false, false, false));
  s.add_particle(lub_sphere(Vec3(50.0, 50.0, 50.0), Vec3::Zero()));
  EXPECT_TRUE(std::isinf(s.lubrication_time_step()));
  EXPECT_EQ(s.lubrication_reach(), 0.0);
  const int dry_substeps = s.substeps(1.0, 25);
  s.set_lubrication(film_parameters());
  const double r = 6.0 * std::numbers::pi * kLubMu * kLubA * kLubA * (1.0 / 0.01 - 1.0);
  EXPECT_DOUBLE_EQ(s.lubrication_time_step(), 0.5 * kLubMass / r);
  EXPECT_EQ(s.substeps(1.0, 25), std::max(dry_substeps, static_cast<int>(std::ceil(2.0 * r / kLubMass))));
  EXPECT_EQ(s.lubrication_reach(), 1.0);
  LubricationParameters bad = film_parameters();
  bad.minimum = 2.0;
  EXPECT_THROW(s.set_lubrication(bad), std::invalid_argument);
  bad = film_parameters();
  bad.viscosity = 0.0;
  EXPECT_THROW(s.set_lubrication(bad), std::invalid_argument);
}

}  // namespace
}  // namespace ibdem::dem
