#include "solver/ib/solid_fraction.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ibdem::ib {

double cell_solid_fraction(const Vec2& centre, double radius, int i, int j) {
  double inside = 0.0, total = 0.0;
  for (int cy = 0; cy < 2; ++cy)
    for (int cx = 0; cx < 2; ++cx) {
      const double phi = std::hypot(i + cx - centre.x(), j + cy - centre.y()) - radius;
      if (phi < 0.0) inside -= phi;
      total += std::abs(phi);
    }
  // total = 0 only if all four corners lie on the circle, which a square cannot do.
  return total > 0.0 ? inside / total : 0.0;
}

double cell_solid_fraction_sampled(const Vec2& centre, double radius, int i, int j, int n) {
  if (n < 1) throw std::invalid_argument("samples per axis must be >= 1");
  int count = 0;
  const double r2 = radius * radius;
  for (int b = 0; b < n; ++b)
    for (int a = 0; a < n; ++a) {
      const double dx = i + (a + 0.5) / n - centre.x();
      const double dy = j + (b + 0.5) / n - centre.y();
      if (dx * dx + dy * dy < r2) ++count;
    }
  return static_cast<double>(count) / (static_cast<double>(n) * n);
}

double cell_solid_fraction(const Vec3& centre, double radius, int i, int j, int k) {
  double phi[8];
  for (int cz = 0; cz < 2; ++cz)
    for (int cy = 0; cy < 2; ++cy)
      for (int cx = 0; cx < 2; ++cx)
        phi[4 * cz + 2 * cy + cx] = detail::corner_phi(centre, radius, i + cx, j + cy, k + cz);
  return detail::fraction_of_corners(phi);
}

double cell_solid_fraction_sampled(const Vec3& centre, double radius, int i, int j, int k, int n) {
  if (n < 1) throw std::invalid_argument("samples per axis must be >= 1");
  long count = 0;
  const double r2 = radius * radius;
  for (int c = 0; c < n; ++c)
    for (int b = 0; b < n; ++b)
      for (int a = 0; a < n; ++a) {
        const Vec3 p(i + (a + 0.5) / n, j + (b + 0.5) / n, k + (c + 0.5) / n);
        if ((p - centre).squaredNorm() < r2) ++count;
      }
  return static_cast<double>(count) / (static_cast<double>(n) * n * n);
}

namespace {

// Calls f(cell index, alpha, lever arm x_node - X_p) for every in-domain cell the disk touches.
// Loops run over unwrapped cell coordinates, so the lever arm is right across a periodic seam.
template <class F>
void for_each_covered_cell(const Grid& grid, const Vec2& c, double radius, F&& f) {
  const int i0 = static_cast<int>(std::floor(c.x() - radius));
  const int i1 = static_cast<int>(std::floor(c.x() + radius));
  const int j0 = static_cast<int>(std::floor(c.y() - radius));
  const int j1 = static_cast<int>(std::floor(c.y() + radius));
  auto wrap = [](int k, int n) { return ((k % n) + n) % n; };
  for (int j = j0; j <= j1; ++j) {
    if (!grid.periodic_y && (j < 0 || j >= grid.ny)) continue;
    const int jw = grid.periodic_y ? wrap(j, grid.ny) : j;
    for (int i = i0; i <= i1; ++i) {
      if (!grid.periodic_x && (i < 0 || i >= grid.nx)) continue;
      const double alpha = cell_solid_fraction(c, radius, i, j);
      if (alpha <= 0.0) continue;
      const int iw = grid.periodic_x ? wrap(i, grid.nx) : i;
      f(grid.index(iw, jw), alpha, Vec2(i + 0.5 - c.x(), j + 0.5 - c.y()));
    }
  }
}

void require_grid_size(std::size_t got, std::size_t want, const char* what) {
  if (got != want)
    throw std::invalid_argument(std::string(what) + " has size " + std::to_string(got) +
                                ", grid has " + std::to_string(want));
}

}  // namespace

void add_disk_solid_fraction(const Grid& grid, const Vec2& centre, double radius,
                             std::span<double> alpha) {
  require_grid_size(alpha.size(), grid.cells(), "add_disk_solid_fraction: alpha");
  for_each_covered_cell(grid, centre, radius,
                        [&](std::size_t n, double a, const Vec2&) { alpha[n] += a; });
}

DiskFluidMoments disk_fluid_moments(const Grid& grid, const Vec2& centre, double radius,
                                    std::span<const double> rho, std::span<const double> ux,
                                    std::span<const double> uy) {
  require_grid_size(ux.size(), grid.cells(), "disk_fluid_moments: ux");
  require_grid_size(uy.size(), grid.cells(), "disk_fluid_moments: uy");
  if (!rho.empty()) require_grid_size(rho.size(), grid.cells(), "disk_fluid_moments: rho");
  DiskFluidMoments m;
  for_each_covered_cell(grid, centre, radius, [&](std::size_t n, double a, const Vec2& arm) {
    const double w = rho.empty() ? a : a * rho[n];
    const Vec2 u(ux[n], uy[n]);
    m.volume += a;
    m.momentum += w * u;
    m.angular_momentum += w * cross(arm, u);
  });
  return m;
}

}  // namespace ibdem::ib
