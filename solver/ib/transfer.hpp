#pragma once
// Interpolation (METHOD.md Eq. 13) and spreading (Eq. 14) between grid fields and markers.
//
// Both go through one precomputed Stencils table: for each marker, the stencil_size(kernel)^d
// nodes it touches (d = 2 on a plane grid, 3 on a box) and the weights D(x - X_b), the product of
// one 1D kernel per axis (METHOD.md Eq. 15; §7 for the 4 x 4 x 4 stencil of a sphere's marker). Sharing the table makes spreading the exact
// transpose of interpolation, so <I u, F ds>_markers = <u, S F>_grid holds to round-off
// everywhere, including at walls and periodic seams.
//
// Periodic axes: node indices wrap.
// Non-periodic axes (walls on the domain boundary at 0 and n): kernel nodes outside the domain
// do not exist and are skipped (weight 0). What happens to the weight they would have carried
// is the WallTreatment:
//   Renormalise (default): each 1D factor is divided by the sum of its in-domain weights, so a
//     marker's weights still sum to 1. Then the total spread force equals the total marker force
//     exactly, sum_x f(x) = sum_b F_b ds_b, so the force the fluid receives is exactly the
//     reaction the particle feels (no momentum leaks into the wall through the IB), and a
//     constant field is interpolated exactly. The first moment is lost over the truncated
//     stencil: the spread force's centroid moves by less than one cell away from the wall, so
//     torque about a marker is not exactly conserved there.
//   Truncate: out-of-domain weights are dropped. Adjointness still holds; the total spread force
//     is short by the dropped weight sum_b F_b ds_b (1 - sum_x D(x - X_b)), which the wall
//     absorbs; interpolation reads zero beyond the wall.
// Away from walls (more than half_width(kernel) from the boundary) the two are identical.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "solver/core/grid.hpp"
#include "solver/ib/delta_kernel.hpp"

namespace ibdem::ib {

enum class WallTreatment { Renormalise, Truncate };

struct TransferOptions {
  Kernel kernel = Kernel::Peskin4;
  WallTreatment walls = WallTreatment::Renormalise;
};

struct Stencils {
  int nodes_per_marker = 0;          // stencil_size(kernel)^d
  std::vector<std::uint32_t> node;   // [b * nodes_per_marker + k]: grid index (Grid::index), or
                                     // the field index slot[grid index] of build_stencils
  std::vector<double> weight;        // D(x_node - X_b), 0 for skipped nodes
  std::size_t markers() const {
    return nodes_per_marker ? node.size() / static_cast<std::size_t>(nodes_per_marker) : 0;
  }
};

// Fills `out` for markers at lattice coordinates (x[b], y[b]); reuses its storage.  With `slot`
// (grid.cells() entries) the nodes are stored as slot[grid index]: the position of the node in
// fields that hold only the nodes near the markers (the coupled solver's patch), which keeps
// the passes below on a few hundred kilobytes instead of grid-sized arrays.
void build_stencils(const Grid& grid, const TransferOptions& options, std::span<const double> x,
                    std::span<const double> y, Stencils& out,
                    std::span<const std::uint32_t> slot = {});
// The same in three dimensions, for markers at (x[b], y[b], z[b]) in a box (grid.nz > 1): the
// stencil is the product of three 1D ones, z outermost (node k of a marker: k = (kz n + ky) n + kx).
// With z empty it is the plane version above.
void build_stencils(const Grid& grid, const TransferOptions& options, std::span<const double> x,
                    std::span<const double> y, std::span<const double> z, Stencils& out,
                    std::span<const std::uint32_t> slot = {});

// The stencils of markers on a plane grid by rows, for fields that hold only the nodes near the
// markers (`slot`, as above; the coupled solver's patch, where the nodes of a row that are all in
// the patch are consecutive entries).  Row j of marker b is the n = stencil_size(kernel) nodes
// (x0_b + i, y_j), i < n: when they are n consecutive field entries, row[b n + j] is the first,
// and a marker reads its n rows instead of n^2 node indices.  A marker whose rows are not (a wall
// or a periodic seam along x cuts its stencil, or fields in another order) is irregular: its
// nodes are listed one by one in `node`, from node_of[b].  The weights are kept as their two
// factors, wx[b n + i] wy[b n + j] being weight k = j n + i; the factors, the products, the order
// of the nodes and the nodes themselves are those of build_stencils, so every sum over a
// marker's stencil gives the same bits on either.
struct RowStencils {
  static constexpr std::uint32_t irregular = 0xffffffffu;
  int n = 0;                               // nodes per axis
  std::vector<std::uint32_t> row;          // [b n + j], or irregular at [b n] for irregular markers
  std::vector<double> wx, wy;              // [b n + i], [b n + j]: the 1D factors of the weights
  std::vector<std::uint32_t> node_of;      // [b]: first entry of an irregular marker in `node`
  std::vector<std::uint32_t> node;         // the nodes of the irregular markers, n n each
  std::size_t markers() const { return n ? row.size() / static_cast<std::size_t>(n) : 0; }
  bool regular(std::size_t b) const { return row[b * n] != irregular; }
  // Calls visit(k, entry, weight) for the nodes of marker b in stencil order.
  template <class Visit>
  void for_each_node(std::size_t b, Visit&& visit) const {
    const double* fx = wx.data() + b * n;
    const double* fy = wy.data() + b * n;
    if (regular(b)) {
      const std::uint32_t* r = row.data() + b * n;
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) visit(j * n + i, r[j] + static_cast<std::uint32_t>(i), fx[i] * fy[j]);
    } else {
      const std::uint32_t* nodes = node.data() + node_of[b];
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) visit(j * n + i, nodes[j * n + i], fx[i] * fy[j]);
    }
  }
};
void build_row_stencils(const Grid& grid, const TransferOptions& options, std::span<const double> x,
                        std::span<const double> y, std::span<const std::uint32_t> slot, RowStencils& out);

// Eq. 13: at_markers[b] = sum_x field(x) D(x - X_b)   (dx^2 = 1).
void interpolate(const Stencils& s, std::span<const double> field, std::span<double> at_markers);

// Eq. 14: field(x) += sum_b value[b] D(x - X_b) ds[b]. Markers whose ds is 0 add nothing.
// Deliberately serial: markers of one disk share nodes, and at ~100 markers x 16 nodes the whole
// spread costs a few microseconds, less than an OpenMP fork/join.
void spread(const Stencils& s, std::span<const double> value, std::span<const double> ds,
            std::span<double> field);
// Both components in one pass over the stencils; each field gets the sums of spread() in the
// same order, so the same bits.
void spread(const Stencils& s, std::span<const double> value_x, std::span<const double> value_y,
            std::span<const double> ds, std::span<double> field_x, std::span<double> field_y);
// The same for one component per axis: values.size() == fields.size() == 2 or 3.
void spread(const Stencils& s, std::span<const std::span<const double>> values, std::span<const double> ds,
            std::span<const std::span<double>> fields);

// Reference twins (STYLE.md "Fast path, reference path"): evaluate the kernel at every grid node
// with minimum-image distances on periodic axes and the same wall treatment, O(nx ny nz) per
// marker. They exist only to test the stencil path against. The plane forms need nz = 1.
double interpolate_reference(const Grid& grid, const TransferOptions& options,
                             std::span<const double> field, double x, double y);
void spread_reference(const Grid& grid, const TransferOptions& options, double value_times_ds,
                      double x, double y, std::span<double> field);
double interpolate_reference(const Grid& grid, const TransferOptions& options,
                             std::span<const double> field, double x, double y, double z);
void spread_reference(const Grid& grid, const TransferOptions& options, double value_times_ds,
                      double x, double y, double z, std::span<double> field);

}  // namespace ibdem::ib
