#pragma once
// Particles as a structure of arrays (STYLE.md), the box that holds them, and the ids by which
// contacts name their bodies.  Units are whatever the caller uses, consistently (the coupled
// solver passes lattice units; the dry cases their own units).

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "solver/core/vec2.hpp"
#include "solver/core/vec3.hpp"

namespace ibdem::dem {

// Body ids: particles are 0, 1, …; the walls of the box are negative: four in the plane, and in
// 3D also back (z = 0) and front (z = D).
enum class Wall : int { left = 0, right = 1, bottom = 2, top = 3, back = 4, front = 5 };
inline constexpr int wall_body(Wall w) { return -1 - static_cast<int>(w); }
inline constexpr bool is_wall(int body) { return body < 0; }
inline constexpr Wall wall_of(int body) { return static_cast<Wall>(-1 - body); }
// "wall_left", "wall_right", "wall_bottom", "wall_top", "wall_back", "wall_front" as in
// summary.json, else the index.
std::string body_name(int body);

// The rectangle [0, W] × [0, H].  A periodic axis has no walls; contacts across its seam use
// the minimum image, and positions are wrapped back into [0, L) after each step.
struct Box {
  double width = 0.0;
  double height = 0.0;
  bool periodic_x = false;
  bool periodic_y = false;
  bool wall_left = true;
  bool wall_right = true;
  bool wall_bottom = true;
  bool wall_top = true;

  // A box with walls on every side of an axis that does not wrap.
  static Box closed(double width, double height, bool periodic_x, bool periodic_y) {
    Box b;
    b.width = width;
    b.height = height;
    b.periodic_x = periodic_x;
    b.periodic_y = periodic_y;
    b.wall_left = b.wall_right = !periodic_x;
    b.wall_bottom = b.wall_top = !periodic_y;
    return b;
  }

  bool has_wall(Wall w) const {
    switch (w) {
      case Wall::left: return wall_left;
      case Wall::right: return wall_right;
      case Wall::bottom: return wall_bottom;
      case Wall::top: return wall_top;
      default: return false;  // a plane has no back or front
    }
  }
  // Throws std::invalid_argument for a non-positive size or a wall on a periodic axis.
  void validate() const {
    if (!(width > 0.0) || !(height > 0.0)) throw std::invalid_argument("box size must be > 0");
    if (periodic_x && (wall_left || wall_right))
      throw std::invalid_argument("a periodic x axis cannot have left/right walls");
    if (periodic_y && (wall_bottom || wall_top))
      throw std::invalid_argument("a periodic y axis cannot have bottom/top walls");
  }
  // r_j − r_i with the minimum image on periodic axes.
  Vec2 separation(double xi, double yi, double xj, double yj) const {
    double dx = xj - xi;
    double dy = yj - yi;
    if (periodic_x) dx -= width * std::nearbyint(dx / width);
    if (periodic_y) dy -= height * std::nearbyint(dy / height);
    return Vec2(dx, dy);
  }
};

// One disk as the caller describes it; mass and inertia are per unit depth (METHOD.md §3:
// m = ρ_p π R², I = m R²/2 — pass inertia < 0 to get the uniform-disk value).
struct ParticleSpec {
  Vec2 position = Vec2::Zero();
  Vec2 velocity = Vec2::Zero();
  double angular_velocity = 0.0;
  double angle = 0.0;
  double radius = 0.0;
  double mass = 0.0;
  double inertia = -1.0;
  // A prescribed-motion body keeps the velocity the caller gives it (a fixed body has zero);
  // contacts act on its partners as if it had infinite mass and never change its motion.
  bool prescribed = false;
};

struct Particles {
  std::vector<double> x, y;            // centre
  std::vector<double> u, v;            // velocity
  std::vector<double> omega, theta;    // angular velocity, angle (counter-clockwise)
  std::vector<double> radius, mass, inertia;
  // External load held fixed over a step: gravity (buoyant weight) and, in the coupled
  // solver, the hydrodynamic force and torque.
  std::vector<double> fx_ext, fy_ext, torque_ext;
  // Contact force and torque at the current time (the sum over contacts, Eq. 28).
  std::vector<double> fx_contact, fy_contact, torque_contact;
  std::vector<std::uint8_t> prescribed;

  int size() const { return static_cast<int>(x.size()); }

  int add(const ParticleSpec& s) {
    if (!(s.radius > 0.0)) throw std::invalid_argument("particle radius must be > 0");
    if (!(s.mass > 0.0)) throw std::invalid_argument("particle mass must be > 0");
    x.push_back(s.position.x());
    y.push_back(s.position.y());
    u.push_back(s.velocity.x());
    v.push_back(s.velocity.y());
    omega.push_back(s.angular_velocity);
    theta.push_back(s.angle);
    radius.push_back(s.radius);
    mass.push_back(s.mass);
    inertia.push_back(s.inertia > 0.0 ? s.inertia : 0.5 * s.mass * s.radius * s.radius);
    fx_ext.push_back(0.0);
    fy_ext.push_back(0.0);
    torque_ext.push_back(0.0);
    fx_contact.push_back(0.0);
    fy_contact.push_back(0.0);
    torque_contact.push_back(0.0);
    prescribed.push_back(s.prescribed ? 1 : 0);
    return size() - 1;
  }

  // Mass as the contacts see it: infinite for a prescribed-motion body.
  double contact_mass(int i) const {
    return prescribed[i] ? std::numeric_limits<double>::infinity() : mass[i];
  }
};

// ---------------------------------------------------------------------------------------------
// Spheres (METHOD.md §7): the same with vectors of three, m = ρ_p 4πR³/3, I = 2 m R²/5.

// The box [0, W] × [0, H] × [0, D]; as Box, with the back and front walls along z.
struct Box3 {
  double width = 0.0;
  double height = 0.0;
  double depth = 0.0;
  bool periodic_x = false;
  bool periodic_y = false;
  bool periodic_z = false;
  bool wall_left = true, wall_right = true;
  bool wall_bottom = true, wall_top = true;
  bool wall_back = true, wall_front = true;

  static Box3 closed(double width, double height, double depth, bool periodic_x, bool periodic_y,
                     bool periodic_z) {
    return {width,       height,      depth,       periodic_x,  periodic_y,  periodic_z,
            !periodic_x, !periodic_x, !periodic_y, !periodic_y, !periodic_z, !periodic_z};
  }
  bool has_wall(Wall w) const {
    const bool flags[] = {wall_left, wall_right, wall_bottom, wall_top, wall_back, wall_front};
    return flags[static_cast<int>(w)];
  }
  void validate() const {
    if (!(width > 0.0) || !(height > 0.0) || !(depth > 0.0)) throw std::invalid_argument("box size must be > 0");
    if ((periodic_x && (wall_left || wall_right)) || (periodic_y && (wall_bottom || wall_top)) ||
        (periodic_z && (wall_back || wall_front)))
      throw std::invalid_argument("a periodic axis cannot have walls");
  }
  Vec3 separation(const Vec3& a, const Vec3& b) const {
    Vec3 d = b - a;
    if (periodic_x) d.x() -= width * std::nearbyint(d.x() / width);
    if (periodic_y) d.y() -= height * std::nearbyint(d.y() / height);
    if (periodic_z) d.z() -= depth * std::nearbyint(d.z() / depth);
    return d;
  }
};

// One sphere; pass inertia < 0 to get the uniform sphere's 2 m R²/5.
struct SphereSpec {
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  Vec3 angular_velocity = Vec3::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double radius = 0.0;
  double mass = 0.0;
  double inertia = -1.0;
  bool prescribed = false;
};

struct Particles3 {
  std::vector<double> x, y, z;
  std::vector<double> u, v, w;
  std::vector<double> omega_x, omega_y, omega_z;
  std::vector<double> q_w, q_x, q_y, q_z;  // orientation, a unit quaternion (body to lab)
  std::vector<double> radius, mass, inertia;
  std::vector<double> fx_ext, fy_ext, fz_ext, tx_ext, ty_ext, tz_ext;
  std::vector<double> fx_contact, fy_contact, fz_contact, tx_contact, ty_contact, tz_contact;
  std::vector<std::uint8_t> prescribed;

  int size() const { return static_cast<int>(x.size()); }
  int add(const SphereSpec& s);
  double contact_mass(int i) const {
    return prescribed[i] ? std::numeric_limits<double>::infinity() : mass[i];
  }
  Vec3 position(int i) const { return Vec3(x[i], y[i], z[i]); }
  Vec3 velocity(int i) const { return Vec3(u[i], v[i], w[i]); }
  Vec3 angular_velocity(int i) const { return Vec3(omega_x[i], omega_y[i], omega_z[i]); }
  Eigen::Quaterniond orientation(int i) const { return Eigen::Quaterniond(q_w[i], q_x[i], q_y[i], q_z[i]); }
};

}  // namespace ibdem::dem
