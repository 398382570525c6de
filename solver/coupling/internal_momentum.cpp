#include "solver/coupling/internal_momentum.hpp"

#include <cmath>
#include <limits>
#include <vector>

namespace ibdem::coupling {

namespace {

// ib::cell_solid_fraction with the level set phi = |corner - centre| - R of every corner
// evaluated once: neighbouring cut cells share corners.  Same terms in the same order, so the
// same bits.
class CutCells {
 public:
  CutCells(const Vec2& c, double radius, int i0, int j0, int i1, int j1)
      : c_(c), radius_(radius), i0_(i0), j0_(j0), w_(i1 - i0 + 2),
        phi_(static_cast<std::size_t>(w_) * (j1 - j0 + 2), std::numeric_limits<double>::quiet_NaN()) {}

  double fraction(int i, int j) {
    double inside = 0.0, total = 0.0;
    for (int cy = 0; cy < 2; ++cy)
      for (int cx = 0; cx < 2; ++cx) {
        const double phi = corner(i + cx, j + cy);
        if (phi < 0.0) inside -= phi;
        total += std::abs(phi);
      }
    return total > 0.0 ? inside / total : 0.0;
  }

 private:
  double corner(int i, int j) {
    double& phi = phi_[static_cast<std::size_t>(j - j0_) * w_ + (i - i0_)];
    if (std::isnan(phi)) phi = std::hypot(i - c_.x(), j - c_.y()) - radius_;
    return phi;
  }
  Vec2 c_;
  double radius_;
  int i0_, j0_, w_;
  std::vector<double> phi_;
};

}  // namespace

ib::DiskFluidMoments fluid_moments_in_disk(const Grid& g, const Vec2& c, double radius,
                                           std::span<const double> rho, std::span<const double> ux,
                                           std::span<const double> uy) {
  const double cx = c.x(), cy = c.y(), r2 = radius * radius;
  const int i0 = static_cast<int>(std::floor(cx - radius)), i1 = static_cast<int>(std::floor(cx + radius));
  const int j0 = static_cast<int>(std::floor(cy - radius)), j1 = static_cast<int>(std::floor(cy + radius));
  ib::DiskFluidMoments m;
  CutCells cut(c, radius, i0, j0, i1, j1);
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
      const double alpha = in == 4 ? 1.0 : cut.fraction(i, j);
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
