#include "solver/coupling/internal_momentum.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "solver/core/mul_add.hpp"

namespace ibdem::coupling {

namespace {

// Work arrays of one evaluation, kept per thread so that a step allocates nothing.
struct Scratch {
  std::vector<double> dx;               // corner column - centre
  std::vector<char> in;                 // corner inside the disk, every row of corners
  std::vector<char> need;               // corner of a cut cell
  std::vector<double> phi;              // level set of ib::cell_solid_fraction at the corners needed
  std::vector<std::array<int, 2>> run;  // per row of cells: the run of cells inside, or {-1, -1} (no row)
};

// The sums of fluid_moments_in_disk with the field entry of node (x, y) given by entry(x, y) and
// the velocity of entry n by velocity(n, u, v).  A corner is inside when dx^2 + dy^2 < R^2, dx,
// dy its offsets from the centre; each corner is tested once, not once per cell around it.  A cell
// with corners on both sides is cut: its fraction is ib::cell_solid_fraction's, with the level set
// phi = |corner - centre| - R of each of its corners evaluated once (neighbouring cut cells share
// corners) and before the sums, so that no library call interrupts them.  The cells of a row are
// summed in order of x: the cut cells before the run of cells with all four corners inside
// (alpha = 1; the disk is convex, so they are one run), the run in a loop without tests, then the
// cut cells after it.  The products and sums are fused where the compiler fused them in the
// per-cell version this replaces (GCC's default -ffp-contract=fast), written out so that the bits
// do not hang on its choice.
// The cells of the disk's bounding box [i0, i0 + cells) x [j0, j0 + rows): corners inside, the
// run of inside cells of each row and the level set at the corners of the cut cells, in s.
struct Box {
  int i0, j0, w, rows, cells;  // w = cells + 1 corners a row
  int a0, a1;                  // the cells that exist along x (a walled x cuts the box)
};

Box cut_cells(const Grid& g, const Vec2& c, double radius, Scratch& s) {
  const double cx = c.x(), cy = c.y(), r2 = radius * radius;
  const int i0 = static_cast<int>(std::floor(cx - radius)), i1 = static_cast<int>(std::floor(cx + radius));
  const int j0 = static_cast<int>(std::floor(cy - radius)), j1 = static_cast<int>(std::floor(cy + radius));
  const int w = i1 - i0 + 2, rows = j1 - j0 + 1, cells = i1 - i0 + 1;  // corners per row, rows of cells
  const std::size_t corners = static_cast<std::size_t>(w) * (rows + 1);
  s.dx.resize(static_cast<std::size_t>(w));
  for (int i = i0; i <= i1 + 1; ++i) s.dx[i - i0] = i - cx;
  s.in.resize(corners);
  for (int k = 0; k <= rows; ++k) {
    const double dy = j0 + k - cy, dy2 = dy * dy;
    char* in = s.in.data() + static_cast<std::size_t>(k) * w;
    for (int a = 0; a < w; ++a) in[a] = mul_add(s.dx[a], s.dx[a], dy2) < r2;
  }
  // The cells a in [a0, a1) of a row that exist (inside the domain along a walled x).
  const int a0 = g.periodic_x ? 0 : std::clamp(-i0, 0, cells);
  const int a1 = g.periodic_x ? cells : std::clamp(g.nx - i0, a0, cells);
  // Per row: the run [r0, r1) of cells with four corners inside, within [a0, a1), and the corners
  // of the cut cells around it.
  s.run.resize(static_cast<std::size_t>(rows));
  s.need.assign(corners, 0);
  for (int k = 0; k < rows; ++k) {
    const int j = j0 + k;
    if (!g.periodic_y && (j < 0 || j >= g.ny)) {
      s.run[k] = {-1, -1};
      continue;
    }
    const char* lo = s.in.data() + static_cast<std::size_t>(k) * w;
    const char* hi = lo + w;
    const auto full = [lo, hi](int a) { return (lo[a] & lo[a + 1] & hi[a] & hi[a + 1]) != 0; };
    int r0 = a0;
    while (r0 < a1 && !full(r0)) ++r0;
    int r1 = r0;
    while (r1 < a1 && full(r1)) ++r1;
    s.run[k] = {r0, r1};
    char* need = s.need.data() + static_cast<std::size_t>(k) * w;
    const auto mark = [&](int a) {
      if (lo[a] + lo[a + 1] + hi[a] + hi[a + 1] == 0) return;
      need[a] = need[a + 1] = need[a + w] = need[a + 1 + w] = 1;
    };
    for (int a = a0; a < r0; ++a) mark(a);
    for (int a = r1; a < a1; ++a) mark(a);
  }
  s.phi.resize(corners);
  for (std::size_t k = 0; k < corners; ++k)
    if (s.need[k]) {
      const int i = i0 + static_cast<int>(k % w), j = j0 + static_cast<int>(k / w);
      s.phi[k] = std::hypot(i - cx, j - cy) - radius;
    }
  return {i0, j0, w, rows, cells, a0, a1};
}

template <class Entry, class Velocity>
ib::DiskFluidMoments moments(const Grid& g, const Vec2& c, double radius, Entry&& entry,
                             std::span<const double> rho, Velocity&& velocity) {
  thread_local Scratch s;
  const double cx = c.x(), cy = c.y();
  const auto [i0, j0, w, rows, cells, a0, a1] = cut_cells(g, c, radius, s);
  double volume = 0.0, px = 0.0, py = 0.0, l = 0.0;
  // Cell (i, j) with alpha given, its node at entry n.
  auto add = [&](int i, int j, double alpha, std::size_t n) {
    const double wr = alpha * rho[n];
    double u, v;
    velocity(n, u, v);
    const double arm_x = i + 0.5 - cx, arm_y = j + 0.5 - cy;
    volume += alpha;
    px = mul_add(wr, u, px);
    py = mul_add(wr, v, py);
    l = mul_add(wr, mul_add(arm_x, v, -(arm_y * u)), l);  // wr (arm x u)
  };
  for (int k = 0; k < rows; ++k) {
    const auto [r0, r1] = s.run[k];
    if (r0 < 0) continue;
    const int j = j0 + k, jw = ((j % g.ny) + g.ny) % g.ny;
    const char* lo = s.in.data() + static_cast<std::size_t>(k) * w;
    const char* hi = lo + w;
    const double* phi_lo = s.phi.data() + static_cast<std::size_t>(k) * w;
    auto wrapped = [&](int a) { const int i = i0 + a; return i >= 0 && i < g.nx ? i : ((i % g.nx) + g.nx) % g.nx; };
    auto cut_cell = [&](int a) {
      if (lo[a] + lo[a + 1] + hi[a] + hi[a + 1] == 0) return;
      // ib::cell_solid_fraction's terms in its order: corners (a, j), (a + 1, j), then j + 1.
      double inside = 0.0, total = 0.0;
      for (const double phi : {phi_lo[a], phi_lo[a + 1], phi_lo[a + w], phi_lo[a + 1 + w]}) {
        if (phi < 0.0) inside -= phi;
        total += std::abs(phi);
      }
      const double alpha = total > 0.0 ? inside / total : 0.0;
      if (alpha > 0.0) add(i0 + a, j, alpha, entry(wrapped(a), jw));
    };
    for (int a = a0; a < r0; ++a) cut_cell(a);
    for (int a = r0, iw = r0 < r1 ? wrapped(r0) : 0; a < r1; ++a, iw = iw + 1 == g.nx ? 0 : iw + 1)
      add(i0 + a, j, 1.0, entry(iw, jw));
    for (int a = r1; a < a1; ++a) cut_cell(a);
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
