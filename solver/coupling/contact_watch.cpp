#include "solver/coupling/contact_watch.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "solver/core/point_bins.hpp"
#include "solver/dem/dimension.hpp"

namespace ibdem::coupling {

double step_reach(const dem::Particles& p, int b) {
  if (p.prescribed[b]) return 2.0 * std::hypot(p.u[b], p.v[b]) + 1e-3;
  const double ax = (p.fx_ext[b] + p.fx_contact[b]) / p.mass[b];
  const double ay = (p.fy_ext[b] + p.fy_contact[b]) / p.mass[b];
  return 2.0 * (std::hypot(p.u[b], p.v[b]) + std::hypot(ax, ay)) + 1e-3;
}

namespace {

// A wall of the box closer to body a's surface than its reach (disks or spheres).
template <class D>
bool near_wall(const typename D::Particles& p, const typename D::Box& box, int a, double reach) {
  const typename D::Vec x = dem::value_at<typename D::Vec>(D::position(p), a);
  for (dem::Wall w : D::wall_list)
    if (box.has_wall(w) && dem::wall_gap<D>(box, w, x) - p.radius[a] < reach) return true;
  return false;
}

bool pair_may_meet(const dem::Particles& p, const dem::Box& box, int a, int b, double ra, double rb, double margin) {
  const double gap = box.separation(p.x[a], p.y[a], p.x[b], p.y[b]).norm() - p.radius[a] - p.radius[b];
  return gap < ra + rb + margin;
}

}  // namespace

bool surfaces_may_meet(const dem::Particles& p, const dem::Box& box, double margin) {
  const int n = p.size();
  std::vector<double> reach(static_cast<std::size_t>(n));
  double r_max = 0.0, reach_max = 0.0;
  for (int a = 0; a < n; ++a) {
    reach[a] = step_reach(p, a);
    if (near_wall<dem::Disks>(p, box, a, reach[a] + margin)) return true;
    r_max = std::max(r_max, p.radius[a]);
    reach_max = std::max(reach_max, reach[a]);
  }
  // A pair that may meet has its centres closer than 2 (r_max + reach_max) + margin.  A non-finite
  // state is left to the plain twin, whose comparisons it fails in the same way.
  const double cell = 2.0 * (r_max + reach_max) + margin;
  if (!std::isfinite(cell)) return surfaces_may_meet_reference(p, box, margin);
  PointBins bins;
  bins.build(p.x, p.y, box.width, box.height, box.periodic_x, box.periodic_y, cell);
  for (int a = 0; a < n; ++a) {
    bool meet = false;
    bins.for_each_near(p.x[a], p.y[a], [&](int b) {
      meet = meet || (b > a && pair_may_meet(p, box, a, b, reach[a], reach[b], margin));
    });
    if (meet) return true;
  }
  return false;
}

bool surfaces_may_meet_reference(const dem::Particles& p, const dem::Box& box, double margin) {
  for (int a = 0; a < p.size(); ++a) {
    const double ra = step_reach(p, a);
    if (near_wall<dem::Disks>(p, box, a, ra + margin)) return true;
    for (int b = a + 1; b < p.size(); ++b)
      if (pair_may_meet(p, box, a, b, ra, step_reach(p, b), margin)) return true;
  }
  return false;
}

double step_reach(const dem::Particles3& p, int b) {
  if (p.prescribed[b]) return 2.0 * p.velocity(b).norm() + 1e-3;
  const Vec3 a = Vec3(p.fx_ext[b] + p.fx_contact[b], p.fy_ext[b] + p.fy_contact[b], p.fz_ext[b] + p.fz_contact[b]) / p.mass[b];
  return 2.0 * (p.velocity(b).norm() + a.norm()) + 1e-3;
}

bool surfaces_may_meet(const dem::Particles3& p, const dem::Box3& box, double margin) {
  const int n = p.size();
  std::vector<double> reach(static_cast<std::size_t>(n));
  for (int a = 0; a < n; ++a) {
    reach[a] = step_reach(p, a);
    if (near_wall<dem::Spheres>(p, box, a, reach[a] + margin)) return true;
  }
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      if (box.separation(p.position(a), p.position(b)).norm() - p.radius[a] - p.radius[b] <
          reach[a] + reach[b] + margin)
        return true;
  return false;
}

}  // namespace ibdem::coupling
