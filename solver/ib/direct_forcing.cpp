#include "solver/ib/direct_forcing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "solver/core/parallel.hpp"

namespace ibdem::ib {

DirectForcing::DirectForcing(const Grid& grid, const ForcingOptions& options)
    : grid_(grid), options_(options) {
  if (grid.nx <= 0 || grid.ny <= 0) throw std::invalid_argument("DirectForcing: empty grid");
  if (options.iterations < 1)
    throw std::invalid_argument("ib.iterations must be >= 1, got " +
                                std::to_string(options.iterations));
  ib_fx_.assign(grid.cells(), 0.0);
  ib_fy_.assign(grid.cells(), 0.0);
}

// Markers are independent: the threads do not change a bit.
void DirectForcing::corrected_velocity(const Markers& m,
                                       std::span<const double> ux, std::span<const double> uy) {
  const int nn = stencils_.nodes_per_marker;
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(m.size());
#pragma omp parallel for schedule(static) if (count >= parallel_min_markers)
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    const std::size_t b = static_cast<std::size_t>(i);
    if (!m.active[b]) continue;
    const std::uint32_t* node = stencils_.node.data() + b * nn;
    const double* weight = stencils_.weight.data() + b * nn;
    const double* half_over_rho = half_over_rho_.data() + b * nn;
    double u = 0.0, v = 0.0;
    for (int k = 0; k < nn; ++k) {
      const std::uint32_t n = node[k];
      u += weight[k] * (ux[n] + ib_fx_[n] * half_over_rho[k]);
      v += weight[k] * (uy[n] + ib_fy_[n] * half_over_rho[k]);
    }
    u_b_[b] = u;
    v_b_[b] = v;
  }
}

ForcingResult DirectForcing::apply(const Markers& m, std::span<const double> rho,
                                   std::span<const double> ux_nof, std::span<const double> uy_nof,
                                   std::span<double> fx, std::span<double> fy) {
  const std::size_t cells = grid_.cells();
  for (auto [size, name] : {std::pair{rho.size(), "rho"}, {ux_nof.size(), "ux_nof"},
                            {uy_nof.size(), "uy_nof"}, {fx.size(), "fx"}, {fy.size(), "fy"}})
    if (size != cells)
      throw std::invalid_argument(std::string("DirectForcing::apply: ") + name + " has size " +
                                  std::to_string(size) + ", grid has " + std::to_string(cells));
  const std::size_t nm = m.size();
  build_stencils(grid_, options_.transfer, m.x, m.y, stencils_);
  for (auto* v : {&rho_b_, &u_b_, &v_b_, &dfx_, &dfy_, &ds_active_}) v->assign(nm, 0.0);

  ForcingResult r;
  r.marker_fx.assign(nm, 0.0);
  r.marker_fy.assign(nm, 0.0);
  interpolate(stencils_, rho, rho_b_);
  // 1 / (2 rho) at every stencil node, once per pass instead of once per interpolation.
  half_over_rho_.resize(stencils_.node.size());
  const std::ptrdiff_t entries = static_cast<std::ptrdiff_t>(stencils_.node.size());
#pragma omp parallel for schedule(static) if (entries >= 16 * parallel_min_markers)
  for (std::ptrdiff_t k = 0; k < entries; ++k) half_over_rho_[k] = 0.5 / rho[stencils_.node[k]];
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
    spread(stencils_, dfx_, ds_active_, ib_fx_);
    spread(stencils_, dfy_, ds_active_, ib_fy_);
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

  // Hand f_ib to the caller and leave the scratch zero for the next call. Only stencil nodes can
  // be non-zero; a node shared by several markers is added on its first visit and then reads 0.
  for (std::size_t k = 0; k < stencils_.node.size(); ++k) {
    const std::uint32_t n = stencils_.node[k];
    fx[n] += ib_fx_[n];
    fy[n] += ib_fy_[n];
    ib_fx_[n] = 0.0;
    ib_fy_[n] = 0.0;
  }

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
