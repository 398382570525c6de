#pragma once
// The dimension of the DEM as a type: what the system, its integrator and its contact search need
// to know about disks in a plane (Disks) or spheres in space (Spheres), so that the algorithm of
// system.cpp and neighbor_search.cpp is written once for both (STYLE.md, as the lattice's
// velocity sets are types).
//
// A particle quantity is reached through its component arrays: position(p) gives {&p.x, &p.y}
// for disks and {&p.x, &p.y, &p.z} for spheres, spin(p) {&p.omega} or the three components of ω.
// The integrator updates each component array with the same scalar arithmetic, so the plane's
// trajectories are those of the 2D-only code, bit for bit.  Spin is a double in the plane (about
// e_z) and a Vec3 in space; so is the tangential history of a contact (contact_kernel.hpp).

#include <array>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <vector>

#include "solver/dem/contact_kernel.hpp"
#include "solver/dem/particles.hpp"

namespace ibdem::dem {

// Zero of a double or of a fixed-size vector (whose default constructor leaves it uninitialised).
template <class T>
T zero_value() {
  if constexpr (std::is_same_v<T, double>) return 0.0;
  else return T::Zero();
}

// The types of a dimension: its vector, its spin (also the type of a contact's tangential
// values), contact frame, particles, box and the description of one body.
template <class V, class S, class F, class P, class B, class Sp>
struct BodyTypes {
  static constexpr int dim = V::RowsAtCompileTime;
  static constexpr int spin_dim = std::is_same_v<S, double> ? 1 : 3;
  static constexpr int walls = 2 * dim;
  using Vec = V;
  using Spin = S;
  using Tangent = S;
  using Frame = F;
  using Particles = P;
  using Box = B;
  using Spec = Sp;
};

struct Disks : BodyTypes<Vec2, double, ContactFrame, dem::Particles, dem::Box, ParticleSpec> {
  static constexpr const char* section = "dem.System";

  template <class P> static auto position(P& p) { return std::array{&p.x, &p.y}; }
  template <class P> static auto velocity(P& p) { return std::array{&p.u, &p.v}; }
  template <class P> static auto spin(P& p) { return std::array{&p.omega}; }
  template <class P> static auto force_ext(P& p) { return std::array{&p.fx_ext, &p.fy_ext}; }
  template <class P> static auto torque_ext(P& p) { return std::array{&p.torque_ext}; }
  template <class P> static auto force_contact(P& p) { return std::array{&p.fx_contact, &p.fy_contact}; }
  template <class P> static auto torque_contact(P& p) { return std::array{&p.torque_contact}; }

  static constexpr std::array<Wall, 4> wall_list{Wall::left, Wall::right, Wall::bottom, Wall::top};
  static bool periodic(const Box& b, int k) { return k == 0 ? b.periodic_x : b.periodic_y; }
  static double length(const Box& b, int k) { return k == 0 ? b.width : b.height; }
  static Vec separation(const Box& b, const Vec& a, const Vec& c) { return b.separation(a.x(), a.y(), c.x(), c.y()); }

  static Frame pair_frame(const Vec& d, double r_i, double r_j) { return disk_disk_frame(d, r_i, r_j); }
  static Frame wall_frame(const Vec& n, double gap, double r_i) { return disk_wall_frame(n, gap, r_i); }
  // The tangential force as a vector: along t in the plane.
  static Vec tangential_vector(const Frame& f, double f_t) { return f_t * f.t; }
  // The history of the last step in the new frame (a scalar along t turns with the pair).
  static Tangent turn_history(const Tangent& h, const Frame&) { return h; }
  static Tangent in_plane(const Tangent& t, const Frame&) { return t; }
  // The orientation advanced by the angular velocity over dt.
  static void turn(Particles& p, int i, double dt) { p.theta[i] += dt * p.omega[i]; }
};

struct Spheres : BodyTypes<Vec3, Vec3, ContactFrame3, Particles3, Box3, SphereSpec> {
  static constexpr const char* section = "dem.SphereSystem";

  template <class P> static auto position(P& p) { return std::array{&p.x, &p.y, &p.z}; }
  template <class P> static auto velocity(P& p) { return std::array{&p.u, &p.v, &p.w}; }
  template <class P> static auto spin(P& p) { return std::array{&p.omega_x, &p.omega_y, &p.omega_z}; }
  template <class P> static auto force_ext(P& p) { return std::array{&p.fx_ext, &p.fy_ext, &p.fz_ext}; }
  template <class P> static auto torque_ext(P& p) { return std::array{&p.tx_ext, &p.ty_ext, &p.tz_ext}; }
  template <class P> static auto force_contact(P& p) { return std::array{&p.fx_contact, &p.fy_contact, &p.fz_contact}; }
  template <class P> static auto torque_contact(P& p) { return std::array{&p.tx_contact, &p.ty_contact, &p.tz_contact}; }

  static constexpr std::array<Wall, 6> wall_list{Wall::left, Wall::right, Wall::bottom, Wall::top, Wall::back, Wall::front};
  static bool periodic(const Box& b, int k) { return k == 0 ? b.periodic_x : k == 1 ? b.periodic_y : b.periodic_z; }
  static double length(const Box& b, int k) { return k == 0 ? b.width : k == 1 ? b.height : b.depth; }
  static Vec separation(const Box& b, const Vec& a, const Vec& c) { return b.separation(a, c); }

  static Frame pair_frame(const Vec& d, double r_i, double r_j) { return sphere_sphere_frame(d, r_i, r_j); }
  static Frame wall_frame(const Vec& n, double gap, double r_i) { return sphere_wall_frame(n, gap, r_i); }
  static Vec tangential_vector(const Frame&, const Vec3& f_t) { return f_t; }
  // The spring of the last step rotated into the new tangent plane (contact_kernel.hpp).
  static Tangent turn_history(const Tangent& h, const Frame& f) { return history_in_plane(h, f.n); }
  static Tangent in_plane(const Tangent& t, const Frame& f) { return t - t.dot(f.n) * f.n; }
  // q ← exp(ω dt / 2) q: the rotation by |ω| dt about ω, exact for a constant ω over the step.
  static void turn(Particles& p, int i, double dt) {
    const Vec3 w = p.angular_velocity(i);
    const double angle = w.norm() * dt;
    if (!(angle > 0.0)) return;
    const Eigen::Quaterniond q = (Eigen::Quaterniond(Eigen::AngleAxisd(angle, w.normalized())) * p.orientation(i)).normalized();
    p.q_w[i] = q.w(), p.q_x[i] = q.x(), p.q_y[i] = q.y(), p.q_z[i] = q.z();
  }
};

// Unit normal from a body into the wall, in the dimension's vector (contact_kernel.hpp).
template <class D>
typename D::Vec wall_normal(Wall w) {
  typename D::Vec n = D::Vec::Zero();
  const int axis = static_cast<int>(w) / 2;
  n[axis] = static_cast<int>(w) % 2 == 0 ? -1.0 : 1.0;
  return n;
}

// Distance from a centre to the wall's plane (negative beyond it).
template <class D>
double wall_gap(const typename D::Box& box, Wall w, const typename D::Vec& x) {
  const int axis = static_cast<int>(w) / 2;
  return static_cast<int>(w) % 2 == 0 ? x[axis] : D::length(box, axis) - x[axis];
}

// The value of component arrays at index i: a double for one component, else a vector.
template <class V, class A>
V value_at(const A& arrays, int i) {
  const auto get = [&](std::size_t k) -> double {
    if constexpr (std::is_pointer_v<typename A::value_type>) return (*arrays[k])[i];
    else return arrays[k][i];
  };
  if constexpr (std::is_same_v<V, double>) {
    return get(0);
  } else {
    V v;
    for (std::size_t k = 0; k < arrays.size(); ++k) v[k] = get(k);
    return v;
  }
}

// arrays[·][i] += value, component by component.
template <class A, class V>
void add_at(A& arrays, int i, const V& value) {
  const auto ref = [&](std::size_t k) -> double& {
    if constexpr (std::is_pointer_v<typename A::value_type>) return (*arrays[k])[i];
    else return arrays[k][i];
  };
  if constexpr (std::is_same_v<V, double>) {
    ref(0) += value;
  } else {
    for (std::size_t k = 0; k < arrays.size(); ++k) ref(k) += value[k];
  }
}

}  // namespace ibdem::dem
