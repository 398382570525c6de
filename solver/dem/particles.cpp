#include "solver/dem/particles.hpp"

namespace ibdem::dem {

std::string body_name(int body) {
  if (!is_wall(body)) return std::to_string(body);
  switch (wall_of(body)) {
    case Wall::left: return "wall_left";
    case Wall::right: return "wall_right";
    case Wall::bottom: return "wall_bottom";
    case Wall::top: return "wall_top";
    case Wall::back: return "wall_back";
    case Wall::front: return "wall_front";
  }
  return "wall_unknown";
}

int Particles3::add(const SphereSpec& s) {
  if (!(s.radius > 0.0)) throw std::invalid_argument("particle radius must be > 0");
  if (!(s.mass > 0.0)) throw std::invalid_argument("particle mass must be > 0");
  const Eigen::Quaterniond q = s.orientation.normalized();
  const auto put = [](std::vector<double>& a, double v) { a.push_back(v); };
  put(x, s.position.x()), put(y, s.position.y()), put(z, s.position.z());
  put(u, s.velocity.x()), put(v, s.velocity.y()), put(w, s.velocity.z());
  put(omega_x, s.angular_velocity.x()), put(omega_y, s.angular_velocity.y()), put(omega_z, s.angular_velocity.z());
  put(q_w, q.w()), put(q_x, q.x()), put(q_y, q.y()), put(q_z, q.z());
  put(radius, s.radius), put(mass, s.mass);
  put(inertia, s.inertia > 0.0 ? s.inertia : 0.4 * s.mass * s.radius * s.radius);
  for (auto* a : {&fx_ext, &fy_ext, &fz_ext, &tx_ext, &ty_ext, &tz_ext, &fx_contact, &fy_contact, &fz_contact,
                  &tx_contact, &ty_contact, &tz_contact})
    a->push_back(0.0);
  prescribed.push_back(s.prescribed ? 1 : 0);
  return size() - 1;
}

}  // namespace ibdem::dem
