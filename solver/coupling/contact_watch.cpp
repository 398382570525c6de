#include "solver/coupling/contact_watch.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "solver/core/point_bins.hpp"

namespace ibdem::coupling {

double step_reach(const dem::Particles& p, int b) {
  if (p.prescribed[b]) return 2.0 * std::hypot(p.u[b], p.v[b]) + 1e-3;
  const double ax = (p.fx_ext[b] + p.fx_contact[b]) / p.mass[b];
  const double ay = (p.fy_ext[b] + p.fy_contact[b]) / p.mass[b];
  return 2.0 * (std::hypot(p.u[b], p.v[b]) + std::hypot(ax, ay)) + 1e-3;
}

namespace {

bool near_wall(const dem::Particles& p, const dem::Box& box, int a, double reach) {
  const double gaps[4] = {p.x[a] - p.radius[a], box.width - p.x[a] - p.radius[a], p.y[a] - p.radius[a],
                          box.height - p.y[a] - p.radius[a]};
  for (dem::Wall w : {dem::Wall::left, dem::Wall::right, dem::Wall::bottom, dem::Wall::top})
    if (box.has_wall(w) && gaps[static_cast<int>(w)] < reach) return true;
  return false;
}

bool pair_may_meet(const dem::Particles& p, const dem::Box& box, int a, int b, double ra, double rb) {
  const double gap = box.separation(p.x[a], p.y[a], p.x[b], p.y[b]).norm() - p.radius[a] - p.radius[b];
  return gap < ra + rb;
}

}  // namespace

bool surfaces_may_meet(const dem::Particles& p, const dem::Box& box) {
  const int n = p.size();
  std::vector<double> reach(static_cast<std::size_t>(n));
  double r_max = 0.0, reach_max = 0.0;
  for (int a = 0; a < n; ++a) {
    reach[a] = step_reach(p, a);
    if (near_wall(p, box, a, reach[a])) return true;
    r_max = std::max(r_max, p.radius[a]);
    reach_max = std::max(reach_max, reach[a]);
  }
  // A pair that may meet has its centres closer than 2 (r_max + reach_max).  A non-finite state
  // is left to the plain twin, whose comparisons it fails in the same way.
  const double cell = 2.0 * (r_max + reach_max);
  if (!std::isfinite(cell)) return surfaces_may_meet_reference(p, box);
  PointBins bins;
  bins.build(p.x, p.y, box.width, box.height, box.periodic_x, box.periodic_y, cell);
  for (int a = 0; a < n; ++a) {
    bool meet = false;
    bins.for_each_near(p.x[a], p.y[a], [&](int b) {
      meet = meet || (b > a && pair_may_meet(p, box, a, b, reach[a], reach[b]));
    });
    if (meet) return true;
  }
  return false;
}

bool surfaces_may_meet_reference(const dem::Particles& p, const dem::Box& box) {
  for (int a = 0; a < p.size(); ++a) {
    const double ra = step_reach(p, a);
    if (near_wall(p, box, a, ra)) return true;
    for (int b = a + 1; b < p.size(); ++b)
      if (pair_may_meet(p, box, a, b, ra, step_reach(p, b))) return true;
  }
  return false;
}

}  // namespace ibdem::coupling
