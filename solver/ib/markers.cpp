#include "solver/ib/markers.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "solver/core/parallel.hpp"
#include "solver/core/point_bins.hpp"
#include "solver/ib/sphere_markers.hpp"

namespace ibdem::ib {

int Markers::owners() const {
  int n = 0;
  for (int o : owner) n = std::max(n, o + 1);
  return n;
}

void Markers::clear() {
  for (auto* v : {&x, &y, &ds, &u_target, &v_target, &arm_x, &arm_y, &body_x, &body_y, &z, &w_target, &arm_z, &body_z})
    v->clear();
  owner.clear();
  active.clear();
}

std::size_t add_disk_markers(Markers& m, int owner, double radius, int count,
                             const RigidMotion& body) {
  if (owner < 0) throw std::invalid_argument("marker owner must be >= 0, got " + std::to_string(owner));
  if (!(radius > 0.0)) throw std::invalid_argument("disk radius must be > 0");
  if (count < 3)
    throw std::invalid_argument("a disk needs at least 3 markers, got " + std::to_string(count));
  if (m.dimension() == 3) throw std::invalid_argument("add_disk_markers: the set holds markers of spheres");
  const std::size_t first = m.size();
  const double ds = 2.0 * std::numbers::pi * radius / count;  // pi D / N_L
  for (int b = 0; b < count; ++b) {
    const double phi = 2.0 * std::numbers::pi * b / count;
    m.body_x.push_back(radius * std::cos(phi));
    m.body_y.push_back(radius * std::sin(phi));
    m.ds.push_back(ds);
    m.owner.push_back(owner);
    m.active.push_back(1);
  }
  const std::size_t n = first + static_cast<std::size_t>(count);
  for (auto* v : {&m.x, &m.y, &m.u_target, &m.v_target, &m.arm_x, &m.arm_y}) v->resize(n);
  move_markers(m, owner, body);
  return first;
}

std::size_t add_sphere_markers(Markers& m, int owner, double radius, double spacing, const RigidMotion3& body) {
  if (owner < 0) throw std::invalid_argument("marker owner must be >= 0, got " + std::to_string(owner));
  if (!(radius > 0.0)) throw std::invalid_argument("sphere radius must be > 0");
  if (m.dimension() == 2) throw std::invalid_argument("add_sphere_markers: the set holds markers of disks");
  const int count = sphere_marker_count(radius, spacing);
  const double area = sphere_marker_area(radius, count);
  const std::size_t first = m.size();
  for (const Vec3& d : sphere_marker_directions(count)) {
    m.body_x.push_back(radius * d.x());
    m.body_y.push_back(radius * d.y());
    m.body_z.push_back(radius * d.z());
    m.ds.push_back(area);
    m.owner.push_back(owner);
    m.active.push_back(1);
  }
  const std::size_t n = first + static_cast<std::size_t>(count);
  for (auto* v : {&m.x, &m.y, &m.z, &m.u_target, &m.v_target, &m.w_target, &m.arm_x, &m.arm_y, &m.arm_z})
    v->resize(n);
  move_markers(m, owner, body);
  return first;
}

void move_markers(Markers& m, int owner, const RigidMotion3& body) {
  if (m.dimension() != 3) throw std::invalid_argument("move_markers: a sphere's motion for markers of disks");
  const Eigen::Matrix3d rot = body.orientation.normalized().toRotationMatrix();
  for (std::size_t b = 0; b < m.size(); ++b) {
    if (m.owner[b] != owner) continue;
    const Vec3 arm = rot * Vec3(m.body_x[b], m.body_y[b], m.body_z[b]);
    const Vec3 at = body.position + arm;
    const Vec3 u = body.velocity + body.angular_velocity.cross(arm);
    m.arm_x[b] = arm.x(), m.arm_y[b] = arm.y(), m.arm_z[b] = arm.z();
    m.x[b] = at.x(), m.y[b] = at.y(), m.z[b] = at.z();
    m.u_target[b] = u.x(), m.v_target[b] = u.y(), m.w_target[b] = u.z();
  }
}

namespace {
void place(Markers& m, std::size_t b, const RigidMotion& body, double c, double s) {
  const double ax = c * m.body_x[b] - s * m.body_y[b];
  const double ay = s * m.body_x[b] + c * m.body_y[b];
  m.arm_x[b] = ax;
  m.arm_y[b] = ay;
  m.x[b] = body.position.x() + ax;
  m.y[b] = body.position.y() + ay;
  m.u_target[b] = body.velocity.x() - body.angular_velocity * ay;
  m.v_target[b] = body.velocity.y() + body.angular_velocity * ax;
}
}  // namespace

void move_markers(Markers& m, int owner, const RigidMotion& body) {
  if (m.dimension() == 3) throw std::invalid_argument("move_markers: a disk's motion for markers of spheres");
  const double c = std::cos(body.angle), s = std::sin(body.angle);
  for (std::size_t b = 0; b < m.size(); ++b)
    if (m.owner[b] == owner) place(m, b, body, c, s);
}

void move_markers(Markers& m, std::span<const RigidMotion> bodies) {
  if (m.dimension() == 3) throw std::invalid_argument("move_markers: disks' motions for markers of spheres");
  if (static_cast<std::size_t>(m.owners()) > bodies.size())
    throw std::invalid_argument("move_markers: " + std::to_string(m.owners()) +
                                " owners but " + std::to_string(bodies.size()) + " bodies");
  // One rotation per body, not per marker.
  std::vector<double> c(bodies.size()), s(bodies.size());
  for (std::size_t k = 0; k < bodies.size(); ++k) c[k] = std::cos(bodies[k].angle), s[k] = std::sin(bodies[k].angle);
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(m.size());
#pragma omp parallel for schedule(static) if (n >= parallel_min_markers)
  for (std::ptrdiff_t b = 0; b < n; ++b) {
    const int k = m.owner[b];
    place(m, static_cast<std::size_t>(b), bodies[k], c[k], s[k]);
  }
}

namespace {

double min_image(double d, bool periodic, int n) { return periodic ? d - n * std::round(d / n) : d; }

// Marker b lies strictly inside disk k (k not its owner).
bool inside_other(const Markers& m, std::size_t b, std::span<const Disk> disks, std::size_t k, const Grid& grid) {
  if (static_cast<int>(k) == m.owner[b]) return false;
  const double dx = min_image(m.x[b] - disks[k].centre.x(), grid.periodic_x, grid.nx);
  const double dy = min_image(m.y[b] - disks[k].centre.y(), grid.periodic_y, grid.ny);
  return dx * dx + dy * dy < disks[k].radius * disks[k].radius;
}

}  // namespace

void mask_markers_inside_disks(Markers& m, std::span<const Disk> disks, const Grid& grid) {
  const std::size_t nd = disks.size();
  std::vector<double> cx(nd), cy(nd);
  double r_max = 0.0;
  for (std::size_t k = 0; k < nd; ++k) {
    cx[k] = disks[k].centre.x(), cy[k] = disks[k].centre.y();
    r_max = std::max(r_max, disks[k].radius);
  }
  // Owners whose markers can lie in another disk: a marker within d_o of its owner's centre is
  // in disk k only if the centres are closer than d_o + R_k (triangle inequality, minimum image;
  // the margin covers the rounding of both tests).  Apart from contacts that is no owner, and
  // their markers are all active without a look at the disks near each.
  std::vector<double> reach(nd, 0.0);  // d_o: largest marker distance from the owner's centre
  std::vector<char> crowded(nd, 0);
  bool any_other = false;
  for (std::size_t b = 0; b < m.size(); ++b) {
    const std::size_t o = static_cast<std::size_t>(m.owner[b]);
    if (o >= nd) {
      any_other = true;  // a marker of no listed disk: tested against every disk near it
      continue;
    }
    const double dx = min_image(m.x[b] - cx[o], grid.periodic_x, grid.nx);
    const double dy = min_image(m.y[b] - cy[o], grid.periodic_y, grid.ny);
    reach[o] = std::max(reach[o], std::sqrt(dx * dx + dy * dy));
  }
  double reach_max = 0.0;
  for (double d : reach) reach_max = std::max(reach_max, d);
  const double margin = 1e-9 * (reach_max + r_max + 1.0);
  PointBins centres;
  centres.build(cx, cy, grid.nx, grid.ny, grid.periodic_x, grid.periodic_y, reach_max + r_max + margin);
  bool any_crowded = any_other;
  for (std::size_t o = 0; o < nd; ++o) {
    if (!std::isfinite(cx[o]) || !std::isfinite(cy[o])) crowded[o] = 1, any_crowded = true;  // not binned
    centres.for_each_near(cx[o], cy[o], [&](int k) {
      if (static_cast<std::size_t>(k) == o || crowded[o]) return;
      const double dx = min_image(cx[o] - cx[k], grid.periodic_x, grid.nx);
      const double dy = min_image(cy[o] - cy[k], grid.periodic_y, grid.ny);
      const double gap = reach[o] + disks[k].radius + margin;
      if (!(dx * dx + dy * dy >= gap * gap)) crowded[o] = 1, any_crowded = true;  // NaN: crowded
    });
  }
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(m.size());
  if (!any_crowded) {
    std::fill(m.active.begin(), m.active.end(), std::uint8_t{1});
    return;
  }
  // A disk that contains a marker has its centre within its radius of it: bin the centres on
  // cells no narrower than the largest radius and look at the 3 x 3 cells around each marker.
  PointBins bins;
  bins.build(cx, cy, grid.nx, grid.ny, grid.periodic_x, grid.periodic_y, r_max);
#pragma omp parallel for schedule(static) if (n >= parallel_min_markers)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const std::size_t b = static_cast<std::size_t>(i);
    const std::size_t o = static_cast<std::size_t>(m.owner[b]);
    bool inside = false;
    if (o >= nd || crowded[o])
      bins.for_each_near(m.x[b], m.y[b], [&](int k) {
        inside = inside || inside_other(m, b, disks, static_cast<std::size_t>(k), grid);
      });
    m.active[b] = inside ? 0 : 1;
  }
}

void mask_markers_inside_disks_reference(Markers& m, std::span<const Disk> disks, const Grid& grid) {
  for (std::size_t b = 0; b < m.size(); ++b) {
    bool inside = false;
    for (std::size_t k = 0; k < disks.size() && !inside; ++k) inside = inside_other(m, b, disks, k, grid);
    m.active[b] = inside ? 0 : 1;
  }
}

// A pair of spheres is tested marker by marker only where a marker of the one can reach into the
// other: the centres closer than the other's radius plus the farthest marker's arm (the
// minimum-image distance is a metric, so no marker of a farther pair is inside); the markers'
// verdicts are those of testing every pair.
void mask_markers_inside_spheres(Markers& m, std::span<const Sphere> spheres, const Grid& grid) {
  const std::size_t ns = spheres.size();
  std::vector<double> arm(ns, 0.0);
  for (std::size_t b = 0; b < m.size(); ++b) {
    const auto o = static_cast<std::size_t>(m.owner[b]);
    if (o < ns) arm[o] = std::max(arm[o], Vec3(m.arm_x[b], m.arm_y[b], m.arm_z[b]).norm());
  }
  std::vector<char> may_reach(ns * ns, 0);
  for (std::size_t o = 0; o < ns; ++o)
    for (std::size_t k = 0; k < ns; ++k) {
      const Vec3 d(min_image(spheres[o].centre.x() - spheres[k].centre.x(), grid.periodic_x, grid.nx),
                   min_image(spheres[o].centre.y() - spheres[k].centre.y(), grid.periodic_y, grid.ny),
                   min_image(spheres[o].centre.z() - spheres[k].centre.z(), grid.periodic_z, grid.nz));
      may_reach[o * ns + k] = k != o && d.norm() < spheres[k].radius + arm[o] + 1e-6;
    }
  for (std::size_t b = 0; b < m.size(); ++b) {
    bool inside = false;
    const auto o = static_cast<std::size_t>(m.owner[b]);
    for (std::size_t k = 0; k < ns && !inside; ++k) {
      if (static_cast<int>(k) == m.owner[b] || (o < ns && !may_reach[o * ns + k])) continue;
      const Vec3 d(min_image(m.x[b] - spheres[k].centre.x(), grid.periodic_x, grid.nx),
                   min_image(m.y[b] - spheres[k].centre.y(), grid.periodic_y, grid.ny),
                   min_image(m.z[b] - spheres[k].centre.z(), grid.periodic_z, grid.nz));
      inside = d.squaredNorm() < spheres[k].radius * spheres[k].radius;
    }
    m.active[b] = inside ? 0 : 1;
  }
}

}  // namespace ibdem::ib
