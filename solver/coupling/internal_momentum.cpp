#include "solver/coupling/internal_momentum.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "solver/core/mul_add.hpp"

namespace ibdem::coupling {

namespace {

// The corners x = i0 + lo .. i0 + hi of one row of corners that lie inside the disk, dx^2 + dy^2 <
// R^2 with dx, dy their offsets from the centre (empty: lo > hi).  The test is monotone in |dx|,
// so they are one run; a row farther from the centre has a run within that of a nearer one.
struct CornerRun {
  int lo = 0, hi = -1;
  bool empty() const { return lo > hi; }
  int size() const { return hi - lo + 1; }
};

CornerRun inside_corners(int i0, double cx, double dy2, double r2, int w) {
  if (dy2 >= r2) return {};
  const auto in = [&](int a) {
    const double dx = (i0 + a) - cx;
    return mul_add(dx, dx, dy2) < r2;
  };
  // From the circle's chord, then moved to where the test itself changes.
  const double half = std::sqrt(r2 - dy2);
  CornerRun r{std::clamp(static_cast<int>(std::ceil(cx - half)) - i0, 0, w - 1),
              std::clamp(static_cast<int>(std::floor(cx + half)) - i0, 0, w - 1)};
  while (r.lo > 0 && in(r.lo - 1)) --r.lo;
  while (r.lo <= r.hi && !in(r.lo)) ++r.lo;
  if (r.lo > r.hi) return {};
  while (r.hi < w - 1 && in(r.hi + 1)) ++r.hi;
  while (!in(r.hi)) --r.hi;
  return r;
}

// A disk's cells row by row: per row of cells, its run of whole cells [r0, r1) and its cut cells
// cut[c0 .. c1) (those left of the run first); per cut cell its column a, the squared offsets
// of its two rows of corners from the centre and, once computed, its fraction.  Kept per thread, so that a step
// allocates nothing.
struct DiskCells {
  struct Row {
    int r0, r1, c0, left, c1;
  };
  int i0 = 0, j0 = 0;  // cell (i0 + a, j0 + k) is column a of row k
  std::vector<Row> rows;
  std::vector<int> a;
  std::vector<double> dy2_low, dy2_high, alpha;

  // The rows of the disk's bounding box: the corners inside the disk on a row's two rows of
  // corners are runs (inside_corners); the cells with four corners inside (alpha = 1) are those
  // under the shorter run, the cut cells (corners on both sides) the ones beside it out to the
  // longer run.  Only cells that exist: within the domain along walled axes.
  void list(const Grid& g, const Vec2& c, double radius);
  // The cut cells' fractions, ib::cell_solid_fraction's from the level set phi = |corner -
  // centre| - R of the four corners, all at once in one vector pass.
  void fractions(const Vec2& c, double radius);
};

void DiskCells::list(const Grid& g, const Vec2& c, double radius) {
  const double cx = c.x(), cy = c.y(), r2 = radius * radius;
  i0 = static_cast<int>(std::floor(cx - radius)), j0 = static_cast<int>(std::floor(cy - radius));
  const int i1 = static_cast<int>(std::floor(cx + radius)), j1 = static_cast<int>(std::floor(cy + radius));
  const int w = i1 - i0 + 2, nrows = j1 - j0 + 1, cells = i1 - i0 + 1;  // corners per row, rows of cells
  // The cells a in [a0, a1) of a row that exist (inside the domain along a walled x).
  const int a0 = g.periodic_x ? 0 : std::clamp(-i0, 0, cells);
  const int a1 = g.periodic_x ? cells : std::clamp(g.nx - i0, a0, cells);
  const auto corners = [&](int k) {
    const double dy = (j0 + k) - cy;
    return inside_corners(i0, cx, dy * dy, r2, w);
  };
  rows.resize(static_cast<std::size_t>(nrows));
  a.clear(), dy2_low.clear(), dy2_high.clear();
  CornerRun below = corners(0);
  for (int k = 0; k < nrows; ++k) {
    const CornerRun above = corners(k + 1);
    const bool either_empty = below.empty() || above.empty();
    const CornerRun inner = either_empty ? CornerRun{} : (below.size() < above.size() ? below : above);
    const CornerRun outer = below.size() >= above.size() ? below : above;
    below = above;
    Row& row = rows[k];
    row.r0 = row.r1 = 0;
    row.c0 = row.left = row.c1 = static_cast<int>(a.size());
    const int j = j0 + k;
    if (outer.empty() || !(g.periodic_y || (j >= 0 && j < g.ny))) continue;
    const double dy_lo = j - cy, dy_hi = j + 1 - cy;
    const auto cut = [&](int p, int q) {
      for (int col = std::max(p, a0); col <= std::min(q, a1 - 1); ++col) {
        a.push_back(col);
        dy2_low.push_back(dy_lo * dy_lo);
        dy2_high.push_back(dy_hi * dy_hi);
      }
    };
    if (inner.empty()) {
      cut(outer.lo - 1, outer.hi);
      row.left = static_cast<int>(a.size());
    } else {
      cut(outer.lo - 1, inner.lo - 1);
      row.left = static_cast<int>(a.size());
      row.r0 = std::max(inner.lo, a0), row.r1 = std::max(row.r0, std::min(inner.hi, a1));
      cut(inner.hi, outer.hi);
    }
    row.c1 = static_cast<int>(a.size());
  }
}

// ib::cell_solid_fraction's terms in its order, corners (a, j), (a + 1, j), then j + 1 (inside -
// phi for phi < 0 and inside + 0 otherwise are the same bits).
void DiskCells::fractions(const Vec2& c, double radius) {
  const int count = static_cast<int>(a.size());
  alpha.resize(static_cast<std::size_t>(count));
  const double *lo = dy2_low.data(), *hi = dy2_high.data();
  const int* col = a.data();
  double* out = alpha.data();
  const double cx = c.x();
  const int first = i0;
#pragma omp simd
  for (int q = 0; q < count; ++q) {
    const double dxl = (first + col[q]) - cx, dxr = (first + col[q] + 1) - cx;
    const double phi[4] = {std::sqrt(mul_add(dxl, dxl, lo[q])) - radius,
                           std::sqrt(mul_add(dxr, dxr, lo[q])) - radius,
                           std::sqrt(mul_add(dxl, dxl, hi[q])) - radius,
                           std::sqrt(mul_add(dxr, dxr, hi[q])) - radius};
    double inside = 0.0, total = 0.0;
    for (int k = 0; k < 4; ++k) {
      inside += std::max(-phi[k], 0.0);
      total += std::abs(phi[k]);
    }
    out[q] = total > 0.0 ? inside / total : 0.0;
  }
}

// The sums of fluid_moments_in_disk with the field entry of node (x, y) given by entry(x, y) and
// the velocity of entry n by velocity(n, u, v), over DiskCells' rows: each row's cut cells left of
// its run, the run in four interleaved partial sums without tests, the cut cells right of it.
// The sums are those of ib::disk_fluid_moments regrouped, so they agree with them to rounding
// (about 1e-15 of the disk's momentum), not bit for bit; the same fields and disk give the same
// bits whatever the fields' layout (entry), on every thread.
template <class Entry, class Velocity>
ib::DiskFluidMoments moments(const Grid& g, const Vec2& c, double radius, Entry&& entry,
                             std::span<const double> rho, Velocity&& velocity) {
  thread_local DiskCells d;
  d.list(g, c, radius);
  d.fractions(c, radius);
  const double cx = c.x(), cy = c.y();
  const int i0 = d.i0, j0 = d.j0, rows = static_cast<int>(d.rows.size());
  // Sum wr u, wr v and wr v arm_x of cells (arm_y taken out of the row), wr = alpha rho.
  struct Sums {
    double u = 0.0, v = 0.0, l = 0.0;
    void add(double wr, double uu, double vv, double arm_x) {
      u = mul_add(wr, uu, u);
      v = mul_add(wr, vv, v);
      l = mul_add(wr * vv, arm_x, l);
    }
  };
  double volume = 0.0, px = 0.0, py = 0.0, l = 0.0;
  for (int k = 0; k < rows; ++k) {
    const DiskCells::Row& row = d.rows[k];
    if (row.c0 == row.c1 && row.r0 == row.r1) continue;
    const int j = j0 + k, jw = ((j % g.ny) + g.ny) % g.ny;
    const auto cell = [&](int a, double alpha, Sums& sums) {
      const int i = i0 + a;
      const std::size_t n = entry(i >= 0 && i < g.nx ? i : ((i % g.nx) + g.nx) % g.nx, jw);
      double u, v;
      velocity(n, u, v);
      sums.add(alpha * rho[n], u, v, i + 0.5 - cx);
    };
    Sums sums;
    const auto cut = [&](int q0, int q1) {
      for (int q = q0; q < q1; ++q) {
        if (!(d.alpha[q] > 0.0)) continue;
        volume += d.alpha[q];
        cell(d.a[q], d.alpha[q], sums);
      }
    };
    cut(row.c0, row.left);
    if (row.r0 < row.r1) {
      // The run of whole cells, in four partial sums.
      Sums part[4];
      int a = row.r0;
      for (; a + 4 <= row.r1; a += 4)
        for (int q = 0; q < 4; ++q) cell(a + q, 1.0, part[q]);
      for (int q = 0; a < row.r1; ++a, ++q) cell(a, 1.0, part[q]);
      volume += row.r1 - row.r0;
      sums.u += (part[0].u + part[1].u) + (part[2].u + part[3].u);
      sums.v += (part[0].v + part[1].v) + (part[2].v + part[3].v);
      sums.l += (part[0].l + part[1].l) + (part[2].l + part[3].l);
    }
    cut(row.left, row.c1);
    px += sums.u;
    py += sums.v;
    l += mul_add(-(j + 0.5 - cy), sums.u, sums.l);  // sum wr (arm_x v - arm_y u)
  }
  ib::DiskFluidMoments m;
  m.volume = volume;
  m.momentum = Vec2(px, py);
  m.angular_momentum = l;
  return m;
}

}  // namespace

ib::DiskFluidMoments fluid_moments_in_disk(const Grid& g, const Vec2& c, double radius,
                                           std::span<const double> rho, std::span<const double> ux,
                                           std::span<const double> uy) {
  const auto velocity = [&ux, &uy](std::size_t n, double& u, double& v) { u = ux[n], v = uy[n]; };
  return moments(g, c, radius, [&g](int x, int y) { return g.index(x, y); }, rho, velocity);
}

ib::DiskFluidMoments fluid_moments_in_disk(const Grid& g, const Vec2& c, double radius,
                                           std::span<const std::uint32_t> slot,
                                           std::span<const double> rho, std::span<const double> ux,
                                           std::span<const double> uy) {
  if (slot.size() != g.cells())
    throw std::invalid_argument("fluid_moments_in_disk: slot has size " + std::to_string(slot.size()) +
                                ", grid has " + std::to_string(g.cells()));
  const std::uint32_t* to_field = slot.data();
  const auto velocity = [&ux, &uy](std::size_t n, double& u, double& v) { u = ux[n], v = uy[n]; };
  return moments(g, c, radius, [&g, to_field](int x, int y) { return to_field[g.index(x, y)]; }, rho, velocity);
}

ib::DiskFluidMoments fluid_moments_in_disk(const Grid& g, const Vec2& c, double radius,
                                           std::span<const std::uint32_t> slot, std::span<const double> rho,
                                           const ForcedVelocity& u) {
  if (slot.size() != g.cells())
    throw std::invalid_argument("fluid_moments_in_disk: slot has size " + std::to_string(slot.size()) +
                                ", grid has " + std::to_string(g.cells()));
  for (const std::span<const double> a : {u.ux, u.uy, u.fx, u.fy, u.half_over_rho})
    if (a.size() != rho.size())
      throw std::invalid_argument("fluid_moments_in_disk: a velocity field has " + std::to_string(a.size()) +
                                  " entries, rho has " + std::to_string(rho.size()));
  const std::uint32_t* to_field = slot.data();
  const double *ux = u.ux.data(), *uy = u.uy.data(), *fx = u.fx.data(), *fy = u.fy.data();
  const double* h = u.half_over_rho.data();
  // Fused as the compiler contracted the pass this replaces (GCC's default -ffp-contract=fast).
  const auto velocity = [=](std::size_t n, double& vx, double& vy) {
    vx = mul_add(fx[n], h[n], ux[n]);
    vy = mul_add(fy[n], h[n], uy[n]);
  };
  return moments(g, c, radius, [&g, to_field](int x, int y) { return to_field[g.index(x, y)]; }, rho, velocity);
}

}  // namespace ibdem::coupling
