#include "solver/ib/direct_forcing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "solver/core/mul_add.hpp"
#include "solver/core/parallel.hpp"

namespace ibdem::ib {

DirectForcing::DirectForcing(const Grid& grid, const ForcingOptions& options)
    : grid_(grid), options_(options) {
  if (grid.nx <= 0 || grid.ny <= 0) throw std::invalid_argument("DirectForcing: empty grid");
  if (options.iterations < 1)
    throw std::invalid_argument("ib.iterations must be >= 1, got " +
                                std::to_string(options.iterations));
}

namespace {

// u_b = sum_k w_k (u + f_ib / (2 rho)) at the k-th stencil node of each active marker in
// [b0, b0 + lanes), each sum in stencil order, for NN = nodes per marker (0: nn at run time);
// term(e, n, tu, tv) gives the two components of u + f_ib / (2 rho) at stencil entry e, node n.
// Four markers are summed side by side: one marker's sum is a chain of dependent fused
// multiply-adds, four of them fill the pipeline.  The products and sums are fused as the
// compiler contracted the one-marker loop this replaces (GCC's default -ffp-contract=fast),
// written out so that the bits do not hang on its choice.
template <int NN, class Term>
void corrected_block(const Stencils& s, int nn, const std::uint8_t* active, std::size_t b0, int lanes,
                     Term term, double* u_b, double* v_b) {
  constexpr int block = 4;
  if constexpr (NN > 0) nn = NN;
  const std::uint32_t* node = s.node.data() + b0 * nn;
  const double* weight = s.weight.data() + b0 * nn;
  const std::size_t e0 = b0 * nn;
  if (lanes == block) {
    double u[block] = {0.0, 0.0, 0.0, 0.0}, v[block] = {0.0, 0.0, 0.0, 0.0};
    for (int k = 0; k < nn; ++k)
      for (int l = 0; l < block; ++l) {
        const int e = l * nn + k;
        double tu, tv;
        term(e0 + e, node[e], tu, tv);
        u[l] = mul_add(weight[e], tu, u[l]);
        v[l] = mul_add(weight[e], tv, v[l]);
      }
    for (int l = 0; l < block; ++l)
      if (active[b0 + l]) u_b[b0 + l] = u[l], v_b[b0 + l] = v[l];
    return;
  }
  for (int l = 0; l < lanes; ++l) {
    if (!active[b0 + l]) continue;
    double u = 0.0, v = 0.0;
    for (int k = 0; k < nn; ++k) {
      const int e = l * nn + k;
      double tu, tv;
      term(e0 + e, node[e], tu, tv);
      u = mul_add(weight[e], tu, u);
      v = mul_add(weight[e], tv, v);
    }
    u_b[b0 + l] = u;
    v_b[b0 + l] = v;
  }
}

}  // namespace

// Markers are independent: the threads do not change a bit.
void DirectForcing::corrected_velocity(const Markers& m,
                                       std::span<const double> ux, std::span<const double> uy) {
  const int nn = stencils_.nodes_per_marker;
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(m.size());
  const std::ptrdiff_t blocks = (count + 3) / 4;
  if (compact_) {
    // Fields of the nodes near the markers only: the terms once per entry, along memory.
    const std::ptrdiff_t nodes = static_cast<std::ptrdiff_t>(ux.size());
    node_terms_.resize(2 * ux.size());
    double* t = node_terms_.data();
    const double* h = node_half_over_rho_.data();
    const double* fx = ib_fx_.data();
    const double* fy = ib_fy_.data();
#pragma omp simd
    for (std::ptrdiff_t n = 0; n < nodes; ++n) {
      t[2 * n] = mul_add(fx[n], h[n], ux[n]);
      t[2 * n + 1] = mul_add(fy[n], h[n], uy[n]);
    }
  }
  auto run = [&](auto nodes) {
    constexpr int NN = decltype(nodes)::value;
#pragma omp parallel for schedule(static) if (count >= parallel_min_markers)
    for (std::ptrdiff_t blk = 0; blk < blocks; ++blk) {
      const std::size_t b0 = static_cast<std::size_t>(4 * blk);
      const int lanes = static_cast<int>(std::min<std::ptrdiff_t>(4, count - 4 * blk));
      if (compact_) {
        // The terms per field entry, interleaved, taken beforehand: one array read instead of five.
        const double* t = node_terms_.data();
        const auto from_terms = [t](std::size_t, std::uint32_t n, double& tu, double& tv) {
          tu = t[2 * static_cast<std::size_t>(n)];
          tv = t[2 * static_cast<std::size_t>(n) + 1];
        };
        corrected_block<NN>(stencils_, nn, m.active.data(), b0, lanes, from_terms, u_b_.data(), v_b_.data());
      } else {
        const double *h = half_over_rho_.data(), *fx = ib_fx_.data(), *fy = ib_fy_.data();
        const double *px = ux.data(), *py = uy.data();
        const auto per_entry = [=](std::size_t e, std::uint32_t n, double& tu, double& tv) {
          tu = mul_add(fx[n], h[e], px[n]);
          tv = mul_add(fy[n], h[e], py[n]);
        };
        corrected_block<NN>(stencils_, nn, m.active.data(), b0, lanes, per_entry, u_b_.data(), v_b_.data());
      }
    }
  };
  // The stencil sizes of the kernels (delta_kernel.hpp) with the loop over nodes unrolled.
  switch (nn) {
    case 16: run(std::integral_constant<int, 16>{}); break;
    case 9: run(std::integral_constant<int, 9>{}); break;
    case 4: run(std::integral_constant<int, 4>{}); break;
    default: run(std::integral_constant<int, 0>{}); break;
  }
}

namespace {

void require_sizes(std::size_t cells, std::span<const double> rho, std::span<const double> ux_nof,
                   std::span<const double> uy_nof, std::span<double> fx, std::span<double> fy,
                   const char* of) {
  for (auto [size, name] : {std::pair{rho.size(), "rho"}, {ux_nof.size(), "ux_nof"},
                            {uy_nof.size(), "uy_nof"}, {fx.size(), "fx"}, {fy.size(), "fy"}})
    if (size != cells)
      throw std::invalid_argument(std::string("DirectForcing::apply: ") + name + " has size " +
                                  std::to_string(size) + ", " + of + " has " + std::to_string(cells));
}

}  // namespace

ForcingResult DirectForcing::apply(const Markers& m, std::span<const double> rho,
                                   std::span<const double> ux_nof, std::span<const double> uy_nof,
                                   std::span<double> fx, std::span<double> fy) {
  require_sizes(grid_.cells(), rho, ux_nof, uy_nof, fx, fy, "grid");
  build_stencils(grid_, options_.transfer, m.x, m.y, stencils_);
  return force(m, rho, ux_nof, uy_nof, fx, fy, false);
}

ForcingResult DirectForcing::apply(const Markers& m, std::span<const std::uint32_t> slot,
                                   std::span<const double> rho, std::span<const double> ux_nof,
                                   std::span<const double> uy_nof, std::span<double> fx,
                                   std::span<double> fy) {
  require_sizes(rho.size(), rho, ux_nof, uy_nof, fx, fy, "rho");
  build_stencils(grid_, options_.transfer, m.x, m.y, stencils_, slot);
  std::uint32_t top = 0;
  for (const std::uint32_t n : stencils_.node) top = std::max(top, n);
  if (!stencils_.node.empty() && top >= rho.size())
    throw std::invalid_argument("DirectForcing::apply: a stencil node has no slot in the fields");
  return force(m, rho, ux_nof, uy_nof, fx, fy, true);
}

// 1 / (2 rho) at every stencil node, once per pass instead of once per interpolation; on fields
// of the nodes near the markers only (compact), once per field entry, along memory.
void DirectForcing::prepare_half_over_rho(std::span<const double> rho, bool compact) {
  compact_ = compact;
  if (compact) {
    node_half_over_rho_.resize(rho.size());
    const std::ptrdiff_t nodes = static_cast<std::ptrdiff_t>(rho.size());
#pragma omp simd
    for (std::ptrdiff_t n = 0; n < nodes; ++n) node_half_over_rho_[n] = 0.5 / rho[n];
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
void DirectForcing::hand_over(std::span<double> fx, std::span<double> fy, bool compact) {
  if (compact) {
    const std::ptrdiff_t nodes = static_cast<std::ptrdiff_t>(fx.size());
#pragma omp simd
    for (std::ptrdiff_t n = 0; n < nodes; ++n) {
      fx[n] += ib_fx_[n];
      fy[n] += ib_fy_[n];
      ib_fx_[n] = 0.0;
      ib_fy_[n] = 0.0;
    }
  } else {
    for (std::size_t k = 0; k < stencils_.node.size(); ++k) {
      const std::uint32_t n = stencils_.node[k];
      fx[n] += ib_fx_[n];
      fy[n] += ib_fy_[n];
      ib_fx_[n] = 0.0;
      ib_fy_[n] = 0.0;
    }
  }
}

ForcingResult DirectForcing::force(const Markers& m, std::span<const double> rho,
                                   std::span<const double> ux_nof, std::span<const double> uy_nof,
                                   std::span<double> fx, std::span<double> fy, bool compact) {
  const std::size_t nm = m.size();
  // Entries beyond the old size are zero, like the others between calls.
  if (ib_fx_.size() < rho.size()) ib_fx_.resize(rho.size(), 0.0), ib_fy_.resize(rho.size(), 0.0);
  for (auto* v : {&rho_b_, &u_b_, &v_b_, &dfx_, &dfy_, &ds_active_}) v->assign(nm, 0.0);

  ForcingResult r;
  r.marker_fx.assign(nm, 0.0);
  r.marker_fy.assign(nm, 0.0);
  interpolate(stencils_, rho, rho_b_);
  prepare_half_over_rho(rho, compact);
  for (std::size_t b = 0; b < nm; ++b)
    if (m.active[b]) {
      ds_active_[b] = m.ds[b];
      ++r.active_markers;
    }

  for (int it = 0; it < options_.iterations; ++it) {
    corrected_velocity(m, ux_nof, uy_nof);
    for (std::size_t b = 0; b < nm; ++b) {
      if (!m.active[b]) continue;
      // Eq. 12 with dt = 1.
      dfx_[b] = 2.0 * rho_b_[b] * (m.u_target[b] - u_b_[b]);
      dfy_[b] = 2.0 * rho_b_[b] * (m.v_target[b] - v_b_[b]);
      r.marker_fx[b] += dfx_[b];
      r.marker_fy[b] += dfy_[b];
    }
    spread(stencils_, dfx_, dfy_, ds_active_, ib_fx_, ib_fy_);
  }

  corrected_velocity(m, ux_nof, uy_nof);
  double sum_sq = 0.0;
  for (std::size_t b = 0; b < nm; ++b) {
    if (!m.active[b]) continue;
    const double slip = std::hypot(m.u_target[b] - u_b_[b], m.v_target[b] - v_b_[b]);
    r.max_slip = std::max(r.max_slip, slip);
    sum_sq += slip * slip;
  }
  if (r.active_markers) r.rms_slip = std::sqrt(sum_sq / r.active_markers);

  hand_over(fx, fy, compact);

  const int owners = m.owners();
  r.force_on_fluid.assign(owners, Vec2::Zero());
  r.torque_on_fluid.assign(owners, 0.0);
  for (std::size_t b = 0; b < nm; ++b) {
    if (!m.active[b]) continue;
    const Vec2 f(r.marker_fx[b] * m.ds[b], r.marker_fy[b] * m.ds[b]);
    r.force_on_fluid[m.owner[b]] += f;
    r.torque_on_fluid[m.owner[b]] += cross(Vec2(m.arm_x[b], m.arm_y[b]), f);
  }
  return r;
}

}  // namespace ibdem::ib
