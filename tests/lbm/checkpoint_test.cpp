// Checkpoint of lbm::Lattice (save/load through solver/core/archive.hpp): a run stopped
// half-way, saved, loaded into a freshly constructed lattice (same grid, tau and sides, nothing
// else set) and continued ends with every population bit-identical to the run that went
// straight through.  The lattices have walls, a velocity inlet, a pressure outlet at a density
// other than the default, a body force, and a force density field (immersed-boundary-like:
// added before each step, cleared after) that is non-empty at the moment of saving, for both
// step kernels and both collision operators.  Loading into another grid, tau, collision or set of
// sides throws.

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "random_state.hpp"
#include "solver/core/archive.hpp"
#include "solver/lbm/lattice.hpp"

namespace ibdem::lbm {
namespace {

constexpr double kTau = 0.8;
constexpr int kSteps = 200;

struct Scenario {
  const char* name;
  Grid grid;
  BoundarySpec sides;
  StepKernel kernel;
  Collision collision = {};
  int half = kSteps / 2;  // the step of the checkpoint: odd leaves the in-place kernel swapped
};

BoundarySpec channel_sides() {
  BoundarySpec s;  // walls on bottom and top
  s.left = BoundaryKind::velocity_inlet;
  s.right = BoundaryKind::pressure_outlet;
  return s;
}

BoundarySpec lid_sides() {  // periodic in x, wall below, tangentially moving lid above
  BoundarySpec s;
  s.left = s.right = BoundaryKind::periodic;
  s.top = BoundaryKind::velocity_inlet;
  return s;
}

void PrintTo(const Scenario& s, std::ostream* os) { *os << s.name; }

std::vector<Scenario> setups() {
  const Collision trt{Relaxation::trt, 0.25};
  return {{"channel_fused", {24, 13, false, false}, channel_sides(), StepKernel::fused},
          {"channel_reference", {24, 13, false, false}, channel_sides(), StepKernel::reference},
          {"lid_fused", {20, 11, true, false}, lid_sides(), StepKernel::fused},
          {"lid_reference", {20, 11, true, false}, lid_sides(), StepKernel::reference},
          {"channel_fused_trt", {24, 13, false, false}, channel_sides(), StepKernel::fused, trt},
          {"lid_reference_trt", {20, 11, true, false}, lid_sides(), StepKernel::reference, trt},
          {"channel_in_place", {24, 13, false, false}, channel_sides(), StepKernel::in_place},
          {"channel_in_place_swapped", {24, 13, false, false}, channel_sides(), StepKernel::in_place, {}, 101},
          {"lid_in_place_trt_swapped", {20, 11, true, false}, lid_sides(), StepKernel::in_place, trt, 101}};
}

// What a case would configure once: the fresh lattice of a resumed run gets only grid, tau
// and sides (and not even the kernel), so everything else must come from the checkpoint.
Lattice configured(const Scenario& s) {
  Lattice lat(s.grid, kTau, s.sides, s.collision);
  lat.set_kernel(s.kernel);
  testing::randomise(lat, 11);
  lat.set_body_force_density(2e-6, -1e-6);
  if (s.sides.left == BoundaryKind::velocity_inlet) {
    const double H = s.grid.ny;
    lat.set_inlet_velocity(Side::left, [H](double y) { return Vec2(0.04 * y * (H - y) / (H * H), 0.002); });
    lat.set_outlet_density(Side::right, 1.01);
  } else {
    lat.set_inlet_velocity(Side::top, [](double x) { return Vec2(0.02 + 0.0005 * x, 0.0); });
  }
  return lat;
}

// Forcing of step k, as the immersed boundary adds it; clearing follows the step.
void add_forcing(Lattice& lat, int k) { testing::random_forces(lat, 1000 + k, 30, 1e-4); }

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// Number of populations whose bits differ.
int differing_populations(const Lattice& a, const Lattice& b) {
  int n = 0;
  const Grid& g = a.grid();
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x)
      for (int q = 0; q < d2q9::Q; ++q) n += same_bits(a.population(q, x, y), b.population(q, x, y)) ? 0 : 1;
  return n;
}

int differing_force_density(const Lattice& a, const Lattice& b) {
  int n = 0;
  const Grid& g = a.grid();
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x)
      n += same_bits(a.force_density_x(x, y), b.force_density_x(x, y)) &&
                   same_bits(a.force_density_y(x, y), b.force_density_y(x, y))
               ? 0
               : 1;
  return n;
}

// Steps k in [from, to): add forcing, step, clear.
void run(Lattice& lat, int from, int to) {
  for (int k = from; k < to; ++k) {
    add_forcing(lat, k);
    lat.step();
    lat.clear_force_density();
  }
}

std::string checkpoint_of(const Lattice& lat) {
  Archive ar;
  lat.save(ar);
  return ar.finish();
}

class LatticeCheckpoint : public ::testing::TestWithParam<Scenario> {};

TEST_P(LatticeCheckpoint, ResumedRunIsBitIdenticalToStraightRun) {
  const Scenario& s = GetParam();
  const int half = s.half;
  Lattice straight = configured(s);
  run(straight, 0, kSteps);
  ASSERT_FALSE(straight.check_health(0.9, 1.1).has_value());

  // Stopped after adding the forcing of step `half`: the force field is part of the state.
  Lattice first = configured(s);
  run(first, 0, half);
  add_forcing(first, half);
  const std::string bytes = checkpoint_of(first);

  Lattice resumed(s.grid, kTau, s.sides, s.collision);
  Reader in(bytes);
  resumed.load(in);
  in.expect_end();
  EXPECT_EQ(resumed.kernel(), s.kernel);
  EXPECT_EQ(first.swapped(), s.kernel == StepKernel::in_place && half % 2 == 1);
  EXPECT_EQ(resumed.swapped(), first.swapped());
  EXPECT_EQ(differing_populations(resumed, first), 0);
  EXPECT_EQ(differing_force_density(resumed, first), 0);
  EXPECT_EQ(checkpoint_of(resumed), bytes);  // save(load(x)) == x
  resumed.step();
  resumed.clear_force_density();
  run(resumed, half + 1, kSteps);

  EXPECT_EQ(differing_populations(resumed, straight), 0);
  EXPECT_EQ(differing_force_density(resumed, straight), 0);
  EXPECT_EQ(checkpoint_of(resumed), checkpoint_of(straight));
}

TEST_P(LatticeCheckpoint, ControlsShowTheForcingAndTheBoundaryDataMatter) {
  // Without the force field of the saving moment, or without the inlet data, the continued
  // run differs: the identity above depends on them travelling in the checkpoint.
  const Scenario& s = GetParam();
  const int half = s.half;
  Lattice straight = configured(s);
  run(straight, 0, kSteps);
  Lattice first = configured(s);
  run(first, 0, half);
  add_forcing(first, half);

  Lattice no_force = first;
  no_force.clear_force_density();
  no_force.step();
  run(no_force, half + 1, kSteps);
  EXPECT_GT(differing_populations(no_force, straight), 0);

  Lattice no_inlet = first;
  const bool channel = s.sides.left == BoundaryKind::velocity_inlet;
  const Side side = channel ? Side::left : Side::top;
  const std::size_t n = channel ? s.grid.ny : s.grid.nx;
  no_inlet.set_inlet_velocity(side, std::vector<double>(n, 0.0), std::vector<double>(n, 0.0));
  no_inlet.step();
  no_inlet.clear_force_density();
  run(no_inlet, half + 1, kSteps);
  EXPECT_GT(differing_populations(no_inlet, straight), 0);
}

INSTANTIATE_TEST_SUITE_P(Setups, LatticeCheckpoint, ::testing::ValuesIn(setups()),
                         [](const ::testing::TestParamInfo<Scenario>& i) { return std::string(i.param.name); });

void expect_load_error(Lattice& lat, const std::string& bytes, const std::string& fragment) {
  Reader in(bytes);
  try {
    lat.load(in);
    ADD_FAILURE() << "load did not throw; expected \"" << fragment << "\"";
  } catch (const ArchiveError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(LatticeCheckpointErrors, OtherGridTauOrSidesThrowAndLeaveTheLatticeUnchanged) {
  const Scenario s = setups()[0];
  Lattice saved = configured(s);
  add_forcing(saved, 0);
  const std::string bytes = checkpoint_of(saved);

  Lattice wider(Grid{25, 13, false, false}, kTau, s.sides);
  expect_load_error(wider, bytes, "grid 24 x 13 in the checkpoint, 25 x 13 here");

  Lattice other_tau(s.grid, std::nextafter(kTau, 1.0), s.sides);  // one ulp is another fluid
  const std::string before = checkpoint_of(other_tau);
  expect_load_error(other_tau, bytes, "tau");
  EXPECT_EQ(checkpoint_of(other_tau), before);

  BoundarySpec walls;
  Lattice closed(s.grid, kTau, walls);
  expect_load_error(closed, bytes, "boundary kind on the left side");

  Lattice periodic(Grid{24, 13, true, false}, kTau, lid_sides());
  expect_load_error(periodic, bytes, "periodicity");

  Lattice trt(s.grid, kTau, s.sides, Collision{Relaxation::trt, 3.0 / 16.0});
  expect_load_error(trt, bytes, "relaxation bgk in the checkpoint, trt here");
  const std::string trt_bytes = checkpoint_of(trt);
  Lattice other_magic(s.grid, kTau, s.sides, Collision{Relaxation::trt, 0.25});
  expect_load_error(other_magic, trt_bytes, "TRT magic parameter");
}

TEST(LatticeCheckpointErrors, AnotherObjectsArchiveIsRejected) {
  Archive ar;
  ar.section("dem.System", 1);
  const std::string bytes = ar.finish();
  Lattice lat(Grid{4, 4, false, false}, kTau, BoundarySpec{});
  expect_load_error(lat, bytes, "expected section \"lbm.Lattice\"");
}

}  // namespace
}  // namespace ibdem::lbm
