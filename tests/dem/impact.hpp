#pragma once
// Head-on impacts for the calibration and convergence tests: two equal disks (the paper's dry
// set-up, BENCHMARKS.md A: R = 10, M = 20, δ_max/R = 0.003, U_0 = V_1x) or one disk on a wall,
// in a box whose other sides are open.

#include <cmath>
#include <stdexcept>

#include "solver/dem/system.hpp"

namespace ibdem::dem::testing {

struct ImpactResult {
  double restitution = 0.0;      // −(rebound normal speed)/(approach normal speed), from velocities
  double logged_restitution = 0.0;
  double duration = 0.0;         // measured contact duration (zero crossings interpolated)
  double max_overlap = 0.0;      // largest overlap seen at the steps
  double duration_target = 0.0;  // T_c = π/ω_d
  double overlap_target = 0.0;   // (δ_max/R) R_eq
  double omega0 = 0.0;           // ω_0 of the pair
  double dt = 0.0;
  int episodes = 0;
};

// `phase` in [0, 1) shifts the first touch within a step, so that a test can take the worst
// case over where the zero crossing falls.
inline ImpactResult head_on_impact(double restitution, int steps_per_contact, double phase,
                                   bool wall, double u0 = 1.0) {
  constexpr double R = 10.0, M = 20.0, L = 1000.0;
  ContactParameters cp;
  cp.delta_max_over_radius = 0.003;
  cp.restitution = restitution;
  cp.impact_velocity = u0;
  Box box{L, L, false, false, false, wall, false, false};
  System s{ContactModel(cp), box};
  const double tc = s.model().contact_duration(R);
  const double dt = tc / steps_per_contact;
  const double gap = (2.0 + phase) * u0 * dt;  // first touch inside the third step
  ParticleSpec a;
  a.radius = R;
  a.mass = M;
  a.velocity = Vec2(u0, 0.0);
  a.position = wall ? Vec2(L - R - gap, 0.5 * L) : Vec2(0.5 * L, 0.5 * L);
  s.add_particle(a);
  int b = wall_body(Wall::right);
  if (!wall) {
    ParticleSpec q = a;
    q.velocity = Vec2::Zero();
    q.position = a.position + Vec2(2.0 * R + gap, 0.0);
    b = s.add_particle(q);
  }
  const Particles& p = s.particles();
  const double approach = wall ? p.u[0] : p.u[0] - p.u[1];
  const int max_steps = 10 * steps_per_contact;
  for (int k = 0; k < max_steps; ++k) {
    s.step(dt);
    const auto log = s.contact_log();
    if (!log.empty() && !log[0].ongoing) break;
  }
  const auto log = s.contact_log();
  if (log.size() != 1 || log[0].ongoing) throw std::runtime_error("impact did not end");
  ImpactResult r;
  const double rebound = wall ? p.u[0] : p.u[0] - p.u[1];
  r.restitution = -rebound / approach;
  r.logged_restitution = log[0].restitution;
  r.duration = log[0].duration;
  r.max_overlap = log[0].max_overlap;
  r.duration_target = s.contact_duration(0, b);
  r.overlap_target = s.max_overlap_target(0, b);
  r.omega0 = s.model().natural_frequency(s.equivalent_radius(0, b));
  r.dt = dt;
  r.episodes = log[0].count;
  return r;
}

}  // namespace ibdem::dem::testing
