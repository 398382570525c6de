#pragma once
// What the sphere runs share (verification/run/held_spheres_run.cpp, settling_sphere_run.cpp):
// the nodes of a box lattice near spheres of immersed-boundary markers, on which the direct
// forcing works (rho and the unforced velocity read from the lattice, the forcing's force density
// handed back); the one sphere of a periodic cubic cell; the flux through a plane of the box.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "solver/core/grid.hpp"
#include "solver/core/units.hpp"
#include "solver/core/vec3.hpp"
#include "solver/ib/delta_kernel.hpp"
#include "solver/ib/direct_forcing.hpp"
#include "solver/ib/markers.hpp"
#include "solver/lbm/lattice.hpp"
#include "solver/parallel/block_runs.hpp"
#include "verification/run/case.hpp"

namespace ibdem {

// The nodes of a box lattice that the stencils of markers on spheres reach, and those inside
// them that the fluid inside a sphere reads, as runs of consecutive x along the lattice's rows.
// A node that is not in the patch has the slot `none`, which the forcing refuses.
struct Patch {
  struct Run {
    int y, z, x0, count;
    std::size_t first;  // patch entry of node x0
  };
  static constexpr std::uint32_t none = 0xffffffffu;

  // Markers on spheres of radii `shells` about `centre`, and the nodes within `cover` of it (0:
  // none; for_each_sphere_cell's cells of a sphere of radius R have their nodes within
  // R + sqrt(3) / 2).
  struct Ball {
    Vec3 centre = Vec3::Zero();
    std::vector<double> shells;
    double cover = 0.0;
  };

  explicit Patch(const Grid& g) : grid(g), slot(g.cells(), none) {}
  // (Re)builds the patch: every node that a stencil of `kernel` about a marker on a ball's shells
  // can reach (minimum image across the periodic sides, none beyond a wall) and every node within
  // a ball's cover, each node once, runs and entries in the grid's order; the fields resized and
  // f zeroed.
  void build(std::span<const Ball> balls, ib::Kernel kernel);
  void build(const Ball& ball, ib::Kernel kernel);
  // rho and u^nof = (sum_i e_i f_i + f_body / 2) / rho on the patch.
  void read_moments(const lbm::Lattice3& lat);
  // The same from the blocks that step the lattice on several processes: each rank's own nodes
  // of the patch, gathered on every rank (collective; solver/parallel/block_runs.hpp).
  void read_moments(const parallel::BlockLattice<lbm::Lattice3>& blocks);
  // From `blocks` if given, else from `lat` (the runs' before-step callbacks).
  void read_moments(const lbm::Lattice3& lat, const parallel::BlockLattice<lbm::Lattice3>* blocks) {
    if (blocks) read_moments(*blocks);
    else read_moments(lat);
  }
  // The direct forcing of `markers` on the patch's rho and u^nof, its force density left in f.
  ib::ForcingResult force(ib::DirectForcing& forcing, const ib::Markers& markers);
  // Adds f to the lattice's force density and zeroes it.
  void hand_force(lbm::Lattice3& lat);

  Grid grid;
  std::vector<std::uint32_t> slot;  // grid index -> patch entry
  std::vector<Run> runs;
  std::size_t size = 0;
  std::vector<double> rho;
  std::array<std::vector<double>, 3> u, f;

 private:
  // build()'s parts: a ball's nodes along each axis, and its nodes of one plane.
  struct BallAxes {
    std::array<std::vector<int>, 3> axis;
    std::array<std::vector<double>, 3> offset;
    std::vector<int> plane_of;
    double largest = 0.0;  // the largest shell
  };
  void axes_of(const Ball& ball, double half_side, BallAxes& ax) const;
  void add_plane(const Ball& ball, const BallAxes& ax, std::size_t k, double half_side, std::vector<std::size_t>& rows);
  void runs_from_spans();

  // build: the x range of the taken nodes per row (y + ny z; empty between builds) and the rows
  // with any.
  struct RowSpan {
    int lo = std::numeric_limits<int>::max(), hi = -1;
  };
  parallel::RunBuffers buffers_;  // read_moments from blocks
  bool f_zero_ = true;            // f is zero at every entry (no force() since the last hand_force)
  std::vector<RowSpan> spans_;
  std::vector<std::size_t> rows_;
  std::vector<BallAxes> axes_;
};

// The one sphere of a case in a periodic cubic cell: its radius, the cell's side and the solid
// fraction (physical), and its centre in lattice coordinates.
struct CellSphere {
  const ParticleSpec* particle = nullptr;
  double radius = 0.0, cell = 0.0, fraction = 0.0;
  Vec3 centre_lu = Vec3::Zero();
};
CellSphere cell_sphere(const CaseSpec& c, const LatticeUnits& u);

// Mean lattice velocity along `axis` through the lattice plane across it farthest from `centre`
// (lattice coordinates), half a cell away along that axis.
double plane_flux(const lbm::Lattice3& lat, int axis, const Vec3& centre);

}  // namespace ibdem
