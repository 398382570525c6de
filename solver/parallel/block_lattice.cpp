#include "solver/parallel/block_lattice.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>

#include "solver/parallel/communicator.hpp"

namespace ibdem::parallel {

namespace {


void set_side(lbm::BoundarySpec& s, lbm::Side side, lbm::BoundaryKind k) {
  switch (side) {
    case lbm::Side::left: s.left = k; return;
    case lbm::Side::right: s.right = k; return;
    case lbm::Side::bottom: s.bottom = k; return;
    case lbm::Side::top: s.top = k; return;
    case lbm::Side::back: s.back = k; return;
    case lbm::Side::front: s.front = k; return;
  }
}

lbm::Side side_of(int axis, int high) { return static_cast<lbm::Side>(2 * axis + high); }

// Index of node n on the face of a side normal to `axis` (lattice.hpp's set_inlet_velocity: the
// lower of the two other axes fastest).
template <int D>
std::size_t face_index(int axis, const std::array<int, 3>& n, const std::array<int, 3>& size) {
  if constexpr (D == 2) return static_cast<std::size_t>(n[1 - axis]);
  const int a = axis == 0 ? 1 : 0, b = axis == 2 ? 1 : 2;
  return static_cast<std::size_t>(n[a]) + static_cast<std::size_t>(size[a]) * static_cast<std::size_t>(n[b]);
}

// Messages of the halo exchange: the halo travelling towards the high side of axis a (from a
// block's high side to its neighbour's low one) is tag 2a + 1, towards the low side 2a.
int tag(int axis, int towards_high) { return 2 * axis + towards_high; }
constexpr int gather_tag = 64;

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

}  // namespace

Grid block_grid(const Grid& whole, const Decomposition& d, int rank, std::array<int, 3>& below,
                std::array<int, 3>& above) {
  const auto n = grid_sizes(whole);
  const auto p = grid_periodic(whole);
  const auto b = d.coordinates(rank);
  std::array<int, 3> local = n;
  std::array<bool, 3> wraps = p;
  for (int a = 0; a < 3; ++a) {
    below[a] = above[a] = 0;
    if (d.blocks[a] == 1) continue;
    below[a] = (b[a] > 0 || p[a]) ? halo : 0;
    above[a] = (b[a] < d.blocks[a] - 1 || p[a]) ? halo : 0;
    local[a] = d.extent(a, b[a]) + below[a] + above[a];
    wraps[a] = false;
  }
  return Grid::box(local[0], local[1], local[2], wraps[0], wraps[1], wraps[2]);
}

template <class L>
std::size_t BlockLattice<L>::Box::nodes() const {
  std::size_t n = 1;
  for (int a = 0; a < 3; ++a) n *= static_cast<std::size_t>(std::max(0, hi[a] - lo[a]));
  return n;
}

template <class L>
typename BlockLattice<L>::Box BlockLattice<L>::Box::intersection(const Box& o) const {
  Box b;
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = std::max(lo[a], o.lo[a]);
    b.hi[a] = std::max(b.lo[a], std::min(hi[a], o.hi[a]));
  }
  return b;
}

namespace {

// The block's lattice with the whole one's set-up: walls on the halo sides.
template <class L>
L make_block(const L& whole, const Decomposition& d, int rank, std::array<int, 3>& below, std::array<int, 3>& above) {
  const Grid g = block_grid(whole.grid(), d, rank, below, above);
  lbm::BoundarySpec sides = whole.sides();
  for (int a = 0; a < L::D; ++a) {
    if (below[a] > 0) set_side(sides, side_of(a, 0), lbm::BoundaryKind::wall);
    if (above[a] > 0) set_side(sides, side_of(a, 1), lbm::BoundaryKind::wall);
  }
  L block(g, whole.tau(), sides, whole.collision());
  block.set_kernel(whole.kernel());
  block.set_body_force_density(whole.body_force_density());
  return block;
}

}  // namespace

template <class L>
BlockLattice<L>::BlockLattice(const L& whole, const Decomposition& d, int rank)
    : d_(d),
      whole_size_(grid_sizes(whole.grid())),
      rank_(rank),
      coords_(d.coordinates(rank)),
      block_(make_block(whole, d, rank, below_, above_)) {
  const auto p = grid_periodic(whole.grid());
  for (int a = 0; a < 3; ++a) {
    origin_[a] = d.start(a, coords_[a]);
    if (d.blocks[a] == 1) continue;
    auto nb = coords_;
    nb[a] = coords_[a] - 1;
    if (nb[a] >= 0 || p[a]) low_rank_[a] = d.rank_of({(nb[0] + d.blocks[0]) % d.blocks[0], (nb[1] + d.blocks[1]) % d.blocks[1], (nb[2] + d.blocks[2]) % d.blocks[2]});
    nb[a] = coords_[a] + 1;
    if (nb[a] < d.blocks[a] || p[a]) high_rank_[a] = d.rank_of({nb[0] % d.blocks[0], nb[1] % d.blocks[1], nb[2] % d.blocks[2]});
  }
  // The stored slots of every node of the block (halo included), in the whole lattice's layout.
  // In the swapped one a node's slots hold what its last step sent (lattice.hpp), right for every
  // node but those of the outer halo layer whose links cross the block's walls, which the next
  // step leaves behind in the outer layer, as it leaves any error there (see the header).
  const Grid& g = block_.grid();
  const double* from = whole.stored_populations();
  double* to = block_.stored_populations();
  for (int z = 0; z < g.nz; ++z)
    for (int y = 0; y < g.ny; ++y)
      for (int x = 0; x < g.nx; ++x) {
        const auto w = whole_node(x, y, z);
        const std::size_t c = g.index(x, y, z), wc = whole.grid().index(w[0], w[1], w[2]);
        for (int q = 0; q < Q; ++q) to[block_.pop_index(q, c)] = from[whole.pop_index(q, wc)];
      }
  block_.set_stored_layout(whole.swapped());
  copy_boundary_values(whole);
  for (int a = 0; a < D; ++a)
    for (int s = 0; s < 2; ++s) {
      const int nb = s ? high_rank_[a] : low_rank_[a];
      if (nb < 0) continue;
      halo_values_ += Q * halo_box(a, s, false).nodes();
      ++halo_messages_;
    }
}

template <class L>
void BlockLattice<L>::copy_boundary_values(const L& whole) {
  const Grid& g = block_.grid();
  const auto local = grid_sizes(g), n = whole_size_;
  for (int s = 0; s < 2 * D; ++s) {
    const auto side = static_cast<lbm::Side>(s);
    if (block_.sides().of(side) == lbm::BoundaryKind::pressure_outlet)
      block_.set_outlet_density(side, whole.outlet_density(side));
    if (block_.sides().of(side) != lbm::BoundaryKind::velocity_inlet) continue;
    const int axis = s / 2;
    std::array<std::vector<double>, D> u;
    for (auto& c : u) c.assign(block_.inlet_velocity(side)[0].size(), 0.0);
    // One node per face position: the layer l[axis] = 0 of the block.
    const std::array<int, 3> end{axis == 0 ? 1 : g.nx, axis == 1 ? 1 : g.ny, axis == 2 ? 1 : g.nz};
    for (int z = 0; z < end[2]; ++z)
      for (int y = 0; y < end[1]; ++y)
        for (int x = 0; x < end[0]; ++x) {
          const std::array<int, 3> l{x, y, z};
          const auto w = whole_node(x, y, z);
          const std::size_t i = face_index<D>(axis, l, local), j = face_index<D>(axis, w, n);
          for (int c = 0; c < D; ++c) u[c][i] = whole.inlet_velocity(side)[c][j];
        }
    block_.set_inlet_velocity(side, u);
  }
}

template <class L>
void BlockLattice<L>::pack(const Box& b, std::vector<double>& out) const {
  out.resize(Q * b.nodes());
  const double* f = block_.stored_populations();
  const Grid& g = block_.grid();
  std::size_t k = 0;
  for (int q = 0; q < Q; ++q)
    for (int z = b.lo[2]; z < b.hi[2]; ++z)
      for (int y = b.lo[1]; y < b.hi[1]; ++y)
        for (int x = b.lo[0]; x < b.hi[0]; ++x) out[k++] = f[block_.pop_index(q, g.index(x, y, z))];
}

template <class L>
void BlockLattice<L>::unpack(const Box& b, const std::vector<double>& in) {
  double* f = block_.stored_populations();
  const Grid& g = block_.grid();
  std::size_t k = 0;
  for (int q = 0; q < Q; ++q)
    for (int z = b.lo[2]; z < b.hi[2]; ++z)
      for (int y = b.lo[1]; y < b.hi[1]; ++y)
        for (int x = b.lo[0]; x < b.hi[0]; ++x) f[block_.pop_index(q, g.index(x, y, z))] = in[k++];
}

template <class L>
typename BlockLattice<L>::Box BlockLattice<L>::halo_box(int a, int s, bool into) const {
  const auto local = grid_sizes(block_.grid());
  Box b;
  for (int c = 0; c < 3; ++c) b.hi[c] = local[c];
  if (into) {
    b.lo[a] = s ? local[a] - above_[a] : 0;
    b.hi[a] = s ? local[a] : below_[a];
  } else {
    b.lo[a] = s ? local[a] - above_[a] - halo : below_[a];
    b.hi[a] = b.lo[a] + halo;
  }
  return b;
}

template <class L>
void BlockLattice<L>::post_axis(int a, Exchange& ex) {
  for (int s = 0; s < 2; ++s) {
    const int nb = s ? high_rank_[a] : low_rank_[a];
    if (nb < 0) continue;
    in_[a][s].resize(Q * halo_box(a, s, true).nodes());
    ex.receive(nb, tag(a, 1 - s), in_[a][s].data(), in_[a][s].size());
    pack(halo_box(a, s, false), out_[a][s]);
    ex.send(nb, tag(a, s), out_[a][s].data(), out_[a][s].size());
  }
}

template <class L>
void BlockLattice<L>::unpack_axis(int a) {
  for (int s = 0; s < 2; ++s)
    if ((s ? high_rank_[a] : low_rank_[a]) >= 0) unpack(halo_box(a, s, true), in_[a][s]);
}

template <class L>
void BlockLattice<L>::exchange(int axes) {
  if (block_.swapped()) throw std::logic_error("BlockLattice: a halo exchange in the swapped layout");
  for (int a = 0; a < axes; ++a) {
    if (d_.blocks[a] == 1) continue;
    Exchange ex;
    post_axis(a, ex);
    ex.wait();
    unpack_axis(a);
  }
}

template <class L>
void BlockLattice<L>::step() {
  // Before every step from the natural layout (in place), every second step (two lattices).
  const bool due = block_.kernel() == lbm::StepKernel::in_place ? !block_.swapped() : steps_ % 2 == 0;
  int last = -1;  // the last cut axis
  for (int a = 0; a < D; ++a)
    if (d_.blocks[a] > 1) last = a;
  const auto t0 = Clock::now();
  if (!due || last < 0) {
    block_.step();
  } else if (!overlap_ || last == 0) {
    // Rows along x are cut: none is free of halo.
    exchange(D);
    timings_.exchange += seconds(t0, Clock::now());
    block_.step();
  } else {
    // The axes before the last one's halo first (their slabs carry the corners), then the last
    // one's in flight while the rows without its halo are stepped.
    exchange(last);
    Exchange ex;
    post_axis(last, ex);
    timings_.exchange += seconds(t0, Clock::now());
    const Grid& g = block_.grid();
    int y0 = 0, y1 = g.ny, z0 = 0, z1 = g.nz;
    if (last == 1) y0 = below_[1], y1 = g.ny - above_[1];
    else z0 = below_[2], z1 = g.nz - above_[2];
    block_.step_split(y0, y1, z0, z1, [&] {
      const auto w0 = Clock::now();
      ex.wait();
      const auto w1 = Clock::now();
      unpack_axis(last);
      timings_.halo_wait += seconds(w0, w1);
      timings_.exchange += seconds(w0, Clock::now());
    }, [&] { ex.test(); }, progress_chunks);
  }
  if (due && last >= 0) ++timings_.exchanges;
  timings_.step_total += seconds(t0, Clock::now());
  timings_.step = timings_.step_total - timings_.exchange;
  ++steps_;
}

template <class L>
std::array<int, 3> BlockLattice<L>::whole_node(int x, int y, int z) const {
  std::array<int, 3> w{x, y, z};
  for (int a = 0; a < 3; ++a) w[a] = (origin_[a] - below_[a] + w[a] + whole_size_[a]) % whole_size_[a];
  return w;
}

template <class L>
int BlockLattice<L>::local_coordinate(int axis, int whole) const {
  const int n = whole_size_[axis];
  const int l = ((whole - (origin_[axis] - below_[axis])) % n + n) % n;
  const int extent = d_.blocks[axis] == 1 ? n : d_.extent(axis, coords_[axis]) + below_[axis] + above_[axis];
  return l < extent ? l : -1;
}

template <class L>
bool BlockLattice<L>::owns(int x, int y, int z) const {
  const std::array<int, 3> w{x, y, z};
  for (int a = 0; a < 3; ++a)
    if (w[a] < origin_[a] || w[a] >= origin_[a] + d_.extent(a, coords_[a])) return false;
  return true;
}

template <class L>
void BlockLattice<L>::copy_force_field(const L& whole) {
  block_.clear_force_density();
  const Grid& g = block_.grid();
  const Grid& wg = whole.grid();
  const int n = whole_size_[0], base = origin_[0] - below_[0];
  std::array<const double*, D> f;
  for (int z = 0; z < g.nz; ++z)
    for (int y = 0; y < g.ny; ++y) {
      const auto w = whole_node(0, y, z);
      const auto [lo, hi] = whole.forced_range(w[1] + wg.ny * w[2]);
      if (lo > hi) continue;
      // Runs of the block's row whose nodes of the whole row are consecutive and in [lo, hi].
      for (int x = 0; x < g.nx;) {
        const int gx = (base + x + n) % n;
        if (gx < lo || gx > hi) {
          ++x;
          continue;
        }
        const int count = std::min(g.nx - x, hi - gx + 1);
        const std::size_t from = wg.index(gx, w[1], w[2]);
        for (int a = 0; a < D; ++a) f[a] = whole.force_density_data(a) + from;
        block_.add_force_density_span(y + g.ny * z, x, count, f);
        x += count;
      }
    }
}

template <class L>
typename BlockLattice<L>::Box BlockLattice<L>::own_nodes(int r) const {
  const auto b = d_.coordinates(r);
  Box box;
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = d_.start(a, b[a]);
    box.hi[a] = box.lo[a] + d_.extent(a, b[a]);
  }
  return box;
}

template <class L>
void BlockLattice<L>::gather(L& whole) const {
  gather(whole, {0, 0, 0}, whole_size_);
}

template <class L>
void BlockLattice<L>::gather(L& whole, const std::array<int, 3>& lo, const std::array<int, 3>& hi) const {
  Box region;
  region.lo = lo;
  region.hi = hi;
  const auto t0 = Clock::now();
  gather_into(whole, region);
  timings_.gather += seconds(t0, Clock::now());
  ++timings_.gathers;
}

template <class L>
void BlockLattice<L>::gather_into(L& whole, const Box& region) const {
  // The own nodes of this block in the region, in its lattice's coordinates.
  Box mine = own_nodes(rank_).intersection(region);
  for (int a = 0; a < 3; ++a) {
    const int shift = below_[a] - origin_[a];
    mine.lo[a] += shift;
    mine.hi[a] += shift;
  }
  if (rank_ != 0) {
    std::vector<double>& out = gathered_[0];
    pack(mine, out);
    Exchange ex;
    ex.send(0, gather_tag, out.data(), out.size());
    ex.wait();
    return;
  }
  std::vector<std::vector<double>>& in = gathered_;
  in.resize(static_cast<std::size_t>(d_.ranks()));
  Exchange ex;
  for (int r = 1; r < d_.ranks(); ++r) {
    in[r].resize(Q * own_nodes(r).intersection(region).nodes());
    ex.receive(r, gather_tag, in[r].data(), in[r].size());
  }
  pack(mine, in[0]);
  ex.wait();
  double* f = whole.stored_populations();
  const Grid& g = whole.grid();
  for (int r = 0; r < d_.ranks(); ++r) {
    const Box b = own_nodes(r).intersection(region);
    std::size_t k = 0;
    for (int q = 0; q < Q; ++q)
      for (int z = b.lo[2]; z < b.hi[2]; ++z)
        for (int y = b.lo[1]; y < b.hi[1]; ++y)
          for (int x = b.lo[0]; x < b.hi[0]; ++x) f[whole.pop_index(q, g.index(x, y, z))] = in[r][k++];
  }
  whole.set_stored_layout(block_.swapped());
}

template class BlockLattice<lbm::Lattice>;
template class BlockLattice<lbm::Lattice3>;

}  // namespace ibdem::parallel
