#pragma once
// Direct-forcing immersed boundary (METHOD.md §2, Eqs. 12-14), optionally iterated
// (multi-direct forcing, Wang, Fan & Luo 2008).
//
// One call of DirectForcing::apply, given rho(x) and the velocity u^nof(x) that the lattice
// would have without the IB force:
//   1. rho_b = I rho, and u_b = I u, with u = u^nof                                 (Eq. 13)
//   2. dF_b = 2 rho_b (U_b - u_b) / dt,  F_b += dF_b                                 (Eq. 12)
//   3. f_ib(x) += S dF  = sum_b dF_b D(x - X_b) ds_b                                (Eq. 14)
//   4. corrected velocity u = u^nof + f_ib dt / (2 rho): the velocity the split forcing of
//      METHOD.md §1 (stage 1) will give; repeat 1-3 `iterations` times in all.
// Then f_ib is added to the caller's force-density arrays. The factor 2 and the 1/(2 rho) are
// the same half-step: only half the force enters the velocity moment (Eq. 5-6).
//
// u^nof must be the velocity the fluid has before the IB force, including the half-step of any
// other body force the caller adds (u^nof = (sum_i e_i f_i + f_other / 2) / rho), so that the
// targets are met by the total velocity.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "solver/core/grid.hpp"
#include "solver/core/vec2.hpp"
#include "solver/core/vec3.hpp"
#include "solver/ib/markers.hpp"
#include "solver/ib/transfer.hpp"

namespace ibdem::ib {

struct ForcingOptions {
  TransferOptions transfer;
  int iterations = 1;  // 1: the paper's single pass; > 1: multi-direct forcing
};

struct ForcingResult {
  // Per owner (index = owner): the force and torque (about X_p) the markers exert on the fluid,
  // sum_b F_b ds_b and sum_b (X_b - X_p) x F_b ds_b. The body feels minus these (METHOD.md §3).
  // Markers of disks: the in-plane force and the torque's z component.
  std::vector<Vec2> force_on_fluid;
  std::vector<double> torque_on_fluid;
  // Markers of spheres: the force and torque as 3-vectors (the two above stay empty).
  std::vector<Vec3> force_on_fluid_3d, torque_on_fluid_3d;
  // Marker force per unit length (disks) or area (spheres) F_b, accumulated over the iterations;
  // 0 for inactive markers. marker_fz only for spheres.
  std::vector<double> marker_fx, marker_fy, marker_fz;
  // |U_b - u_b| after forcing, with u the corrected velocity u^nof + f_ib / (2 rho); over the
  // active markers.
  double max_slip = 0.0;
  double rms_slip = 0.0;
  std::size_t active_markers = 0;
};

// Holds the options and the scratch buffers so that a forcing pass allocates nothing on the grid.
// One class for both dimensions: markers of disks on a plane grid, markers of spheres on a box.
class DirectForcing {
 public:
  // One field per axis: 2 for markers of disks, 3 for markers of spheres.
  using Fields = std::span<const std::span<const double>>;
  using OutFields = std::span<const std::span<double>>;

  DirectForcing(const Grid& grid, const ForcingOptions& options);

  // rho, ux_nof, uy_nof: grid fields (size grid.cells(), index Grid::index).
  // fx, fy: force-density arrays the IB force is added to.
  ForcingResult apply(const Markers& markers, std::span<const double> rho,
                      std::span<const double> ux_nof, std::span<const double> uy_nof,
                      std::span<double> fx, std::span<double> fy);
  // The same on fields that hold only some nodes: grid node n is entry slot[n] of rho, ux_nof,
  // uy_nof, fx and fy (all of one size; slot has grid.cells() entries).  Every node of every
  // marker's stencil must have a slot; the entries of other nodes are not read.  The same
  // arithmetic in the same order as the grid-field apply(), so the same bits.
  ForcingResult apply(const Markers& markers, std::span<const std::uint32_t> slot,
                      std::span<const double> rho, std::span<const double> ux_nof,
                      std::span<const double> uy_nof, std::span<double> fx, std::span<double> fy);
  // The slot-map apply for fields f that are zero on entry (the coupled solver's patch between
  // steps): the IB force is spread into f itself, without the scratch and its hand-over pass;
  // the same values in f as apply() gives.  Markers of disks.
  ForcingResult apply_into_zero(const Markers& markers, std::span<const std::uint32_t> slot,
                                std::span<const double> rho, std::span<const double> ux_nof,
                                std::span<const double> uy_nof, std::span<double> fx, std::span<double> fy);
  // Either dimension: u_nof and f hold markers.dimension() fields each (grid fields, or with
  // `slot` fields of some nodes as above).  For disks the same bits as the calls above.
  ForcingResult apply(const Markers& markers, std::span<const double> rho, Fields u_nof, OutFields f);
  ForcingResult apply(const Markers& markers, std::span<const std::uint32_t> slot,
                      std::span<const double> rho, Fields u_nof, OutFields f);

  const Grid& grid() const { return grid_; }
  // After a slot-map apply: 1 / (2 rho) of every field entry, so that a caller can form the
  // corrected velocity u^nof + f_ib / (2 rho) with the bits of the forcing's own.
  std::span<const double> half_over_rho() const { return node_half_over_rho_; }
  const ForcingOptions& options() const { return options_; }

 private:
  static constexpr int max_dim = 3;
  int dimension_of(const Markers& m) const;
  void check_fields(const Markers& m, std::size_t size, std::span<const double> rho, Fields u_nof, OutFields f,
                    const char* of) const;
  void build(const Markers& m, std::span<const std::uint32_t> slot);
  // Steps 1-4 on the stencils built by apply(); compact: the fields hold only nodes near the
  // markers (the slot-map apply), so passes over whole fields are cheap.
  // into_f: f is zero on entry and f_ib is spread into it (apply_into_zero).
  ForcingResult force(const Markers& m, std::span<const double> rho, Fields u_nof, OutFields f, bool compact,
                      bool into_f);
  ForcingResult apply_on_slots(const Markers& m, std::span<const std::uint32_t> slot, std::span<const double> rho,
                               Fields u_nof, OutFields f, bool into_f);
  // The parts of force(): 1 / (2 rho) where the stencils need it, and f_ib added to f with the
  // scratch left zero.
  void prepare_half_over_rho(std::span<const double> rho, bool compact);
  void hand_over(OutFields f, bool compact);
  // Interpolates u^nof + f_ib / (2 rho) to the active markers, DIM components.
  // `unforced`: f_ib is still zero (the first pass).
  template <int DIM>
  void corrected_velocity(const Markers& m, Fields u, bool unforced);
  void corrected_velocity_by_rows(const Markers& m, Fields u, bool unforced);
  template <int N>
  void single_pass_by_rows(const Markers& m, const double* rho, const double* ux, const double* uy, ForcingResult& r,
                           std::size_t nodes);
  ForcingResult force_single_by_rows(const Markers& m, std::span<const double> rho, Fields u_nof, OutFields f,
                                     bool into_f);
  void slip(const Markers& m, ForcingResult& r);
  void owner_sums(const Markers& m, ForcingResult& r) const;

  Grid grid_;
  ForcingOptions options_;
  // The stencils of the last apply(): by rows for markers of disks on compact fields (the
  // coupled solver's patch), node by node otherwise; the same bits either way.
  Stencils stencils_;
  RowStencils rows_;
  bool by_rows_ = false;
  int dim_ = 2;                                    // components of this pass
  std::array<std::vector<double>, max_dim> ib_f_;  // f_ib of this pass, as large as the largest fields; zero between calls
  std::array<std::vector<double>, max_dim> u_b_, df_;
  std::array<double*, max_dim> spread_to_{};       // where this pass spreads f_ib: ib_f_ or the caller's f
  std::vector<double> rho_b_, ds_active_;
  std::vector<double> slip_;  // slip(): per block of markers, the largest slip and the sum of squares
  std::vector<double> half_over_rho_;  // 1 / (2 rho) per stencil entry of this pass
  std::vector<double> node_half_over_rho_;  // the same per field entry (compact fields)
  std::vector<double> node_terms_;  // u + f_ib / (2 rho), v + ... per field entry, interleaved
  bool compact_ = false;                    // this pass reads node_half_over_rho_
};

}  // namespace ibdem::ib
