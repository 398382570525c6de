#include "solver/ib/sphere_markers.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ibdem::ib {

int sphere_marker_count(double radius, double spacing) {
  if (!(radius > 0.0) || !(spacing > 0.0))
    throw std::invalid_argument("sphere markers: radius and spacing must be > 0");
  const double n = std::round(4.0 * std::numbers::pi * radius * radius / (spacing * spacing));
  return static_cast<int>(std::max(4.0, n));
}

std::vector<Eigen::Vector3d> sphere_marker_directions(int n) {
  if (n < 1) throw std::invalid_argument("sphere markers: need at least one");
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  std::vector<Eigen::Vector3d> d(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * k;
    d[static_cast<std::size_t>(k)] = Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
  }
  return d;
}

double sphere_marker_area(double radius, int n) { return 4.0 * std::numbers::pi * radius * radius / n; }

}  // namespace ibdem::ib
