#include "solver/ib/markers.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace ibdem::ib {

int Markers::owners() const {
  int n = 0;
  for (int o : owner) n = std::max(n, o + 1);
  return n;
}

void Markers::clear() {
  for (auto* v : {&x, &y, &ds, &u_target, &v_target, &arm_x, &arm_y, &body_x, &body_y}) v->clear();
  owner.clear();
  active.clear();
}

std::size_t add_disk_markers(Markers& m, int owner, double radius, int count,
                             const RigidMotion& body) {
  if (owner < 0) throw std::invalid_argument("marker owner must be >= 0, got " + std::to_string(owner));
  if (!(radius > 0.0)) throw std::invalid_argument("disk radius must be > 0");
  if (count < 3)
    throw std::invalid_argument("a disk needs at least 3 markers, got " + std::to_string(count));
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
  const double c = std::cos(body.angle), s = std::sin(body.angle);
  for (std::size_t b = 0; b < m.size(); ++b)
    if (m.owner[b] == owner) place(m, b, body, c, s);
}

void move_markers(Markers& m, std::span<const RigidMotion> bodies) {
  if (static_cast<std::size_t>(m.owners()) > bodies.size())
    throw std::invalid_argument("move_markers: " + std::to_string(m.owners()) +
                                " owners but " + std::to_string(bodies.size()) + " bodies");
  for (std::size_t b = 0; b < m.size(); ++b) {
    const RigidMotion& body = bodies[m.owner[b]];
    place(m, b, body, std::cos(body.angle), std::sin(body.angle));
  }
}

void mask_markers_inside_disks(Markers& m, std::span<const Disk> disks, const Grid& grid) {
  auto min_image = [](double d, bool periodic, int n) {
    return periodic ? d - n * std::round(d / n) : d;
  };
  for (std::size_t b = 0; b < m.size(); ++b) {
    bool inside = false;
    for (std::size_t k = 0; k < disks.size() && !inside; ++k) {
      if (static_cast<int>(k) == m.owner[b]) continue;
      const double dx = min_image(m.x[b] - disks[k].centre.x(), grid.periodic_x, grid.nx);
      const double dy = min_image(m.y[b] - disks[k].centre.y(), grid.periodic_y, grid.ny);
      inside = dx * dx + dy * dy < disks[k].radius * disks[k].radius;
    }
    m.active[b] = inside ? 0 : 1;
  }
}

}  // namespace ibdem::ib
