#include "solver/coupling/internal_momentum.hpp"

#include <cmath>

namespace ibdem::coupling {

ib::DiskFluidMoments fluid_moments_in_disk(const Grid& g, const Vec2& c, double radius,
                                           std::span<const double> rho, std::span<const double> ux,
                                           std::span<const double> uy) {
  const double cx = c.x(), cy = c.y(), r2 = radius * radius;
  const int i0 = static_cast<int>(std::floor(cx - radius)), i1 = static_cast<int>(std::floor(cx + radius));
  const int j0 = static_cast<int>(std::floor(cy - radius)), j1 = static_cast<int>(std::floor(cy + radius));
  ib::DiskFluidMoments m;
  for (int j = j0; j <= j1; ++j) {
    if (!g.periodic_y && (j < 0 || j >= g.ny)) continue;
    const int jw = ((j % g.ny) + g.ny) % g.ny;
    const double y0 = j - cy, y1 = j + 1 - cy;
    for (int i = i0; i <= i1; ++i) {
      if (!g.periodic_x && (i < 0 || i >= g.nx)) continue;
      const double x0 = i - cx, x1 = i + 1 - cx;
      const int in = (x0 * x0 + y0 * y0 < r2) + (x1 * x1 + y0 * y0 < r2) + (x0 * x0 + y1 * y1 < r2) +
                     (x1 * x1 + y1 * y1 < r2);
      if (in == 0) continue;
      const double alpha = in == 4 ? 1.0 : ib::cell_solid_fraction(c, radius, i, j);
      if (alpha <= 0.0) continue;
      const std::size_t n = g.index(((i % g.nx) + g.nx) % g.nx, jw);
      const double w = alpha * rho[n];
      const Vec2 u(ux[n], uy[n]);
      m.volume += alpha;
      m.momentum += w * u;
      m.angular_momentum += w * cross(Vec2(i + 0.5 - cx, j + 0.5 - cy), u);
    }
  }
  return m;
}

}  // namespace ibdem::coupling
