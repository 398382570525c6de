#pragma once
// Fluid momentum inside a disk on the lattice: the internal-fluid terms of the hydrodynamic
// force and torque (METHOD.md §3; Kempe & Fröhlich 2012).  The sums of
// ib::disk_fluid_moments (the reference, cell by cell), evaluated faster for the per-step use of
// the coupled solver: the solid fraction alpha of ib::cell_solid_fraction is exactly 1 for a cell
// whose four corners are inside the disk and exactly 0 for one whose corners are all outside, so
// its square roots are needed only for the cells with corners on both sides of the interface, and
// the whole cells of a row are summed in partial sums.  They agree with the reference to rounding
// (regrouped sums, |corner - centre| as a square root of a fused sum of squares instead of
// std::hypot), not bit for bit.

#include <cstdint>
#include <span>

#include "solver/core/grid.hpp"
#include "solver/core/vec2.hpp"
#include "solver/ib/solid_fraction.hpp"

namespace ibdem::coupling {

// Sum over the cells the disk covers of alpha, alpha rho u and alpha rho (x - X_p) x u
// (the lever arm from the disk centre to the node).  rho, ux, uy are grid-sized (Grid::index);
// only the covered cells are read.  Along periodic axes the disk wraps; along walled axes cells
// beyond the domain are not counted.
ib::DiskFluidMoments fluid_moments_in_disk(const Grid& grid, const Vec2& centre, double radius,
                                           std::span<const double> rho, std::span<const double> ux,
                                           std::span<const double> uy);
// The same sums on fields that hold only the nodes near the disk: node n of the grid is entry
// slot[n] of rho, ux and uy (slot has grid.cells() entries; every covered cell needs one).
ib::DiskFluidMoments fluid_moments_in_disk(const Grid& grid, const Vec2& centre, double radius,
                                           std::span<const std::uint32_t> slot,
                                           std::span<const double> rho, std::span<const double> ux,
                                           std::span<const double> uy);
// The velocity with a force density's half step, u = ux + fx / (2 rho) (ux, uy: the velocity
// without it), given by its fields and 1 / (2 rho), all of one size.
struct ForcedVelocity {
  std::span<const double> ux, uy, fx, fy, half_over_rho;
};
// The sums above on fields of the nodes near the disk with that velocity, formed node by node:
// the same bits as the sums on a field of u itself.
ib::DiskFluidMoments fluid_moments_in_disk(const Grid& grid, const Vec2& centre, double radius,
                                           std::span<const std::uint32_t> slot, std::span<const double> rho,
                                           const ForcedVelocity& u);

}  // namespace ibdem::coupling
