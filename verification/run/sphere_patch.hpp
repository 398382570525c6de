#pragma once
// What the sphere runs share (verification/run/held_spheres_run.cpp, settling_sphere_run.cpp):
// the nodes of a box lattice near spheres of immersed-boundary markers, on which the direct
// forcing works (rho and the unforced velocity read from the lattice, the forcing's force density
// handed back); the one sphere of a periodic cubic cell; the flux through a plane of the box.

#include <array>
#include <cstddef>
#include <cstdint>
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

// Every node of a marker's stencil lies within half_width sqrt(3) of it (plus a margin).
double stencil_reach(ib::Kernel kernel);

// The nodes within `reach` of spheres about one centre (radii `shells`, minimum image across the
// periodic sides, none beyond a wall; with `inside` also every node inside the largest), as runs of consecutive x
// along the lattice's rows.  A node that is not in the patch has the slot `none`, which the
// forcing refuses.
struct Patch {
  struct Run {
    int y, z, x0, count;
    std::size_t first;  // patch entry of node x0
  };
  static constexpr std::uint32_t none = 0xffffffffu;

  // Spheres about one centre: the shells' radii (markers within `reach` of any).
  struct Ball {
    Vec3 centre = Vec3::Zero();
    std::vector<double> shells;
  };

  explicit Patch(const Grid& g) : grid(g), slot(g.cells(), none) {}
  // (Re)builds the patch about `centre` (lattice coordinates); the fields are resized and f zeroed.
  void build(const Vec3& centre, const std::vector<double>& shells, double reach, bool inside);
  // The same about several balls: the union of their nodes, each node once, runs in the grid's
  // order (with one ball, the order of the loop above).
  void build(std::span<const Ball> balls, double reach, bool inside);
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
  void add_ball(const Ball& ball, double reach, bool inside);

  parallel::RunBuffers buffers_;  // read_moments from blocks
  std::vector<std::size_t> nodes_;  // build: grid indices of the patch in their order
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
