#include "verification/run/sphere_patch.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>

#include "solver/core/parallel.hpp"

namespace ibdem {

void Patch::build(const Ball& ball, ib::Kernel kernel) { build(std::span<const Ball>(&ball, 1), kernel); }

// The nodes along each axis that the ball's patch can reach (wrapped, none beyond a wall) and
// their distances |node position - centre| (the minimum image); plane_of[z] the entry of plane
// z in axis[2], or -1.
void Patch::axes_of(const Ball& ball, double half_side, BallAxes& ax) const {
  const Vec3& centre = ball.centre;
  const int n[3] = {grid.nx, grid.ny, grid.nz};
  const bool periodic[3] = {grid.periodic_x, grid.periodic_y, grid.periodic_z};
  ax.largest = 0.0;
  for (const double r : ball.shells) ax.largest = std::max(ax.largest, r);
  const double outer = std::max(ax.largest + half_side * std::sqrt(3.0), ball.cover) + 1.0;
  for (int a = 0; a < 3; ++a) {
    ax.axis[a].clear(), ax.offset[a].clear();
    int lo = static_cast<int>(std::floor(centre[a] - outer)), hi = static_cast<int>(std::ceil(centre[a] + outer));
    if (!periodic[a]) lo = std::max(lo, 0), hi = std::min(hi, n[a] - 1);  // walls: no nodes beyond them
    std::vector<char> seen(n[a], 0);
    for (int j = lo; j <= hi; ++j) {
      const int w = ((j % n[a]) + n[a]) % n[a];
      if (seen[w]) continue;
      seen[w] = 1;
      ax.axis[a].push_back(w);
      double d = Grid::node_position(w) - centre[a];
      if (periodic[a]) d -= n[a] * std::round(d / n[a]);
      ax.offset[a].push_back(std::abs(d));
    }
  }
  ax.plane_of.assign(n[2], -1);
  for (std::size_t k = 0; k < ax.axis[2].size(); ++k) ax.plane_of[ax.axis[2][k]] = static_cast<int>(k);
}

// Marks the ball's nodes of plane k of its axes `taken` in slot and widens the x span of every
// row it takes a node of (new rows appended to `rows`).  A node at v from the centre is in the
// stencil of a marker on the shell of radius r only if the cube of half side n/2 about it meets
// that sphere: |v - n/2| <= r <= |v + n/2| with the components' magnitudes moved towards and away
// from the centre (clipped at 0), compared squared.
void Patch::add_plane(const Ball& ball, const BallAxes& ax, std::size_t k, double half_side,
                      std::vector<std::size_t>& rows) {
  constexpr std::uint32_t taken = none - 1;
  const auto sq = [](double v) { return v * v; };
  const double cover2 = sq(ball.cover);
  for (std::size_t j = 0; j < ax.axis[1].size(); ++j) {
    const std::size_t row = static_cast<std::size_t>(ax.axis[1][j]) + static_cast<std::size_t>(grid.ny) * ax.axis[2][k];
    const double oy = ax.offset[1][j], oz = ax.offset[2][k];
    const double near_yz = sq(std::max(oy - half_side, 0.0)) + sq(std::max(oz - half_side, 0.0));
    const double far_yz = sq(oy + half_side) + sq(oz + half_side), d_yz = oy * oy + oz * oz;
    // A row whose nearest point to the centre is beyond every shell and the cover has none.
    if (near_yz > sq(ax.largest) && d_yz > cover2) continue;
    RowSpan& span = spans_[row];
    for (std::size_t i = 0; i < ax.axis[0].size(); ++i) {
      const double ox = ax.offset[0][i];
      const double nearest = near_yz + sq(std::max(ox - half_side, 0.0)), farthest = far_yz + sq(ox + half_side);
      bool take = d_yz + ox * ox <= cover2;
      for (const double r : ball.shells) take = take || (nearest <= r * r && r * r <= farthest);
      const std::size_t node = row * static_cast<std::size_t>(grid.nx) + static_cast<std::size_t>(ax.axis[0][i]);
      if (!take || slot[node] != none) continue;
      slot[node] = taken;
      if (span.lo > span.hi) rows.push_back(row);
      span.lo = std::min(span.lo, ax.axis[0][i]), span.hi = std::max(span.hi, ax.axis[0][i]);
    }
  }
}

void Patch::build(std::span<const Ball> balls, ib::Kernel kernel) {
  for (const Run& r : runs)
    for (int i = 0; i < r.count; ++i) slot[grid.index(r.x0 + i, r.y, r.z)] = none;
  runs.clear();
  rows_.clear();
  spans_.resize(static_cast<std::size_t>(grid.ny) * grid.nz);
  size = 0;
  // A stencil node is within n/2 of its marker along every axis; the markers lie on their shells
  // to rounding, which the margin takes.
  const double half_side = ib::half_width(kernel) + 1e-6;
  axes_.resize(balls.size());
  std::size_t work = 0;
  for (std::size_t b = 0; b < balls.size(); ++b) {
    axes_of(balls[b], half_side, axes_[b]);
    work += axes_[b].axis[0].size() * axes_[b].axis[1].size() * axes_[b].axis[2].size();
  }
  // Plane by plane, each plane's rows (slots and spans) by one thread: the union of the balls'
  // nodes whichever thread takes them.
#pragma omp parallel if (work >= static_cast<std::size_t>(parallel_min_nodes))
  {
    std::vector<std::size_t> mine;
#pragma omp for schedule(static)
    for (int z = 0; z < grid.nz; ++z)
      for (std::size_t b = 0; b < balls.size(); ++b)
        if (const int k = axes_[b].plane_of[z]; k >= 0) add_plane(balls[b], axes_[b], k, half_side, mine);
#pragma omp critical(ibdem_patch_rows)
    rows_.insert(rows_.end(), mine.begin(), mine.end());
  }
  runs_from_spans();
}

// The nodes row by row in the grid's order (rows ascending, x ascending in each), so the patch's
// entries are in lattice order however the balls overlap or wrap.
void Patch::runs_from_spans() {
  std::sort(rows_.begin(), rows_.end());
  for (const std::size_t row : rows_) {
    RowSpan& span = spans_[row];
    const int y = static_cast<int>(row % grid.ny), z = static_cast<int>(row / grid.ny);
    const std::size_t first = grid.index(0, y, z);
    bool open = false;  // a run goes on while the next node of the row is taken too
    for (int x = span.lo; x <= span.hi; ++x) {
      std::uint32_t& s = slot[first + x];
      if (s == none) {
        open = false;
        continue;
      }
      if (!open) runs.push_back({y, z, x, 0, size});
      open = true;
      ++runs.back().count;
      s = static_cast<std::uint32_t>(size++);
    }
    span = RowSpan{};
  }
  rho.resize(size);
  // hand_force leaves f zero; only a force not handed over needs clearing.
  for (int a = 0; a < 3; ++a) {
    u[a].resize(size);
    if (f_zero_) f[a].resize(size, 0.0);
    else f[a].assign(size, 0.0);
  }
  f_zero_ = true;
}

namespace {

// Density and unforced velocity of entries [i0, i1) of a run, f_q of entry i from population(q, i).
template <class Population>
void run_moments(int i0, int i1, Population population, const Vec3& body, double* rho, double* const* u) {
  using S = lbm::D3Q19;
#pragma omp simd
  for (int i = i0; i < i1; ++i) {
    double r = 0.0, jx = 0.0, jy = 0.0, jz = 0.0;
    for (int q = 0; q < S::Q; ++q) {
      const double fq = population(q, i);
      r += fq;
      jx += S::e[q][0] * fq;
      jy += S::e[q][1] * fq;
      jz += S::e[q][2] * fq;
    }
    rho[i] = r;
    u[0][i] = (jx + 0.5 * body.x()) / r;
    u[1][i] = (jy + 0.5 * body.y()) / r;
    u[2][i] = (jz + 0.5 * body.z()) / r;
  }
}

// Density and unforced velocity of nodes x0 .. x0 + count - 1 of row (y, z) of `lat`: the
// populations from the lattice's row pointers where it gives them, one by one elsewhere.
void row_moments(const lbm::Lattice3& lat, int x0, int y, int z, int count, const Vec3& body, double* rho,
                 double* const* u) {
  using S = lbm::D3Q19;
  const double* src[S::Q];
  const auto [lo, hi] = lat.row_sources(y + lat.grid().ny * z, src);
  const int a0 = std::clamp(lo - x0, 0, count), a1 = std::clamp(hi + 1 - x0, a0, count);
  const auto by_row = [&src, x0](int q, int i) { return src[q][x0 + i]; };
  const auto by_node = [&lat, x0, y, z](int q, int i) { return lat.population(q, x0 + i, y, z); };
  run_moments(0, a0, by_node, body, rho, u);
  run_moments(a0, a1, by_row, body, rho, u);
  run_moments(a1, count, by_node, body, rho, u);
}

// Asks the caches for the populations of nodes x0 .. x0 + count - 1 of row (y, z): the runs are
// short rows scattered over a lattice far larger than the caches, so each of a run's 19 rows of
// populations is a few lines fetched from memory; asked for a few runs ahead, they come in
// together instead of one after the other.
void prefetch_row(const lbm::Lattice3& lat, int x0, int y, int z, int count) {
  using S = lbm::D3Q19;
  const double* src[S::Q];
  const auto [lo, hi] = lat.row_sources(y + lat.grid().ny * z, src);
  const int a = std::max(x0, lo), b = std::min(x0 + count - 1, hi);
  if (a > b) return;
  constexpr int per_line = 64 / sizeof(double);
  for (int q = 0; q < S::Q; ++q)
    for (int x = a; x <= b + per_line - 1; x += per_line) __builtin_prefetch(src[q] + std::min(x, b), 0, 3);
}

}  // namespace

// Run by run (runs are independent: the threads change no bit).
void Patch::read_moments(const lbm::Lattice3& lat) {
  const Vec3 body = lat.body_force_density();
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(runs.size());
  constexpr std::ptrdiff_t ahead = 2;  // runs (1 to 16 measured the same)
#pragma omp parallel for schedule(static) if (size >= 4096)
  for (std::ptrdiff_t k = 0; k < count; ++k) {
    if (k + ahead < count) {
      const Run& n = runs[k + ahead];
      prefetch_row(lat, n.x0, n.y, n.z, n.count);
    }
    const Run& r = runs[k];
    double* uu[3] = {&u[0][r.first], &u[1][r.first], &u[2][r.first]};
    row_moments(lat, r.x0, r.y, r.z, r.count, body, &rho[r.first], uu);
  }
}

void Patch::read_moments(const parallel::BlockLattice<lbm::Lattice3>& blocks) {
  const lbm::Lattice3& block = blocks.block();
  const Vec3 body = block.body_force_density();
  const auto extent = [this](std::size_t k) {
    const Run& r = runs[k];
    return parallel::RunExtent{r.y, r.z, r.x0, r.x0 + r.count - 1, r.first};
  };
  const auto compute = [&block, &body](int ly, int lz, int lx0, int width, double* out) {
    double* uu[3] = {out + width, out + 2 * width, out + 3 * width};
    row_moments(block, lx0, ly, lz, width, body, out, uu);
  };
  const auto store = [this](std::size_t e, int width, const double* m) {
    std::copy(m, m + width, rho.begin() + static_cast<std::ptrdiff_t>(e));
    for (int a = 0; a < 3; ++a)
      std::copy(m + (a + 1) * width, m + (a + 2) * width, u[a].begin() + static_cast<std::ptrdiff_t>(e));
  };
  parallel::all_gather_runs(blocks, runs.size(), 4, extent, compute, store, buffers_);
}

ib::ForcingResult Patch::force(ib::DirectForcing& forcing, const ib::Markers& markers) {
  f_zero_ = false;
  const std::span<const double> uu[3] = {u[0], u[1], u[2]};
  const std::span<double> ff[3] = {f[0], f[1], f[2]};
  return forcing.apply(markers, slot, rho, uu, ff);
}

// Each thread whole rows (a row's force and forced range are its own), each run zeroed after it
// is handed over.
void Patch::hand_force(lbm::Lattice3& lat) {
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(runs.size());
  const auto hand = [&](std::ptrdiff_t k0, std::ptrdiff_t k1) {
    for (std::ptrdiff_t k = k0; k < k1; ++k) {
      const Run& r = runs[k];
      const std::array<const double*, 3> fr = {&f[0][r.first], &f[1][r.first], &f[2][r.first]};
      lat.add_force_density_run(r.y + grid.ny * r.z, r.x0, r.count, fr);
      for (auto& fa : f) std::fill_n(fa.begin() + static_cast<std::ptrdiff_t>(r.first), r.count, 0.0);
    }
  };
  f_zero_ = true;
  if (size < static_cast<std::size_t>(parallel_min_nodes)) return hand(0, count);
#pragma omp parallel
  {
    const auto [k0, k1] = thread_share_of_groups(
        count, [this](std::ptrdiff_t k) { return runs[k].y == runs[k - 1].y && runs[k].z == runs[k - 1].z; });
    hand(k0, k1);
  }
}

CellSphere cell_sphere(const CaseSpec& c, const LatticeUnits& u) {
  CellSphere s;
  s.particle = &c.particles.at(0);
  s.radius = s.particle->diameter / 2;
  s.cell = c.domain.width;
  s.fraction = 4.0 * std::numbers::pi * s.radius * s.radius * s.radius / (3.0 * s.cell * s.cell * s.cell);
  s.centre_lu = Vec3(u.length_to_lu(s.particle->position.x()), u.length_to_lu(s.particle->position.y()),
                     u.length_to_lu(s.particle->position_z));
  return s;
}

double plane_flux(const lbm::Lattice3& lat, int axis, const Vec3& centre) {
  const Grid& g = lat.grid();
  const int n[3] = {g.nx, g.ny, g.nz};
  const int plane = static_cast<int>(std::lround(centre[axis] - 0.5 + 0.5 * n[axis])) % n[axis];
  const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
  double q = 0.0;
  for (int j = 0; j < n[a2]; ++j)
    for (int i = 0; i < n[a1]; ++i) {
      int x[3];
      x[axis] = plane, x[a1] = i, x[a2] = j;
      q += lat.velocity(x[0], x[1], x[2])[axis];
    }
  return q / (static_cast<double>(n[a1]) * n[a2]);
}

}  // namespace ibdem
