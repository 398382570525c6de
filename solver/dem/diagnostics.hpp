#pragma once
// Conserved quantities of a particle set, for the property tests and the run log.

#include "solver/dem/particles.hpp"

namespace ibdem::dem {

// Σ m_i U_i over the free particles (prescribed bodies are external to the system).
inline Vec2 total_momentum(const Particles& p) {
  Vec2 sum = Vec2::Zero();
  for (int i = 0; i < p.size(); ++i)
    if (!p.prescribed[i]) sum += p.mass[i] * Vec2(p.u[i], p.v[i]);
  return sum;
}

// Σ (m_i (r_i − o) × U_i + I_i ω_i) about the fixed point o.
inline double total_angular_momentum(const Particles& p, const Vec2& o) {
  double sum = 0.0;
  for (int i = 0; i < p.size(); ++i) {
    if (p.prescribed[i]) continue;
    sum += p.mass[i] * cross(Vec2(p.x[i], p.y[i]) - o, Vec2(p.u[i], p.v[i])) + p.inertia[i] * p.omega[i];
  }
  return sum;
}

// Translational plus rotational kinetic energy of the free particles.
inline double kinetic_energy(const Particles& p) {
  double sum = 0.0;
  for (int i = 0; i < p.size(); ++i) {
    if (p.prescribed[i]) continue;
    sum += 0.5 * p.mass[i] * (p.u[i] * p.u[i] + p.v[i] * p.v[i]) + 0.5 * p.inertia[i] * p.omega[i] * p.omega[i];
  }
  return sum;
}

// Spheres: the same sums with vectors of three (the angular momentum about o is a vector).
inline Vec3 total_momentum(const Particles3& p) {
  Vec3 sum = Vec3::Zero();
  for (int i = 0; i < p.size(); ++i)
    if (!p.prescribed[i]) sum += p.mass[i] * p.velocity(i);
  return sum;
}

inline Vec3 total_angular_momentum(const Particles3& p, const Vec3& o) {
  Vec3 sum = Vec3::Zero();
  for (int i = 0; i < p.size(); ++i)
    if (!p.prescribed[i])
      sum += p.mass[i] * (p.position(i) - o).cross(p.velocity(i)) + p.inertia[i] * p.angular_velocity(i);
  return sum;
}

inline double kinetic_energy(const Particles3& p) {
  double sum = 0.0;
  for (int i = 0; i < p.size(); ++i)
    if (!p.prescribed[i])
      sum += 0.5 * p.mass[i] * p.velocity(i).squaredNorm() + 0.5 * p.inertia[i] * p.angular_velocity(i).squaredNorm();
  return sum;
}

}  // namespace ibdem::dem
