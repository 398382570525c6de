#include "solver/ib/direct_forcing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include <omp.h>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#endif

#include "solver/core/mul_add.hpp"
#include "solver/core/parallel.hpp"

namespace ibdem::ib {

DirectForcing::DirectForcing(const Grid& grid, const ForcingOptions& options)
    : grid_(grid), options_(options) {
  if (grid.nx <= 0 || grid.ny <= 0 || grid.nz <= 0) throw std::invalid_argument("DirectForcing: empty grid");
  if (options.iterations < 1)
    throw std::invalid_argument("ib.iterations must be >= 1, got " +
                                std::to_string(options.iterations));
}

namespace {

// u_b = sum_k w_k (u + f_ib / (2 rho)) at the k-th stencil node of each active marker in
// [b0, b0 + lanes), each sum in stencil order, for NN = nodes per marker (0: nn at run time) and
// DIM velocity components; term(e, n, t) gives the DIM components of u + f_ib / (2 rho) at
// stencil entry e, node n.  Four markers are summed side by side: one marker's sum is a chain of
// dependent fused multiply-adds, four of them fill the pipeline.  The products and sums are fused
// as the compiler contracted the one-marker loop this replaces (GCC's default
// -ffp-contract=fast), written out so that the bits do not hang on its choice.
template <int NN, int DIM, class Term>
void corrected_block(const Stencils& s, int nn, const std::uint8_t* active, std::size_t b0, int lanes,
                     Term term, const std::array<double*, DIM>& u_b) {
  constexpr int block = 4;
  if constexpr (NN > 0) nn = NN;
  const std::uint32_t* node = s.node.data() + b0 * nn;
  const double* weight = s.weight.data() + b0 * nn;
  const std::size_t e0 = b0 * nn;
  if (lanes == block) {
    double u[DIM][block] = {};
    for (int k = 0; k < nn; ++k)
      for (int l = 0; l < block; ++l) {
        const int e = l * nn + k;
        double t[DIM];
        term(e0 + e, node[e], t);
        for (int c = 0; c < DIM; ++c) u[c][l] = mul_add(weight[e], t[c], u[c][l]);
      }
    for (int l = 0; l < block; ++l)
      if (active[b0 + l])
        for (int c = 0; c < DIM; ++c) u_b[c][b0 + l] = u[c][l];
    return;
  }
  for (int l = 0; l < lanes; ++l) {
    if (!active[b0 + l]) continue;
    double u[DIM] = {};
    for (int k = 0; k < nn; ++k) {
      const int e = l * nn + k;
      double t[DIM];
      term(e0 + e, node[e], t);
      for (int c = 0; c < DIM; ++c) u[c] = mul_add(weight[e], t[c], u[c]);
    }
    for (int c = 0; c < DIM; ++c) u_b[c][b0 + l] = u[c];
  }
}

// The values that the sums on stencils by rows read: component c at field entry n (at), and for
// rows of four nodes the entries n .. n + 3 at once (at4), the same bits lane by lane.
#if defined(__AVX2__) && defined(__FMA__)
#define IBDEM_ROWS_OF_FOUR 1
using Four = __m256d;
#endif
template <int K>
struct FieldValues {  // the fields themselves
  const double* field[K];
  double at(int c, std::uint32_t n) const { return field[c][n]; }
#ifdef IBDEM_ROWS_OF_FOUR
  Four at4(int c, std::uint32_t n) const { return _mm256_loadu_pd(field[c] + n); }
#endif
};
struct CorrectedValues {  // u + f_ib h, h = 1 / (2 rho), fused
  const double *u[2], *f[2], *h;
  double at(int c, std::uint32_t n) const { return mul_add(f[c][n], h[n], u[c][n]); }
#ifdef IBDEM_ROWS_OF_FOUR
  Four at4(int c, std::uint32_t n) const {
    return _mm256_fmadd_pd(_mm256_loadu_pd(f[c] + n), _mm256_loadu_pd(h + n), _mm256_loadu_pd(u[c] + n));
  }
#endif
};

// The sums over the stencil of a regular marker b on stencils by rows (ib::RowStencils) of
// w value_c(n), w = wx_i wy_j, for K components at once: as sum_i wx_i (sum_j wy_j
// value_c(row_j + i)), each column's sum over the rows in order, fused, then the columns' in
// order, fused.  The N nodes of a row are consecutive field entries, so a row of four goes in one
// vector operation per component.  This is the fast form of the node-by-node sums of the grid's
// stencils (interpolate(), corrected_block): the same products regrouped, so the same sums to
// rounding, not bit for bit.
template <int N, int K, class Values>
void separable_sums(const RowStencils& s, std::size_t b, const Values& v, double (&out)[K]) {
  const std::uint32_t* row = s.row.data() + b * N;
  const double* wx = s.wx.data() + b * N;
  const double* wy = s.wy.data() + b * N;
  double column[K][N] = {};
#ifdef IBDEM_ROWS_OF_FOUR
  if constexpr (N == 4) {
    Four col[K];
    for (int c = 0; c < K; ++c) col[c] = _mm256_setzero_pd();
    for (int j = 0; j < N; ++j) {
      const Four w = _mm256_set1_pd(wy[j]);
      for (int c = 0; c < K; ++c) col[c] = _mm256_fmadd_pd(w, v.at4(c, row[j]), col[c]);
    }
    for (int c = 0; c < K; ++c) _mm256_storeu_pd(column[c], col[c]);
  } else
#endif
  {
    for (int j = 0; j < N; ++j)
      for (int c = 0; c < K; ++c)
        for (int i = 0; i < N; ++i)
          column[c][i] = mul_add(wy[j], v.at(c, row[j] + static_cast<std::uint32_t>(i)), column[c][i]);
  }
  for (int c = 0; c < K; ++c) {
    double acc = 0.0;
    for (int i = 0; i < N; ++i) acc = mul_add(wx[i], column[c][i], acc);
    out[c] = acc;
  }
}

// u_b of corrected_block on stencils by rows, for plane markers (v: the velocity's two
// components): regular markers by separable_sums, the others (a wall or a seam within the
// stencil) node by node in stencil order.
template <int N, class Values>
void corrected_rows(const RowStencils& s, const std::uint8_t* active, std::size_t b0, int lanes, const Values& v,
                    double* ub_x, double* ub_y) {
  for (int l = 0; l < lanes; ++l) {
    const std::size_t b = b0 + l;
    if (!active[b]) continue;
    double u[2] = {};
    if (s.regular(b)) {
      separable_sums<N>(s, b, v, u);
    } else {
      s.for_each_node(b, [&](int, std::uint32_t n, double w) {
        u[0] = mul_add(w, v.at(0, n), u[0]);
        u[1] = mul_add(w, v.at(1, n), u[1]);
      });
    }
    ub_x[b] = u[0], ub_y[b] = u[1];
  }
}

// interpolate() of one marker on stencils by rows: separable_sums for a regular marker, else
// node by node (unfused, as there).
template <int N>
double interpolate_row_marker(const RowStencils& s, std::size_t b, const double* field) {
  if (s.regular(b)) {
    double v[1];
    separable_sums<N>(s, b, FieldValues<1>{{field}}, v);
    return v[0];
  }
  double acc = 0.0;
  s.for_each_node(b, [&](int, std::uint32_t n, double w) { acc = mul_then_add(w, field[n], acc); });
  return acc;
}

template <int N>
void interpolate_rows(const RowStencils& s, const double* field, double* at_markers) {
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(s.markers());
#pragma omp parallel for schedule(static) if (count >= parallel_min_markers)
  for (std::ptrdiff_t i = 0; i < count; ++i)
    at_markers[i] = interpolate_row_marker<N>(s, static_cast<std::size_t>(i), field);
}

// spread() of two components on stencils by rows: f_c += a_c w, markers in order, each node in
// stencil order, components whose a is 0 skipped, as spread_components does; only into the field
// entries [e0, e1), so that threads with disjoint ranges spread at once and every node still
// gets its sums in the markers' order (the same bits on any number of threads).  The n nodes of
// a row are distinct, each gets one fused multiply-add, so a row within the range goes in one
// vector operation with the bits of the node-by-node sums.
template <int N, bool Banded = false>
void spread_rows(const RowStencils& s, std::size_t b0, std::size_t b1, const double* value_x, const double* value_y,
                 const double* ds, double* fx, double* fy, std::uint32_t e0 = 0,
                 std::uint32_t e1 = RowStencils::irregular) {
  const auto node = [&](std::uint32_t n, double w, double ax, double ay) {
    if (Banded && (n < e0 || n >= e1)) return;
    if (ax != 0.0) fx[n] = mul_add(ax, w, fx[n]);
    if (ay != 0.0) fy[n] = mul_add(ay, w, fy[n]);
  };
  for (std::size_t b = b0; b < b1; ++b) {
    const double ax = value_x[b] * ds[b], ay = value_y[b] * ds[b];
    if (ax == 0.0 && ay == 0.0) continue;
    if (!s.regular(b)) {
      s.for_each_node(b, [&](int, std::uint32_t n, double w) { node(n, w, ax, ay); });
      continue;
    }
    const std::uint32_t* row = s.row.data() + b * N;
    const double* wx = s.wx.data() + b * N;
    const double* wy = s.wy.data() + b * N;
    for (int j = 0; j < N; ++j) {
      const std::uint32_t r = row[j];
      if (Banded && (r >= e1 || r + N <= e0)) continue;
      const double wyj = wy[j];
      if (Banded && (r < e0 || r + N > e1)) {
        for (int i = 0; i < N; ++i) node(r + static_cast<std::uint32_t>(i), wx[i] * wyj, ax, ay);
        continue;
      }
      double* px = fx + r;
      double* py = fy + r;
      if (ax != 0.0 && ay != 0.0) {
#pragma omp simd
        for (int i = 0; i < N; ++i) {
          const double w = wx[i] * wyj;
          px[i] = mul_add(ax, w, px[i]);
          py[i] = mul_add(ay, w, py[i]);
        }
      } else if (ax != 0.0) {
#pragma omp simd
        for (int i = 0; i < N; ++i) px[i] = mul_add(ax, wx[i] * wyj, px[i]);
      } else {
#pragma omp simd
        for (int i = 0; i < N; ++i) py[i] = mul_add(ay, wx[i] * wyj, py[i]);
      }
    }
  }
}

void spread_rows(const RowStencils& s, std::size_t b0, std::size_t b1, const double* value_x, const double* value_y,
                 const double* ds, double* fx, double* fy) {
  switch (s.n) {
    case 4: spread_rows<4>(s, b0, b1, value_x, value_y, ds, fx, fy); break;
    case 3: spread_rows<3>(s, b0, b1, value_x, value_y, ds, fx, fy); break;
    default: spread_rows<2>(s, b0, b1, value_x, value_y, ds, fx, fy); break;
  }
}

}  // namespace

// Markers are independent: the threads do not change a bit.
template <int DIM>
void DirectForcing::corrected_velocity(const Markers& m, Fields u, bool unforced) {
  if constexpr (DIM == 2) {
    if (by_rows_) return corrected_velocity_by_rows(m, u, unforced);
  }
  const int nn = stencils_.nodes_per_marker;
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(m.size());
  const std::ptrdiff_t blocks = (count + 3) / 4;
  std::array<const double*, DIM> pu{}, pf{};
  std::array<double*, DIM> ub{};
  for (int c = 0; c < DIM; ++c) pu[c] = u[c].data(), pf[c] = spread_to_[c], ub[c] = u_b_[c].data();
  if (compact_ && !unforced) {
    // Fields of the nodes near the markers only: the terms once per entry, along memory.
    const std::ptrdiff_t nodes = static_cast<std::ptrdiff_t>(u[0].size());
    node_terms_.resize(DIM * u[0].size());
    double* t = node_terms_.data();
    const double* h = node_half_over_rho_.data();
#pragma omp simd
    for (std::ptrdiff_t n = 0; n < nodes; ++n)
      for (int c = 0; c < DIM; ++c) t[DIM * n + c] = mul_add(pf[c][n], h[n], pu[c][n]);
  }
  auto run = [&](auto nodes) {
    constexpr int NN = decltype(nodes)::value;
#pragma omp parallel for schedule(static) if (count >= parallel_min_markers)
    for (std::ptrdiff_t blk = 0; blk < blocks; ++blk) {
      const std::size_t b0 = static_cast<std::size_t>(4 * blk);
      const int lanes = static_cast<int>(std::min<std::ptrdiff_t>(4, count - 4 * blk));
      if (unforced) {
        // Before the first spreading f_ib is zero: u + 0 / (2 rho) is u to the bit (a zero's sign
        // cannot reach a sum that starts from +0), so the sums read u and no terms are formed.
        const auto from_u = [pu](std::size_t, std::uint32_t n, double* out) {
          for (int c = 0; c < DIM; ++c) out[c] = pu[c][n];
        };
        corrected_block<NN, DIM>(stencils_, nn, m.active.data(), b0, lanes, from_u, ub);
      } else if (compact_) {
        // The terms per field entry, interleaved, taken beforehand: one array read instead of five.
        const double* t = node_terms_.data();
        const auto from_terms = [t](std::size_t, std::uint32_t n, double* out) {
          for (int c = 0; c < DIM; ++c) out[c] = t[DIM * static_cast<std::size_t>(n) + c];
        };
        corrected_block<NN, DIM>(stencils_, nn, m.active.data(), b0, lanes, from_terms, ub);
      } else {
        const double* h = half_over_rho_.data();
        const auto per_entry = [=](std::size_t e, std::uint32_t n, double* out) {
          for (int c = 0; c < DIM; ++c) out[c] = mul_add(pf[c][n], h[e], pu[c][n]);
        };
        corrected_block<NN, DIM>(stencils_, nn, m.active.data(), b0, lanes, per_entry, ub);
      }
    }
  };
  // The stencil sizes of the kernels (delta_kernel.hpp) with the loop over nodes unrolled.
  if constexpr (DIM == 2) {
    switch (nn) {
      case 16: run(std::integral_constant<int, 16>{}); break;
      case 9: run(std::integral_constant<int, 9>{}); break;
      case 4: run(std::integral_constant<int, 4>{}); break;
      default: run(std::integral_constant<int, 0>{}); break;
    }
  } else {
    switch (nn) {
      case 64: run(std::integral_constant<int, 64>{}); break;
      case 27: run(std::integral_constant<int, 27>{}); break;
      case 8: run(std::integral_constant<int, 8>{}); break;
      default: run(std::integral_constant<int, 0>{}); break;
    }
  }
}

// corrected_velocity on stencils by rows, u + f_ib / (2 rho) formed at the stencils' nodes.
// Before the first spreading f_ib is zero, and u + 0 / (2 rho) is u to the bit (a zero's sign
// cannot reach a sum that starts from +0), so the first pass reads u itself.
void DirectForcing::corrected_velocity_by_rows(const Markers& m, Fields u, bool unforced) {
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(m.size());
  const std::ptrdiff_t blocks = (count + 3) / 4;
  const double *ux = u[0].data(), *uy = u[1].data();
  const FieldValues<2> from_u{{ux, uy}};
  const CorrectedValues corrected{{ux, uy}, {spread_to_[0], spread_to_[1]}, node_half_over_rho_.data()};
  auto run = [&](auto size) {
    constexpr int N = decltype(size)::value;
#pragma omp parallel for schedule(static) if (count >= parallel_min_markers)
    for (std::ptrdiff_t blk = 0; blk < blocks; ++blk) {
      const std::size_t b0 = static_cast<std::size_t>(4 * blk);
      const int lanes = static_cast<int>(std::min<std::ptrdiff_t>(4, count - 4 * blk));
      if (unforced) corrected_rows<N>(rows_, m.active.data(), b0, lanes, from_u, u_b_[0].data(), u_b_[1].data());
      else corrected_rows<N>(rows_, m.active.data(), b0, lanes, corrected, u_b_[0].data(), u_b_[1].data());
    }
  };
  switch (rows_.n) {
    case 4: run(std::integral_constant<int, 4>{}); break;
    case 3: run(std::integral_constant<int, 3>{}); break;
    default: run(std::integral_constant<int, 2>{}); break;
  }
}

// The single forcing pass (iterations = 1) on stencils by rows, in blocks of four markers along
// the markers: rho_b and u_b (f_ib is still zero, so u^nof itself), dF_b, and its spreading, while
// the markers' fields are in cache; then, once every marker has spread, u_b corrected with the
// whole f_ib for the slip.  The spreading keeps the markers' order and the first sums read
// nothing that spreading writes, so the bits are those of the passes one after the other.
template <int N>
void DirectForcing::single_pass_by_rows(const Markers& m, const double* rho, const double* ux, const double* uy,
                                        ForcingResult& r, std::size_t nodes) {
  const std::size_t count = m.size();
  const std::uint8_t* active = m.active.data();
  double* ub[2] = {u_b_[0].data(), u_b_[1].data()};
  double* mf[2] = {r.marker_fx.data(), r.marker_fy.data()};
  const std::vector<double>* target[2] = {&m.u_target, &m.v_target};
  const FieldValues<2> from_u{{ux, uy}};
  const FieldValues<3> first{{rho, ux, uy}};
  const CorrectedValues corrected{{ux, uy}, {spread_to_[0], spread_to_[1]}, node_half_over_rho_.data()};
  // Markers b0 .. b0 + 3: rho_b, u_b (f_ib is still zero: u^nof itself), dF_b and F_b (zero for
  // inactive markers, as their ds_active); returns how many are active.
  const auto first_sums = [&](std::size_t b0, int lanes) {
    for (std::size_t b = b0; b < b0 + lanes; ++b) {
      if (!active[b]) continue;
      if (rows_.regular(b)) {
        double v[3];
        separable_sums<N>(rows_, b, first, v);
        rho_b_[b] = v[0], ub[0][b] = v[1], ub[1][b] = v[2];
      } else {
        corrected_rows<N>(rows_, active, b, 1, from_u, ub[0], ub[1]);
        rho_b_[b] = interpolate_row_marker<N>(rows_, b, rho);
      }
    }
    int on = 0;
    for (std::size_t b = b0; b < b0 + lanes; ++b) {
      const bool a = active[b] != 0;
      on += a;
      ds_active_[b] = a ? m.ds[b] : 0.0;
      for (int c = 0; c < 2; ++c) {
        df_[c][b] = a ? 2.0 * rho_b_[b] * ((*target[c])[b] - ub[c][b]) : 0.0;  // Eq. 12 with dt = 1
        mf[c][b] = 0.0 + df_[c][b];
      }
    }
    return on;
  };
  const std::ptrdiff_t blocks = static_cast<std::ptrdiff_t>((count + 3) / 4);
  const auto lanes_of = [count](std::ptrdiff_t blk) { return static_cast<int>(std::min<std::size_t>(4, count - 4 * blk)); };
  std::size_t on = 0;
#pragma omp parallel if (static_cast<std::ptrdiff_t>(count) >= parallel_min_markers) reduction(+ : on)
  {
    if (omp_get_num_threads() == 1) {
      // Each block spread while its fields are in cache.
      for (std::ptrdiff_t blk = 0; blk < blocks; ++blk) {
        const std::size_t b0 = static_cast<std::size_t>(4 * blk);
        on += first_sums(b0, lanes_of(blk));
        spread_rows<N>(rows_, b0, b0 + lanes_of(blk), df_[0].data(), df_[1].data(), ds_active_.data(), spread_to_[0],
                       spread_to_[1]);
      }
    } else {
#pragma omp for schedule(static)
      for (std::ptrdiff_t blk = 0; blk < blocks; ++blk) on += first_sums(static_cast<std::size_t>(4 * blk), lanes_of(blk));
      // Spreading, each thread into its own range of the field entries (in lattice order on the
      // coupled solver's patch: a band of rows).
      const auto [e0, e1] = thread_share(static_cast<std::ptrdiff_t>(nodes));
      spread_rows<N, true>(rows_, 0, count, df_[0].data(), df_[1].data(), ds_active_.data(), spread_to_[0],
                           spread_to_[1], static_cast<std::uint32_t>(e0), static_cast<std::uint32_t>(e1));
#pragma omp barrier
    }
    // u_b with the whole f_ib, for the slip.
#pragma omp for schedule(static)
    for (std::ptrdiff_t blk = 0; blk < blocks; ++blk)
      corrected_rows<N>(rows_, active, static_cast<std::size_t>(4 * blk), lanes_of(blk), corrected, ub[0], ub[1]);
  }
  r.active_markers = on;
}

// force() for one pass (iterations = 1) on stencils by rows: the work arrays are written whole
// by the pass, so they are sized, not cleared.
ForcingResult DirectForcing::force_single_by_rows(const Markers& m, std::span<const double> rho, Fields u_nof,
                                                  OutFields f, bool into_f) {
  const std::size_t nm = m.size();
  for (int c = 0; c < 2; ++c)
    if (!into_f && ib_f_[c].size() < rho.size()) ib_f_[c].resize(rho.size(), 0.0);
  for (auto* v : {&rho_b_, &ds_active_, &u_b_[0], &u_b_[1], &df_[0], &df_[1]}) v->resize(nm);
  ForcingResult r;
  r.marker_fx.resize(nm);
  r.marker_fy.resize(nm);
  prepare_half_over_rho(rho, true);
  for (int c = 0; c < 2; ++c) spread_to_[c] = into_f ? f[c].data() : ib_f_[c].data();
  const double *ux = u_nof[0].data(), *uy = u_nof[1].data();
  switch (rows_.n) {
    case 4: single_pass_by_rows<4>(m, rho.data(), ux, uy, r, rho.size()); break;
    case 3: single_pass_by_rows<3>(m, rho.data(), ux, uy, r, rho.size()); break;
    default: single_pass_by_rows<2>(m, rho.data(), ux, uy, r, rho.size()); break;
  }
  slip(m, r);
  if (!into_f) hand_over(f, true);
  owner_sums(m, r);
  return r;
}

// The markers' dimension; an empty set takes the grid's.
int DirectForcing::dimension_of(const Markers& m) const { return m.size() ? m.dimension() : (grid_.nz > 1 ? 3 : 2); }

void DirectForcing::check_fields(const Markers& m, std::size_t size, std::span<const double> rho, Fields u_nof,
                                 OutFields f, const char* of) const {
  const int dim = dimension_of(m);
  if (static_cast<int>(u_nof.size()) != dim || static_cast<int>(f.size()) != dim)
    throw std::invalid_argument("DirectForcing::apply: " + std::to_string(u_nof.size()) + " velocity and " +
                                std::to_string(f.size()) + " force fields for markers in " + std::to_string(dim) +
                                " dimensions");
  const char* axis[] = {"x", "y", "z"};
  auto require = [&](std::size_t got, const std::string& name) {
    if (got != size)
      throw std::invalid_argument("DirectForcing::apply: " + name + " has size " + std::to_string(got) + ", " + of +
                                  " has " + std::to_string(size));
  };
  require(rho.size(), "rho");
  for (int c = 0; c < dim; ++c) {
    require(u_nof[c].size(), std::string("u") + axis[c] + "_nof");
    require(f[c].size(), std::string("f") + axis[c]);
  }
}

void DirectForcing::build(const Markers& m, std::span<const std::uint32_t> slot) {
  dim_ = dimension_of(m);
  by_rows_ = dim_ == 2 && !slot.empty();
  if (by_rows_)
    build_row_stencils(grid_, options_.transfer, m.x, m.y, slot, rows_);
  else if (dim_ == 3)
    build_stencils(grid_, options_.transfer, m.x, m.y, m.z, stencils_, slot);
  else
    build_stencils(grid_, options_.transfer, m.x, m.y, stencils_, slot);
}

ForcingResult DirectForcing::apply(const Markers& m, std::span<const double> rho,
                                   std::span<const double> ux_nof, std::span<const double> uy_nof,
                                   std::span<double> fx, std::span<double> fy) {
  const std::span<const double> u[2] = {ux_nof, uy_nof};
  const std::span<double> f[2] = {fx, fy};
  return apply(m, rho, u, f);
}

ForcingResult DirectForcing::apply(const Markers& m, std::span<const std::uint32_t> slot,
                                   std::span<const double> rho, std::span<const double> ux_nof,
                                   std::span<const double> uy_nof, std::span<double> fx,
                                   std::span<double> fy) {
  const std::span<const double> u[2] = {ux_nof, uy_nof};
  const std::span<double> f[2] = {fx, fy};
  return apply(m, slot, rho, u, f);
}

ForcingResult DirectForcing::apply(const Markers& m, std::span<const double> rho, Fields u_nof, OutFields f) {
  check_fields(m, grid_.cells(), rho, u_nof, f, "grid");
  build(m, {});
  return force(m, rho, u_nof, f, false, false);
}

ForcingResult DirectForcing::apply(const Markers& m, std::span<const std::uint32_t> slot,
                                   std::span<const double> rho, Fields u_nof, OutFields f) {
  return apply_on_slots(m, slot, rho, u_nof, f, false);
}

ForcingResult DirectForcing::apply_into_zero(const Markers& m, std::span<const std::uint32_t> slot,
                                             std::span<const double> rho, std::span<const double> ux_nof,
                                             std::span<const double> uy_nof, std::span<double> fx,
                                             std::span<double> fy) {
  const std::span<const double> u[2] = {ux_nof, uy_nof};
  const std::span<double> f[2] = {fx, fy};
  return apply_on_slots(m, slot, rho, u, f, true);
}

ForcingResult DirectForcing::apply_on_slots(const Markers& m, std::span<const std::uint32_t> slot,
                                            std::span<const double> rho, Fields u_nof, OutFields f, bool into_f) {
  check_fields(m, rho.size(), rho, u_nof, f, "rho");
  build(m, slot);
  std::uint32_t top = 0;
  bool any = false;
  if (by_rows_) {
    const int n = rows_.n;
    const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(rows_.markers());
    any = count > 0;
#pragma omp parallel for schedule(static) reduction(max : top) if (count >= parallel_min_markers)
    for (std::ptrdiff_t b = 0; b < count; ++b)
      if (rows_.regular(static_cast<std::size_t>(b)))
        for (int j = 0; j < n; ++j) top = std::max(top, rows_.row[b * n + j] + static_cast<std::uint32_t>(n - 1));
    for (const std::uint32_t k : rows_.node) top = std::max(top, k);
  } else {
    for (const std::uint32_t n : stencils_.node) top = std::max(top, n);
    any = !stencils_.node.empty();
  }
  if (any && top >= rho.size())
    throw std::invalid_argument("DirectForcing::apply: a stencil node has no slot in the fields");
  return force(m, rho, u_nof, f, true, into_f);
}

// 1 / (2 rho) at every stencil node, once per pass instead of once per interpolation; on fields
// of the nodes near the markers only (compact), once per field entry, along memory.
void DirectForcing::prepare_half_over_rho(std::span<const double> rho, bool compact) {
  compact_ = compact;
  if (compact) {
    node_half_over_rho_.resize(rho.size());
    const std::ptrdiff_t nodes = static_cast<std::ptrdiff_t>(rho.size());
    double* h = node_half_over_rho_.data();
    const double* r = rho.data();
    const auto fill = [h, r](std::ptrdiff_t a, std::ptrdiff_t b) {
#pragma omp simd
      for (std::ptrdiff_t n = a; n < b; ++n) h[n] = 0.5 / r[n];
    };
    if (nodes < parallel_min_nodes) {
      fill(0, nodes);
    } else {
#pragma omp parallel
      {
        const auto [a, b] = thread_share(nodes);
        fill(a, b);
      }
    }
  } else {
    half_over_rho_.resize(stencils_.node.size());
    const std::ptrdiff_t entries = static_cast<std::ptrdiff_t>(stencils_.node.size());
#pragma omp parallel for schedule(static) if (entries >= 16 * parallel_min_markers)
    for (std::ptrdiff_t k = 0; k < entries; ++k) half_over_rho_[k] = 0.5 / rho[stencils_.node[k]];
  }
}

// Hand f_ib to the caller and leave the scratch zero for the next call. Only stencil nodes can
// be non-zero; a node shared by several markers is added on its first visit and then reads 0.
// Fields of the nodes near the markers are swept whole, along memory (a node off the stencils
// gets + 0, as a stencil node does on its later visits).
void DirectForcing::hand_over(OutFields f, bool compact) {
  for (int c = 0; c < dim_; ++c) {
    double* out = f[c].data();
    double* scratch = ib_f_[c].data();
    if (compact) {
      const std::ptrdiff_t nodes = static_cast<std::ptrdiff_t>(f[c].size());
#pragma omp simd
      for (std::ptrdiff_t n = 0; n < nodes; ++n) {
        out[n] += scratch[n];
        scratch[n] = 0.0;
      }
    } else {
      for (const std::uint32_t n : stencils_.node) {
        out[n] += scratch[n];
        scratch[n] = 0.0;
      }
    }
  }
}

namespace {

// |(x, y)| as the square root of a fused sum of squares: inline, where std::hypot is a library
// call that guards against overflow that slips of lattice velocities (|u| < 1) cannot reach.
double norm2(double x, double y) { return std::sqrt(mul_add(x, x, y * y)); }

}  // namespace

// |U_b - u_b| over the active markers, u_b the corrected velocity of the last pass.
void DirectForcing::slip(const Markers& m, ForcingResult& r) {
  const std::vector<double>* target[max_dim] = {&m.u_target, &m.v_target, &m.w_target};
  double sum_sq = 0.0;
  if (dim_ == 2 && m.size() >= static_cast<std::size_t>(parallel_min_markers)) {
    // Blocks of markers at once (markers independent): in each, |U_b - u_b|, their maximum and
    // their sum of squares in the markers' order, unfused; then the blocks' in their order.  The
    // blocks are fixed, so the bits do not depend on the number of threads.
    constexpr std::ptrdiff_t block = 512;
    const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(m.size()), blocks = (count + block - 1) / block;
    slip_.resize(2 * static_cast<std::size_t>(blocks));
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < blocks; ++k) {
      double top = 0.0, sq = 0.0;
      for (std::ptrdiff_t b = k * block; b < std::min(count, (k + 1) * block); ++b) {
        if (!m.active[b]) continue;
        const double s = norm2((*target[0])[b] - u_b_[0][b], (*target[1])[b] - u_b_[1][b]);
        top = std::max(top, s);
        sq = mul_then_add(s, s, sq);
      }
      slip_[2 * k] = top, slip_[2 * k + 1] = sq;
    }
    for (std::ptrdiff_t k = 0; k < blocks; ++k) {
      r.max_slip = std::max(r.max_slip, slip_[2 * k]);
      sum_sq += slip_[2 * k + 1];
    }
    if (r.active_markers) r.rms_slip = std::sqrt(sum_sq / r.active_markers);
    return;
  }
  for (std::size_t b = 0; b < m.size(); ++b) {
    if (!m.active[b]) continue;
    double s = 0.0;
    if (dim_ == 2) {
      s = norm2((*target[0])[b] - u_b_[0][b], (*target[1])[b] - u_b_[1][b]);
    } else {
      for (int c = 0; c < dim_; ++c) s += ((*target[c])[b] - u_b_[c][b]) * ((*target[c])[b] - u_b_[c][b]);
      s = std::sqrt(s);
    }
    r.max_slip = std::max(r.max_slip, s);
    sum_sq += s * s;
  }
  if (r.active_markers) r.rms_slip = std::sqrt(sum_sq / r.active_markers);
}

// Force and torque per owner: in-plane for disks, 3-vectors for spheres.
void DirectForcing::owner_sums(const Markers& m, ForcingResult& r) const {
  const int owners = m.owners();
  if (dim_ == 2) {
    r.force_on_fluid.assign(owners, Vec2::Zero());
    r.torque_on_fluid.assign(owners, 0.0);
  } else {
    r.force_on_fluid_3d.assign(owners, Vec3::Zero());
    r.torque_on_fluid_3d.assign(owners, Vec3::Zero());
  }
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(m.size());
  if (dim_ == 2 && count >= parallel_min_markers && std::is_sorted(m.owner.begin(), m.owner.end())) {
    // Markers grouped by owner (the coupled solver's): each thread sums whole owners, each in the
    // markers' order, so the bits are those of the loop below.
#pragma omp parallel
    {
      const auto [b0, b1] = thread_share_of_groups(count, [&](std::ptrdiff_t b) { return m.owner[b] == m.owner[b - 1]; });
      for (std::ptrdiff_t b = b0; b < b1; ++b) {
        if (!m.active[b]) continue;
        const Vec2 f(r.marker_fx[b] * m.ds[b], r.marker_fy[b] * m.ds[b]);
        r.force_on_fluid[m.owner[b]] += f;
        r.torque_on_fluid[m.owner[b]] += cross(Vec2(m.arm_x[b], m.arm_y[b]), f);
      }
    }
    return;
  }
  for (std::size_t b = 0; b < m.size(); ++b) {
    if (!m.active[b]) continue;
    if (dim_ == 2) {
      const Vec2 f(r.marker_fx[b] * m.ds[b], r.marker_fy[b] * m.ds[b]);
      r.force_on_fluid[m.owner[b]] += f;
      r.torque_on_fluid[m.owner[b]] += cross(Vec2(m.arm_x[b], m.arm_y[b]), f);
    } else {
      const Vec3 f(r.marker_fx[b] * m.ds[b], r.marker_fy[b] * m.ds[b], r.marker_fz[b] * m.ds[b]);
      r.force_on_fluid_3d[m.owner[b]] += f;
      r.torque_on_fluid_3d[m.owner[b]] += Vec3(m.arm_x[b], m.arm_y[b], m.arm_z[b]).cross(f);
    }
  }
}

ForcingResult DirectForcing::force(const Markers& m, std::span<const double> rho, Fields u_nof, OutFields f,
                                   bool compact, bool into_f) {
  if (by_rows_ && options_.iterations == 1) return force_single_by_rows(m, rho, u_nof, f, into_f);
  const std::size_t nm = m.size();
  // Entries beyond the old size are zero, like the others between calls.
  for (int c = 0; c < dim_; ++c)
    if (ib_f_[c].size() < rho.size()) ib_f_[c].resize(rho.size(), 0.0);
  for (auto* v : {&rho_b_, &ds_active_}) v->assign(nm, 0.0);
  for (int c = 0; c < dim_; ++c) u_b_[c].assign(nm, 0.0), df_[c].assign(nm, 0.0);

  ForcingResult r;
  std::vector<double>* marker_f[max_dim] = {&r.marker_fx, &r.marker_fy, &r.marker_fz};
  for (int c = 0; c < dim_; ++c) marker_f[c]->assign(nm, 0.0);
  const std::vector<double>* target[max_dim] = {&m.u_target, &m.v_target, &m.w_target};
  prepare_half_over_rho(rho, compact);
  for (std::size_t b = 0; b < nm; ++b)
    if (m.active[b]) {
      ds_active_[b] = m.ds[b];
      ++r.active_markers;
    }
  if (by_rows_) {
    switch (rows_.n) {
      case 4: interpolate_rows<4>(rows_, rho.data(), rho_b_.data()); break;
      case 3: interpolate_rows<3>(rows_, rho.data(), rho_b_.data()); break;
      default: interpolate_rows<2>(rows_, rho.data(), rho_b_.data()); break;
    }
  } else {
    interpolate(stencils_, rho, rho_b_);
  }

  // f_ib of this call: into the scratch, handed over at the end; or into f itself when f is zero.
  std::span<const double> df[max_dim];
  std::span<double> scratch[max_dim];
  for (int c = 0; c < dim_; ++c) {
    df[c] = df_[c];
    scratch[c] = into_f ? f[c] : std::span<double>(ib_f_[c]);
    spread_to_[c] = scratch[c].data();
  }
  for (int it = 0; it < options_.iterations; ++it) {
    dim_ == 3 ? corrected_velocity<3>(m, u_nof, it == 0) : corrected_velocity<2>(m, u_nof, it == 0);
    for (std::size_t b = 0; b < nm; ++b) {
      if (!m.active[b]) continue;
      for (int c = 0; c < dim_; ++c) {
        // Eq. 12 with dt = 1.
        df_[c][b] = 2.0 * rho_b_[b] * ((*target[c])[b] - u_b_[c][b]);
        (*marker_f[c])[b] += df_[c][b];
      }
    }
    if (by_rows_)
      spread_rows(rows_, 0, nm, df_[0].data(), df_[1].data(), ds_active_.data(), spread_to_[0], spread_to_[1]);
    else
      spread(stencils_, std::span<const std::span<const double>>(df, dim_), ds_active_,
             std::span<const std::span<double>>(scratch, dim_));
  }

  dim_ == 3 ? corrected_velocity<3>(m, u_nof, false) : corrected_velocity<2>(m, u_nof, false);
  slip(m, r);
  if (!into_f) hand_over(f, compact);
  owner_sums(m, r);
  return r;
}

}  // namespace ibdem::ib
