#pragma once
// Lagrangian markers of the immersed boundary, structure of arrays (STYLE.md "Data layout").
// Positions are lattice coordinates (node (i, j) of the grid sits at (i + 1/2, j + 1/2)).
// Markers of disks in a plane have x and y; markers of spheres in a box also z (the z arrays are
// empty for a plane's markers, as a plane grid has nz = 1).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "solver/core/grid.hpp"
#include "solver/core/vec2.hpp"
#include "solver/core/vec3.hpp"

namespace ibdem::ib {

// Rigid-body state that the markers of one owner follow. The ib module keeps its own small
// struct so that it does not depend on the DEM's particle type.
struct RigidMotion {
  Vec2 position = Vec2::Zero();  // X_p
  double angle = 0.0;            // rotation of the body frame, counter-clockwise
  Vec2 velocity = Vec2::Zero();  // U_p
  double angular_velocity = 0.0; // omega_p
};

// The same for a sphere: the orientation rotates the body frame into the lattice's axes.
struct RigidMotion3 {
  Vec3 position = Vec3::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Vec3 velocity = Vec3::Zero();
  Vec3 angular_velocity = Vec3::Zero();
};

struct Disk {
  Vec2 centre = Vec2::Zero();
  double radius = 0.0;
};

struct Sphere {
  Vec3 centre = Vec3::Zero();
  double radius = 0.0;
};

struct Markers {
  std::vector<double> x, y;                // X_b
  std::vector<double> ds;                  // arc element Delta s_b (METHOD.md §2)
  std::vector<int> owner;                  // index of the body the marker belongs to
  std::vector<double> u_target, v_target;  // U_b = U_p + omega_p x (X_b - X_p)
  std::vector<double> arm_x, arm_y;        // X_b - X_p in the current orientation
  std::vector<double> body_x, body_y;      // X_b - X_p at angle 0 (body frame)
  std::vector<std::uint8_t> active;        // 0: left out of the forcing (paper §2.5 step 1)
  // Third components, for markers on spheres (empty in a plane): z, W_b, arm and body offset.
  std::vector<double> z, w_target, arm_z, body_z;

  std::size_t size() const { return x.size(); }
  // 3 for markers on spheres, 2 for markers on disks.
  int dimension() const { return z.empty() && !x.empty() ? 2 : (x.empty() ? 0 : 3); }
  // One more than the largest owner index, so per-owner results can be indexed by owner.
  int owners() const;
  void clear();
};

// Appends `count` markers evenly spaced on the perimeter of a disk of radius R about
// body.position, the first at polar angle body.angle, each with Delta s = pi D / count, and
// target velocities from the body's rigid motion. Returns the index of the first new marker.
std::size_t add_disk_markers(Markers& m, int owner, double radius, int count,
                             const RigidMotion& body);

// Appends the markers of a sphere of radius R about body.position: sphere_marker_count(R, spacing)
// of them on the Fibonacci lattice (solver/ib/sphere_markers.hpp) in the body frame, each with
// the area element 4 pi R^2 / n as its ds (the weight Delta V_l of METHOD.md §7 with dx = 1), and
// target velocities U_p + omega_p x (X_b - X_p). Markers of disks and of spheres do not mix in one
// set. Returns the index of the first new marker.
std::size_t add_sphere_markers(Markers& m, int owner, double radius, double spacing, const RigidMotion3& body);
// X_b = X_p + R(q) body_b and U_b = U_p + omega_p x (X_b - X_p) for every marker of `owner`.
void move_markers(Markers& m, int owner, const RigidMotion3& body);

// Moves every marker of `owner` rigidly with the body: X_b = X_p + Rot(angle) body_b, and sets
// its target velocity U_b = U_p + omega_p x (X_b - X_p). Markers keep their body-frame offsets,
// so repeated moves accumulate no drift.
void move_markers(Markers& m, int owner, const RigidMotion& body);
// The same for all owners at once; bodies[k] is the motion of owner k.
void move_markers(Markers& m, std::span<const RigidMotion> bodies);

// Leaves out markers that lie strictly inside a disk other than their own (the overlap zone of
// two particles in contact, paper §2.5 step 1); every other marker is made active. disks[k] is
// the disk of owner k. Distances use the minimum image along periodic axes of `grid`.
// Cost O(markers + disks): the disk centres are binned (solver/core/point_bins.hpp), and only
// the markers of disks that come near another one are looked at one by one.
void mask_markers_inside_disks(Markers& m, std::span<const Disk> disks, const Grid& grid);
// Plain twin: every marker against every disk, O(markers x disks).
void mask_markers_inside_disks_reference(Markers& m, std::span<const Disk> disks, const Grid& grid);
// The same for markers of spheres: every marker against every sphere that a marker of its own
// sphere can reach (the centres closer than the other's radius and the farthest marker's arm).
void mask_markers_inside_spheres(Markers& m, std::span<const Sphere> spheres, const Grid& grid);

}  // namespace ibdem::ib
