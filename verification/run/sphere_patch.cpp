#include "verification/run/sphere_patch.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>

namespace ibdem {

double stencil_reach(ib::Kernel kernel) { return ib::half_width(kernel) * std::sqrt(3.0) + 0.5; }

void Patch::build(const Vec3& centre, const std::vector<double>& shells, double reach, bool inside) {
  const Ball ball{centre, shells};
  build(std::span<const Ball>(&ball, 1), reach, inside);
}

// The ball's nodes not yet taken, appended to nodes_ with the slot `taken` meanwhile.
void Patch::add_ball(const Ball& ball, double reach, bool inside) {
  constexpr std::uint32_t taken = none - 1;
  const Vec3& centre = ball.centre;
  const std::vector<double>& shells = ball.shells;
  const int n[3] = {grid.nx, grid.ny, grid.nz};
  const bool periodic[3] = {grid.periodic_x, grid.periodic_y, grid.periodic_z};
  const double largest = *std::max_element(shells.begin(), shells.end());
  const double outer = largest + reach;
  std::array<std::vector<int>, 3> axis;
  std::array<std::vector<double>, 3> offset;  // node position - centre, the minimum image
  for (int a = 0; a < 3; ++a) {
    int lo = static_cast<int>(std::floor(centre[a] - outer)), hi = static_cast<int>(std::ceil(centre[a] + outer));
    if (!periodic[a]) lo = std::max(lo, 0), hi = std::min(hi, n[a] - 1);  // walls: no nodes beyond them
    std::vector<char> seen(n[a], 0);
    for (int j = lo; j <= hi; ++j) {
      const int w = ((j % n[a]) + n[a]) % n[a];
      if (seen[w]) continue;
      seen[w] = 1;
      axis[a].push_back(w);
      double d = Grid::node_position(w) - centre[a];
      if (periodic[a]) d -= n[a] * std::round(d / n[a]);
      offset[a].push_back(d);
    }
  }
  for (std::size_t k = 0; k < axis[2].size(); ++k)
    for (std::size_t j = 0; j < axis[1].size(); ++j)
      for (std::size_t i = 0; i < axis[0].size(); ++i) {
        const double d = Vec3(offset[0][i], offset[1][j], offset[2][k]).norm();
        const bool near = (inside && d <= largest) ||
                          std::any_of(shells.begin(), shells.end(), [&](double r) { return std::abs(d - r) <= reach; });
        const std::size_t node = grid.index(axis[0][i], axis[1][j], axis[2][k]);
        if (!near || slot[node] != none) continue;
        slot[node] = taken;
        nodes_.push_back(node);
      }
}

void Patch::build(std::span<const Ball> balls, double reach, bool inside) {
  for (const Run& r : runs)
    for (int i = 0; i < r.count; ++i) slot[grid.index(r.x0 + i, r.y, r.z)] = none;
  runs.clear();
  nodes_.clear();
  size = 0;
  for (const Ball& b : balls) add_ball(b, reach, inside);
  if (balls.size() > 1) std::sort(nodes_.begin(), nodes_.end());
  const std::size_t nx = static_cast<std::size_t>(grid.nx), row = nx * static_cast<std::size_t>(grid.ny);
  std::size_t previous = 0;
  for (const std::size_t node : nodes_) {
    const int x = static_cast<int>(node % nx), y = static_cast<int>((node / nx) % grid.ny);
    const int z = static_cast<int>(node / row);
    // A run goes on while the next node is the one after the last in the same row.
    if (runs.empty() || node != previous + 1 || x == 0) runs.push_back({y, z, x, 0, size});
    ++runs.back().count;
    slot[node] = static_cast<std::uint32_t>(size++);
    previous = node;
  }
  rho.resize(size);
  for (int a = 0; a < 3; ++a) u[a].resize(size), f[a].assign(size, 0.0);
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

}  // namespace

// Run by run (runs are independent: the threads change no bit).
void Patch::read_moments(const lbm::Lattice3& lat) {
  const Vec3 body = lat.body_force_density();
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(runs.size());
#pragma omp parallel for schedule(static) if (size >= 4096)
  for (std::ptrdiff_t k = 0; k < count; ++k) {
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
  const std::span<const double> uu[3] = {u[0], u[1], u[2]};
  const std::span<double> ff[3] = {f[0], f[1], f[2]};
  return forcing.apply(markers, slot, rho, uu, ff);
}

void Patch::hand_force(lbm::Lattice3& lat) {
  for (const Run& r : runs) {
    const std::array<const double*, 3> fr = {&f[0][r.first], &f[1][r.first], &f[2][r.first]};
    lat.add_force_density_run(r.y + grid.ny * r.z, r.x0, r.count, fr);
  }
  for (auto& fa : f) std::fill(fa.begin(), fa.end(), 0.0);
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
