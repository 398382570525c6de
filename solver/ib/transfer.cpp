#include "solver/ib/transfer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <omp.h>

#include "solver/core/mul_add.hpp"
#include "solver/core/parallel.hpp"

namespace ibdem::ib {

namespace {

void require_size(std::size_t got, std::size_t want, const char* what) {
  if (got != want)
    throw std::invalid_argument(std::string(what) + ": size " + std::to_string(got) +
                                ", expected " + std::to_string(want));
}

// One axis of the tensor-product stencil. Node j sits at j + 1/2, so with s = X - 1/2 the node
// distances are s - j, and the nodes with |s - j| < n/2 are j0 .. j0 + n - 1.
int axis_stencil(const TransferOptions& o, double X, int n_axis, bool periodic,
                 std::array<int, max_stencil_size>& idx, std::array<double, max_stencil_size>& w) {
  const int n = stencil_size(o.kernel);
  const double s = X - 0.5;
  const int j0 = static_cast<int>(std::floor(s - 0.5 * n)) + 1;
  double in_domain = 0.0;
  bool dropped = false;
  for (int i = 0; i < n; ++i) {
    const int j = j0 + i;
    double wi = delta_1d(o.kernel, s - j);
    if (periodic) {
      idx[i] = ((j % n_axis) + n_axis) % n_axis;
    } else if (j < 0 || j >= n_axis) {
      dropped = dropped || wi != 0.0;
      wi = 0.0;
      idx[i] = j < 0 ? 0 : n_axis - 1;  // any in-domain node: its weight is 0
    } else {
      idx[i] = j;
    }
    w[i] = wi;
    in_domain += wi;
  }
  if (dropped && o.walls == WallTreatment::Renormalise && in_domain > 0.0)
    for (int i = 0; i < n; ++i) w[i] /= in_domain;
  return n;
}

// First node j0 and weights d(s - j0 - i), i < n, of every marker along one axis, with s = X - 1/2
// (axis_stencil's arithmetic without its wall and seam handling, so that the loop vectorises).
template <Kernel K>
void axis_weights(const double* X, std::ptrdiff_t count, int* j0, double* w) {
  constexpr int n = stencil_size(K);
#pragma omp simd
  for (std::ptrdiff_t b = 0; b < count; ++b) {
    const double s = X[b] - 0.5;
    // floor(v) from the truncation towards zero, which vectorises where std::floor does not.
    const double v = s - 0.5 * n;
    const int t = static_cast<int>(v);
    const int j = t - (v < t) + 1;
    j0[b] = j;
    for (int i = 0; i < n; ++i) w[b * n + i] = delta_1d(K, s - (j + i));
  }
}

void axis_weights(Kernel k, std::span<const double> X, std::vector<int>& j0, std::vector<double>& w) {
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(X.size());
  const int n = stencil_size(k);
  j0.resize(X.size());
  w.resize(X.size() * n);
  const auto part = [&](std::ptrdiff_t a, std::ptrdiff_t b) {
    switch (k) {
      case Kernel::Peskin4: axis_weights<Kernel::Peskin4>(X.data() + a, b - a, j0.data() + a, w.data() + a * n); break;
      case Kernel::Roma3: axis_weights<Kernel::Roma3>(X.data() + a, b - a, j0.data() + a, w.data() + a * n); break;
      case Kernel::Hat2: axis_weights<Kernel::Hat2>(X.data() + a, b - a, j0.data() + a, w.data() + a * n); break;
    }
  };
  if (count < parallel_min_markers) {
    part(0, count);
    return;
  }
  // Markers independent: each thread a contiguous share, vectorised as one pass.
#pragma omp parallel
  {
    const auto [a, b] = thread_share(count);
    part(a, b);
  }
}

// The nodes and weights of one axis of marker b from the vectorised pass: indices wrapped on a
// periodic axis; next to a wall (a node beyond it) axis_stencil does the axis again, with the
// wall treatment.
void axis_entry(const TransferOptions& o, double X, int n_axis, bool periodic, int j0, const double* w_pass,
                std::array<int, max_stencil_size>& idx, std::array<double, max_stencil_size>& w) {
  const int n = stencil_size(o.kernel);
  if (j0 >= 0 && j0 + n <= n_axis) {
    for (int i = 0; i < n; ++i) idx[i] = j0 + i, w[i] = w_pass[i];
  } else if (periodic) {
    for (int i = 0; i < n; ++i) idx[i] = ((j0 + i) % n_axis + n_axis) % n_axis, w[i] = w_pass[i];
  } else {
    axis_stencil(o, X, n_axis, periodic, idx, w);
  }
}

}  // namespace

void build_stencils(const Grid& grid, const TransferOptions& options, std::span<const double> x,
                    std::span<const double> y, Stencils& out, std::span<const std::uint32_t> slot) {
  build_stencils(grid, options, x, y, {}, out, slot);
}

namespace {

// The N^3 nodes and weights of one marker in a box, node k = (kz N + ky) N + kx, as the generic loop
// of build_stencils makes them (the weight wx wy wz multiplied left to right, so wx wy is formed
// once per (kx, ky) and the bits are the same): each row's grid index once, the slots looked up
// along it.
using AxisNodes = std::array<int, max_stencil_size>;
using AxisWeights = std::array<double, max_stencil_size>;

template <int N>
void box_stencil(const Grid& grid, const AxisNodes& ix, const AxisNodes& iy, const AxisNodes& iz,
                 const AxisWeights& wx, const AxisWeights& wy, const AxisWeights& wz,
                 const std::uint32_t* to_field, std::uint32_t* node, double* weight) {
  double wxy[N][N];  // [ky][kx]
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i) wxy[j][i] = wx[i] * wy[j];
  for (int k = 0; k < N; ++k)
    for (int j = 0; j < N; ++j) {
      const std::size_t row = grid.index(0, iy[j], iz[k]);
      const int e = (k * N + j) * N;
      for (int i = 0; i < N; ++i) {
        const std::size_t g = row + static_cast<std::size_t>(ix[i]);
        node[e + i] = to_field ? to_field[g] : static_cast<std::uint32_t>(g);
        weight[e + i] = wxy[j][i] * wz[k];
      }
    }
}

}  // namespace

void build_stencils(const Grid& grid, const TransferOptions& options, std::span<const double> x,
                    std::span<const double> y, std::span<const double> z, Stencils& out,
                    std::span<const std::uint32_t> slot) {
  require_size(y.size(), x.size(), "build_stencils: y");
  const bool box = !z.empty();
  if (box) require_size(z.size(), x.size(), "build_stencils: z");
  if (box != (grid.nz > 1) && !x.empty())
    throw std::invalid_argument(box ? "build_stencils: markers with z on a plane grid (nz = 1)"
                                    : "build_stencils: markers without z on a box grid (nz > 1)");
  if (!slot.empty()) require_size(slot.size(), grid.cells(), "build_stencils: slot");
  const std::uint32_t* to_field = slot.empty() ? nullptr : slot.data();
  const int n = stencil_size(options.kernel);
  const int layers = box ? n : 1;  // stencil nodes along z
  const int nn = n * n * layers;
  out.nodes_per_marker = nn;
  out.node.resize(x.size() * nn);
  out.weight.resize(x.size() * nn);
  thread_local std::vector<int> jx, jy, jz;
  thread_local std::vector<double> px, py, pz;
  axis_weights(options.kernel, x, jx, px);
  axis_weights(options.kernel, y, jy, py);
  if (box) axis_weights(options.kernel, z, jz, pz);
  // Markers are independent: the threads do not change a bit.
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(x.size());
  const int* jx0 = jx.data();
  const int* jy0 = jy.data();
  const int* jz0 = jz.data();
  const double* wx0 = px.data();
  const double* wy0 = py.data();
  const double* wz0 = pz.data();
#pragma omp parallel for schedule(static) if (count >= parallel_min_markers)
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    const std::size_t b = static_cast<std::size_t>(i);
    std::array<int, max_stencil_size> ix{}, iy{}, iz{};
    std::array<double, max_stencil_size> wx{}, wy{}, wz{};
    axis_entry(options, x[b], grid.nx, grid.periodic_x, jx0[b], wx0 + b * n, ix, wx);
    axis_entry(options, y[b], grid.ny, grid.periodic_y, jy0[b], wy0 + b * n, iy, wy);
    if (box) axis_entry(options, z[b], grid.nz, grid.periodic_z, jz0[b], wz0 + b * n, iz, wz);
    std::uint32_t* node = out.node.data() + b * nn;
    double* weight = out.weight.data() + b * nn;
    if (box && n == 4) {
      box_stencil<4>(grid, ix, iy, iz, wx, wy, wz, to_field, node, weight);
      continue;
    }
    for (int k = 0; k < layers; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const int e = (k * n + j) * n + i;
          const std::size_t g = box ? grid.index(ix[i], iy[j], iz[k]) : grid.index(ix[i], iy[j]);
          node[e] = to_field ? to_field[g] : static_cast<std::uint32_t>(g);
          weight[e] = box ? wx[i] * wy[j] * wz[k] : wx[i] * wy[j];
        }
  }
}

namespace {

// The rows of marker b for N nodes per axis: the weights of the vectorised pass stay where
// axis_weights put them (out.wx, out.wy) unless a wall or a seam is within the stencil, where
// axis_entry does that axis again; the rows' first entries, or irregular.
template <int N>
void marker_rows(const Grid& grid, const TransferOptions& options, double x, double y, int jx, int jy,
                 const std::uint32_t* to_field, std::size_t b, RowStencils& out) {
  std::array<int, max_stencil_size> ix{}, iy{};
  double* wx = out.wx.data() + b * N;
  double* wy = out.wy.data() + b * N;
  const bool inner_x = jx >= 0 && jx + N <= grid.nx, inner_y = jy >= 0 && jy + N <= grid.ny;
  if (inner_y) {
    for (int j = 0; j < N; ++j) iy[j] = jy + j;
  } else {
    std::array<double, max_stencil_size> w{};
    axis_entry(options, y, grid.ny, grid.periodic_y, jy, wy, iy, w);
    for (int j = 0; j < N; ++j) wy[j] = w[j];
  }
  std::uint32_t* row = out.row.data() + b * N;
  if (!inner_x) {
    std::array<double, max_stencil_size> w{};
    axis_entry(options, x, grid.nx, grid.periodic_x, jx, wx, ix, w);
    for (int i = 0; i < N; ++i) wx[i] = w[i];
    row[0] = RowStencils::irregular;  // the x nodes are not jx .. jx + N - 1
    return;
  }
  // Rows are runs when their entries are consecutive.
  bool runs = true;
  for (int j = 0; j < N; ++j) {
    const std::uint32_t* s = to_field + grid.index(jx, iy[j]);
    row[j] = s[0];
    for (int i = 1; i < N; ++i) runs = runs && s[i] == s[0] + static_cast<std::uint32_t>(i);
  }
  if (!runs) row[0] = RowStencils::irregular;
}

}  // namespace

void build_row_stencils(const Grid& grid, const TransferOptions& options, std::span<const double> x,
                        std::span<const double> y, std::span<const std::uint32_t> slot, RowStencils& out) {
  require_size(y.size(), x.size(), "build_row_stencils: y");
  require_size(slot.size(), grid.cells(), "build_row_stencils: slot");
  if (grid.nz != 1) throw std::invalid_argument("build_row_stencils: a plane grid (nz = 1) only");
  const int n = stencil_size(options.kernel);
  const std::size_t count = x.size();
  out.n = n;
  out.row.resize(count * n);
  out.node_of.resize(count);
  out.node.clear();
  thread_local std::vector<int> jx, jy;
  axis_weights(options.kernel, x, jx, out.wx);
  axis_weights(options.kernel, y, jy, out.wy);
  const std::uint32_t* to_field = slot.data();
  // The calling thread's passes (thread_local: the team reads them through these pointers).
  const int* jx0 = jx.data();
  const int* jy0 = jy.data();
  // Markers are independent: the threads do not change a bit.
#pragma omp parallel for schedule(static) if (static_cast<std::ptrdiff_t>(count) >= parallel_min_markers)
  for (std::size_t b = 0; b < count; ++b) {
    switch (n) {
      case 4: marker_rows<4>(grid, options, x[b], y[b], jx0[b], jy0[b], to_field, b, out); break;
      case 3: marker_rows<3>(grid, options, x[b], y[b], jx0[b], jy0[b], to_field, b, out); break;
      default: marker_rows<2>(grid, options, x[b], y[b], jx0[b], jy0[b], to_field, b, out); break;
    }
  }
  // The irregular markers' nodes, one by one as build_stencils lists them (x wrapped on a
  // periodic axis; next to a wall, axis_stencil's clamped nodes).
  for (std::size_t b = 0; b < count; ++b) {
    if (out.regular(b)) continue;
    std::array<int, max_stencil_size> ix{}, iy{};
    std::array<double, max_stencil_size> w{};
    axis_entry(options, x[b], grid.nx, grid.periodic_x, jx[b], out.wx.data() + b * n, ix, w);
    axis_entry(options, y[b], grid.ny, grid.periodic_y, jy[b], out.wy.data() + b * n, iy, w);
    out.node_of[b] = static_cast<std::uint32_t>(out.node.size());
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) out.node.push_back(to_field[grid.index(ix[i], iy[j])]);
  }
}

void interpolate(const Stencils& s, std::span<const double> field, std::span<double> at_markers) {
  require_size(at_markers.size(), s.markers(), "interpolate: marker values");
  const int nn = s.nodes_per_marker;
  // Markers are independent: the threads do not change a bit.
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(at_markers.size());
#pragma omp parallel for schedule(static) if (count >= parallel_min_markers)
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    const std::size_t b = static_cast<std::size_t>(i);
    const std::uint32_t* node = s.node.data() + b * nn;
    const double* weight = s.weight.data() + b * nn;
    double acc = 0.0;
    for (int k = 0; k < nn; ++k) acc = mul_then_add(weight[k], field[node[k]], acc);
    at_markers[b] = acc;
  }
}

void spread(const Stencils& s, std::span<const double> value, std::span<const double> ds,
            std::span<double> field) {
  require_size(value.size(), s.markers(), "spread: marker values");
  require_size(ds.size(), s.markers(), "spread: ds");
  const int nn = s.nodes_per_marker;
  for (std::size_t b = 0; b < value.size(); ++b) {
    const double a = value[b] * ds[b];
    if (a == 0.0) continue;
    const std::uint32_t* node = s.node.data() + b * nn;
    const double* weight = s.weight.data() + b * nn;
    for (int k = 0; k < nn; ++k) field[node[k]] += a * weight[k];
  }
}

namespace {

// Eq. 14 for C components at once (C = 2 or 3): field_c += a_c weight, fused, as the compiler
// contracts spread()'s sum (GCC's default -ffp-contract=fast); written out so that the one-field
// and the several-field spread stay bit-identical.  Components whose value is 0 are skipped.
template <int C>
void spread_components(const Stencils& s, const std::span<const double>* value, std::span<const double> ds,
                       const std::span<double>* field) {
  for (int c = 0; c < C; ++c) require_size(value[c].size(), s.markers(), "spread: marker values");
  require_size(ds.size(), s.markers(), "spread: ds");
  const int nn = s.nodes_per_marker;
  double* f[C];
  for (int c = 0; c < C; ++c) f[c] = field[c].data();
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(s.markers());
  // Marker b's sums into the nodes n with in(n), in the markers' order.
  const auto marker = [&](std::size_t b, auto in) {
    double a[C];
    bool all = true, any = false;
    for (int c = 0; c < C; ++c) {
      a[c] = value[c][b] * ds[b];
      all = all && a[c] != 0.0;
      any = any || a[c] != 0.0;
    }
    if (!any) return;
    const std::uint32_t* node = s.node.data() + b * nn;
    const double* weight = s.weight.data() + b * nn;
    if (all) {
      for (int k = 0; k < nn; ++k)
        if (in(node[k]))
          for (int c = 0; c < C; ++c) f[c][node[k]] = mul_add(a[c], weight[k], f[c][node[k]]);
      return;
    }
    for (int c = 0; c < C; ++c)
      if (a[c] != 0.0)
        for (int k = 0; k < nn; ++k)
          if (in(node[k])) f[c][node[k]] = mul_add(a[c], weight[k], f[c][node[k]]);
  };
  const auto everywhere = [](std::uint32_t) { return true; };
  if (count < parallel_min_markers || omp_get_max_threads() < 2 || omp_in_parallel()) {
    for (std::size_t b = 0; b < s.markers(); ++b) marker(b, everywhere);
    return;
  }
  // Each thread its own range of the field's entries, every marker in order but only those whose
  // nodes reach into it (each node gets the sums of the one-thread loop, in its order).
  thread_local std::vector<std::uint32_t> lowest, highest;
  lowest.resize(s.markers()), highest.resize(s.markers());
  std::uint32_t* lo = lowest.data();
  std::uint32_t* hi = highest.data();
  const std::ptrdiff_t entries = static_cast<std::ptrdiff_t>(field[0].size());
#pragma omp parallel
  {
#pragma omp for schedule(static)
    for (std::ptrdiff_t b = 0; b < count; ++b) {
      const auto [mn, mx] = std::minmax_element(s.node.begin() + b * nn, s.node.begin() + (b + 1) * nn);
      lo[b] = *mn, hi[b] = *mx;
    }
    const auto [e0, e1] = thread_share(entries);
    const auto band = [e0, e1](std::uint32_t n) { return n >= e0 && n < e1; };
    for (std::ptrdiff_t b = 0; b < count; ++b) {
      if (hi[b] < e0 || lo[b] >= e1) continue;
      if (lo[b] >= e0 && hi[b] < e1)
        marker(static_cast<std::size_t>(b), everywhere);
      else
        marker(static_cast<std::size_t>(b), band);
    }
  }
}

}  // namespace

void spread(const Stencils& s, std::span<const double> value_x, std::span<const double> value_y,
            std::span<const double> ds, std::span<double> field_x, std::span<double> field_y) {
  const std::span<const double> values[2] = {value_x, value_y};
  const std::span<double> fields[2] = {field_x, field_y};
  spread_components<2>(s, values, ds, fields);
}

void spread(const Stencils& s, std::span<const std::span<const double>> values, std::span<const double> ds,
            std::span<const std::span<double>> fields) {
  if (values.size() != fields.size() || values.size() < 2 || values.size() > 3)
    throw std::invalid_argument("spread: " + std::to_string(values.size()) + " value and " +
                                std::to_string(fields.size()) + " field components, expected 2 or 3 of each");
  if (values.size() == 2)
    spread_components<2>(s, values.data(), ds, fields.data());
  else
    spread_components<3>(s, values.data(), ds, fields.data());
}

namespace {

// Kernel weights of every node along one axis, by brute force.
std::vector<double> axis_weights_reference(const TransferOptions& o, double X, int n_axis,
                                           bool periodic) {
  std::vector<double> w(n_axis);
  double in_domain = 0.0, full = 0.0;
  for (int j = 0; j < n_axis; ++j) {
    double r = X - (j + 0.5);
    if (periodic) r -= n_axis * std::round(r / n_axis);
    w[j] = delta_1d(o.kernel, r);
    in_domain += w[j];
  }
  if (!periodic) {
    // Weight that the kernel would put on the nodes beyond either wall.
    const int reach = stencil_size(o.kernel);
    for (int j = -reach; j < 0; ++j) full += delta_1d(o.kernel, X - (j + 0.5));
    for (int j = n_axis; j < n_axis + reach; ++j) full += delta_1d(o.kernel, X - (j + 0.5));
    if (full > 0.0 && o.walls == WallTreatment::Renormalise && in_domain > 0.0)
      for (double& v : w) v /= in_domain;
  }
  return w;
}

}  // namespace

double interpolate_reference(const Grid& grid, const TransferOptions& options,
                             std::span<const double> field, double x, double y) {
  if (grid.nz != 1) throw std::invalid_argument("interpolate_reference: a plane needs nz = 1");
  return interpolate_reference(grid, options, field, x, y, 0.5);
}

void spread_reference(const Grid& grid, const TransferOptions& options, double value_times_ds,
                      double x, double y, std::span<double> field) {
  if (grid.nz != 1) throw std::invalid_argument("spread_reference: a plane needs nz = 1");
  spread_reference(grid, options, value_times_ds, x, y, 0.5, field);
}

namespace {

// The kernel weight of every node of the grid, the product of the axes' weights; a plane grid
// (nz = 1) has no z factor.
template <class Visit>
void visit_reference_weights(const Grid& grid, const TransferOptions& options, double x, double y, double z,
                             Visit visit) {
  const auto wx = axis_weights_reference(options, x, grid.nx, grid.periodic_x);
  const auto wy = axis_weights_reference(options, y, grid.ny, grid.periodic_y);
  const auto wz = grid.nz > 1 ? axis_weights_reference(options, z, grid.nz, grid.periodic_z) : std::vector<double>{1.0};
  for (int k = 0; k < grid.nz; ++k)
    for (int j = 0; j < grid.ny; ++j)
      for (int i = 0; i < grid.nx; ++i) visit(grid.index(i, j, k), wx[i] * wy[j] * wz[k]);
}

}  // namespace

double interpolate_reference(const Grid& grid, const TransferOptions& options,
                             std::span<const double> field, double x, double y, double z) {
  require_size(field.size(), grid.cells(), "interpolate_reference: field");
  double acc = 0.0;
  visit_reference_weights(grid, options, x, y, z, [&](std::size_t n, double w) { acc += w * field[n]; });
  return acc;
}

void spread_reference(const Grid& grid, const TransferOptions& options, double value_times_ds,
                      double x, double y, double z, std::span<double> field) {
  require_size(field.size(), grid.cells(), "spread_reference: field");
  visit_reference_weights(grid, options, x, y, z,
                          [&](std::size_t n, double w) { field[n] += value_times_ds * w; });
}

}  // namespace ibdem::ib
