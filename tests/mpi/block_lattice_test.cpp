// The lattice stepped in blocks on however many ranks this runs on (mpirun -n N, ctest label
// mpi) against the whole lattice stepped on each rank alone: after every number of steps, odd
// (the in-place kernel's swapped layout) and even, every stored population of the gathered
// blocks equals the whole lattice's bit for bit, for every decomposition of the lattice into N
// blocks, with and without stepping rows while the halo is in flight, every kernel and both
// collision operators, on plane and box lattices with walls,
// periodic sides, a velocity inlet with a profile and a pressure outlet.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "solver/lbm/lattice.hpp"
#include "solver/parallel/block_lattice.hpp"
#include "solver/parallel/communicator.hpp"
#include "solver/parallel/decomposition.hpp"

namespace ibdem::parallel {
namespace {

using lbm::BoundaryKind;

// Every decomposition of g into size() blocks at least `halo` wide.
std::vector<Decomposition> all_decompositions(const Grid& g) {
  std::vector<Decomposition> out;
  const int n = size();
  for (int bx = 1; bx <= n; ++bx)
    for (int by = 1; by <= n; ++by)
      for (int bz = 1; bz <= (g.nz > 1 ? n : 1); ++bz) {
        if (bx * by * bz != n) continue;
        try {
          out.push_back(decompose(g, n, {bx, by, bz}));
        } catch (const std::invalid_argument&) {
        }
      }
  return out;
}

// Populations off equilibrium, different at every node and direction (deterministic).
template <class L>
void perturb(L& lat) {
  const Grid& g = lat.grid();
  for (int z = 0; z < g.nz; ++z)
    for (int y = 0; y < g.ny; ++y)
      for (int x = 0; x < g.nx; ++x)
        for (int q = 0; q < L::Q; ++q) {
          const double s = std::sin(0.7 * x + 1.3 * y + 0.9 * z + 0.37 * q);
          lat.set_population(q, x, y, z, lat.population(q, x, y, z) * (1.0 + 0.02 * s));
        }
}

// The whole lattice and its blocks stepped side by side; the gathered state checked on rank 0
// after each of `steps` steps.  force(whole, step), if set, puts a force field into the whole
// lattice before each step, which the blocks copy.
template <class L>
void expect_blocks_equal_whole(const L& initial, int steps, const std::string& what,
                               const std::function<void(L&, int)>& force = {}) {
  for (const Decomposition& d : all_decompositions(initial.grid()))
    for (bool overlap : {true, false}) {
      L whole = initial;
      L gathered = initial;
      BlockLattice<L> blocks(initial, d, rank());
      blocks.set_overlap(overlap);
      for (int s = 1; s <= steps; ++s) {
        if (force) {
          force(whole, s);
          blocks.copy_force_field(whole);
        }
        whole.step();
        blocks.step();
        blocks.gather(gathered);
        if (!is_root()) continue;
        const std::size_t n = L::Q * whole.cells();
        // EXPECT, not ASSERT: rank 0 returning early would leave the others waiting for it.
        EXPECT_EQ(gathered.swapped(), whole.swapped());
        EXPECT_EQ(std::memcmp(gathered.stored_populations(), whole.stored_populations(), n * sizeof(double)), 0)
            << what << ", blocks " << d.describe(L::D) << (overlap ? "" : " without overlap") << ", after step " << s;
      }
    }
}

lbm::Lattice channel(lbm::StepKernel k, lbm::Relaxation r) {
  // 23 x 17: inlet left with a parabola, outlet right at a raised density, walls below and above.
  const Grid g{23, 17};
  lbm::BoundarySpec sides;
  sides.left = BoundaryKind::velocity_inlet;
  sides.right = BoundaryKind::pressure_outlet;
  lbm::Lattice lat(g, 0.7, sides, lbm::Collision{r, 3.0 / 16.0});
  lat.set_kernel(k);
  lat.set_inlet_velocity(lbm::Side::left, [&](double y) { return Vec2(0.04 * y * (g.ny - y) / 72.0, 0.003); });
  lat.set_outlet_density(lbm::Side::right, 1.01);
  lat.set_body_force_density(1e-5, -2e-6);
  perturb(lat);
  return lat;
}

TEST(BlockLattice, PlaneChannelWithInletAndOutlet) {
  for (auto k : {lbm::StepKernel::in_place, lbm::StepKernel::fused, lbm::StepKernel::reference})
    for (auto r : {lbm::Relaxation::bgk, lbm::Relaxation::trt})
      expect_blocks_equal_whole(channel(k, r), 7, std::string(lbm::kernel_name(k)) + (r == lbm::Relaxation::trt ? " trt" : " bgk"));
}

TEST(BlockLattice, FromTheSwappedLayout) {
  // A checkpoint of an odd step of the in-place kernel: the blocks start from its stored slots.
  for (auto r : {lbm::Relaxation::bgk, lbm::Relaxation::trt}) {
    lbm::Lattice lat = channel(lbm::StepKernel::in_place, r);
    lat.step();
    EXPECT_TRUE(lat.swapped());
    expect_blocks_equal_whole(lat, 6, "from the swapped layout");
  }
}

TEST(BlockLattice, ForceFieldOfImmersedBodies) {
  // Rows with runs of force and zeros inside them (the patch of a body), moving from step to
  // step; the blocks take the whole lattice's field and its forced ranges.
  const auto force = [](lbm::Lattice& lat, int step) {
    lat.clear_force_density();
    for (int y = 3 + step % 3; y < 11 + step % 3; ++y) {
      std::vector<double> fx(9, 0.0), fy(9, 0.0);
      for (int i = 0; i < 9; ++i)
        if (i != 4) fx[i] = 1e-4 * std::sin(0.3 * i + y + step), fy[i] = -2e-4 * std::cos(0.2 * i + y);
      lat.add_force_density_run(y, 5 + step % 4, 9, fx.data(), fy.data());
    }
  };
  for (auto k : {lbm::StepKernel::in_place, lbm::StepKernel::fused}) {
    lbm::Lattice lat = channel(k, lbm::Relaxation::trt);
    lat.set_body_force_density(0.0, 0.0);  // else the whole lattice is forced anyway
    expect_blocks_equal_whole<lbm::Lattice>(lat, 7, std::string("force field ") + lbm::kernel_name(k), force);
  }
  lbm::Lattice periodic(Grid{19, 14, true, true}, 0.9, lbm::BoundarySpec::from_grid(Grid{19, 14, true, true}));
  perturb(periodic);
  expect_blocks_equal_whole<lbm::Lattice>(periodic, 6, "force field periodic", force);
}

TEST(BlockLattice, InletThatChangesAndARegionGathered) {
  // An inflow ramp: the whole lattice's inlet profile changes before every step and the blocks
  // take it (copy_boundary_values); after every step only a box of nodes is gathered, which
  // must hold the whole lattice's populations while every node outside it keeps what it held.
  const std::array<int, 3> lo{0, 3, 0}, hi{15, 12, 1};
  for (auto k : {lbm::StepKernel::in_place, lbm::StepKernel::fused})
    for (const Decomposition& d : all_decompositions(Grid{23, 17})) {
      lbm::Lattice whole = channel(k, lbm::Relaxation::bgk);
      BlockLattice<lbm::Lattice> blocks(whole, d, rank());
      lbm::Lattice gathered = whole;
      const std::vector<double> before(gathered.stored_populations(),
                                       gathered.stored_populations() + lbm::Lattice::Q * gathered.cells());
      for (int s = 1; s <= 5; ++s) {
        const double ramp = 1.0 + 0.1 * s;
        whole.set_inlet_velocity(lbm::Side::left, [&](double y) { return Vec2(ramp * 0.04 * y * (17 - y) / 72.0, 0.0); });
        blocks.copy_boundary_values(whole);
        whole.step();
        blocks.step();
        blocks.gather(gathered, lo, hi);
        if (!is_root()) continue;
        int inside = 0, outside = 0;
        for (int y = 0; y < 17; ++y)
          for (int x = 0; x < 23; ++x) {
            const bool in = x >= lo[0] && x < hi[0] && y >= lo[1] && y < hi[1];
            for (int q = 0; q < lbm::Lattice::Q; ++q) {
              const std::size_t i = gathered.pop_index(q, gathered.grid().index(x, y));
              const double want = in ? whole.stored_populations()[whole.pop_index(q, whole.grid().index(x, y))] : before[i];
              if (gathered.stored_populations()[i] != want) ++(in ? inside : outside);
            }
          }
        EXPECT_EQ(inside, 0) << lbm::kernel_name(k) << ", blocks " << d.describe(2) << ", after step " << s;
        EXPECT_EQ(outside, 0) << lbm::kernel_name(k) << ", blocks " << d.describe(2) << ", after step " << s;
      }
    }
}

TEST(BlockLattice, PlanePeriodic) {
  // Periodic both ways: a block borders the last along each cut axis (with two blocks, the
  // same neighbour on both sides).
  lbm::Lattice lat(Grid{19, 14, true, true}, 0.9, lbm::BoundarySpec::from_grid(Grid{19, 14, true, true}));
  lat.set_body_force_density(2e-5, 1e-5);
  perturb(lat);
  expect_blocks_equal_whole(lat, 6, "periodic in_place");
  lat.set_kernel(lbm::StepKernel::fused);
  expect_blocks_equal_whole(lat, 5, "periodic fused");
}

TEST(BlockLattice, BoxWithInletOutletAndPeriodicSide) {
  // 10 x 9 x 12: periodic x, walls along y, inlet at the back (z = 0) and outlet at the front.
  const Grid g = Grid::box(10, 9, 12, true, false, false);
  lbm::BoundarySpec sides = lbm::BoundarySpec::from_grid(g);
  sides.back = BoundaryKind::velocity_inlet;
  sides.front = BoundaryKind::pressure_outlet;
  for (auto k : {lbm::StepKernel::in_place, lbm::StepKernel::fused}) {
    lbm::Lattice3 lat(g, 0.8, sides, lbm::Collision{lbm::Relaxation::trt, 0.25});
    lat.set_kernel(k);
    lat.set_inlet_velocity(lbm::Side::back, [](double x, double y) {
      return lbm::Lattice3::Vec(0.001 * x, 0.0, 0.01 * y * (9.0 - y) / 20.0);
    });
    lat.set_outlet_density(lbm::Side::front, 0.995);
    lat.set_body_force_density(lbm::Lattice3::Vec(1e-5, 0.0, 3e-6));
    perturb(lat);
    expect_blocks_equal_whole(lat, 5, std::string("box ") + lbm::kernel_name(k));
  }
}

}  // namespace
}  // namespace ibdem::parallel

int main(int argc, char** argv) {
  ibdem::parallel::Session mpi(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  // Rank 0 reports; the others run every test with it (the steps and gathers are collective).
  if (!ibdem::parallel::is_root()) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  return RUN_ALL_TESTS();
}
