// The fused sweep and the in-place one against the reference q-loop (STYLE.md "fast path,
// reference path"): all start from one random near-equilibrium state, get the same random force
// density field each step and must agree to a few ulps, on every boundary kind and at every
// corner combination used, with either collision operator (BGK, and TRT at the magic parameter
// 3/16 with tau- far from tau).  The in-place sweep does the fused sweep's arithmetic on the same
// values, so the two give the same bits, in either of its layouts.  The same tests run on the
// plane lattice (D2Q9, its hand-unrolled sweep) and on the three-dimensional one (D3Q19, the
// generic sweep), with the edges and corners of a box.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <ostream>
#include <string>
#include <tuple>
#include <utility>

#include "solver/lbm/lattice.hpp"
#include "tests/lbm/random_state.hpp"

namespace {

using ibdem::Grid;
using ibdem::Vec2;
using ibdem::lbm::BoundaryKind;
using ibdem::lbm::BoundarySpec;
using ibdem::lbm::Collision;
using ibdem::lbm::Relaxation;
using ibdem::lbm::Lattice;
using ibdem::lbm::Lattice3;
using ibdem::lbm::Side;
using ibdem::lbm::StepKernel;

constexpr BoundaryKind P = BoundaryKind::periodic;
constexpr BoundaryKind W = BoundaryKind::wall;
constexpr BoundaryKind I = BoundaryKind::velocity_inlet;
constexpr BoundaryKind O = BoundaryKind::pressure_outlet;

struct Config {
  std::string name;
  BoundarySpec sides;
  bool body_force;
};
void PrintTo(const Config& c, std::ostream* os) { *os << c.name; }

// Largest difference over all populations, in units of eps * w_q (the ulp of a population of
// direction q near rho = 1).
template <class L>
double max_ulps(const L& a, const L& b) {
  double worst = 0.0;
  const Grid& g = a.grid();
  for (int z = 0; z < g.nz; ++z)
    for (int y = 0; y < g.ny; ++y)
      for (int x = 0; x < g.nx; ++x)
        for (int q = 0; q < L::Q; ++q) {
          const double d = std::abs(a.population(q, x, y, z) - b.population(q, x, y, z));
          worst = std::max(worst, d / (std::numeric_limits<double>::epsilon() * L::Set::w[q]));
        }
  return worst;
}

void set_boundary_data(Lattice& lat) {
  for (Side s : {Side::left, Side::right, Side::bottom, Side::top}) {
    if (lat.sides().of(s) == I)
      lat.set_inlet_velocity(s, [s](double t) {
        return Vec2(0.04 * std::sin(0.3 * t + static_cast<int>(s)), 0.02 * std::cos(0.7 * t));
      });
    if (lat.sides().of(s) == O) lat.set_outlet_density(s, 1.0 + 0.003 * (static_cast<int>(s) + 1));
  }
}

void set_boundary_data(Lattice3& lat) {
  for (int si = 0; si < 6; ++si) {
    const Side s = static_cast<Side>(si);
    if (lat.sides().of(s) == I)
      lat.set_inlet_velocity(s, std::function<Lattice3::Vec(double, double)>([si](double a, double b) {
        return Lattice3::Vec(0.04 * std::sin(0.3 * a + si), 0.02 * std::cos(0.7 * b), 0.01 * std::sin(0.5 * (a + b)));
      }));
    if (lat.sides().of(s) == O) lat.set_outlet_density(s, 1.0 + 0.003 * (si + 1));
  }
}

using Param = std::tuple<Config, Relaxation, StepKernel>;
class Equivalence : public ::testing::TestWithParam<Param> {};

// A lattice with the random state and boundary data of every test here (nz = 1: a plane one).
template <class L = Lattice>
L random_lattice(const Config& c, Relaxation relaxation, int nx, int ny, int nz = 1) {
  const Grid g = L::D == 2 ? Grid{nx, ny, c.sides.left == P, c.sides.bottom == P}
                           : Grid::box(nx, ny, nz, c.sides.left == P, c.sides.bottom == P, c.sides.back == P);
  L lat(g, 0.62, c.sides, Collision{relaxation, 3.0 / 16.0});
  ibdem::lbm::testing::randomise(lat, 7);
  set_boundary_data(lat);
  if (c.body_force) {
    const double body[3] = {2e-5, -1e-5, 5e-6};
    lat.set_body_force_density(Eigen::Map<const typename L::Vec>(body));
  }
  return lat;
}

// The same random force density field on each lattice, then one step of each.
template <class L>
void step_all(std::initializer_list<L*> lattices, int s) {
  for (L* lat : lattices) {
    lat->clear_force_density();
    ibdem::lbm::testing::random_forces(*lat, 40 + s, 60, 1e-3);
    lat->step();
  }
}

// Steps `kernel` and the reference kernel from the same random state on grid nx x ny (x nz) and
// checks the largest difference after each step.  tau = 0.62: TRT's tau- = 1/2 + (3/16)/0.12 =
// 2.06, so the two rates differ by a factor of 3.3 and a part relaxed at the wrong rate cannot hide.
template <class L = Lattice>
void expect_equivalent(const Config& c, Relaxation relaxation, StepKernel kernel, int nx, int ny, int nz = 1) {
  L fused = random_lattice<L>(c, relaxation, nx, ny, nz);
  L ref = fused;
  fused.set_kernel(kernel);
  ref.set_kernel(StepKernel::reference);

  // The two kernels group the same sums differently (unrolled sums and keep * f + omega f^eq
  // against f - omega (f - f^eq)), so one step may differ by a few roundings of terms of size w_q;
  // the non-equilibrium part of a difference is damped by |1 - omega| < 1 each step, but the
  // conserved moments (mass, momentum) are streamed undamped, so the roundings of successive
  // steps add up: the bound grows linearly, 16 ulps per step (4.5 seen in one step).  An indexing or boundary mistake
  // shows up as 1e10 ulps or more.
  constexpr double ulps_per_step = 16.0;
  for (int s = 0; s < 5; ++s) {
    step_all<L>({&fused, &ref}, s);
    const double ulps = max_ulps(fused, ref);
    EXPECT_LE(ulps, ulps_per_step * (s + 1)) << c.name << " on " << nx << " x " << ny << " x " << nz << ", step " << s;
    if (nx == 23 && ny == 17) ::testing::Test::RecordProperty("max_ulps_step_" + std::to_string(s), std::to_string(ulps));
  }
}

TEST_P(Equivalence, MatchesReferenceToAFewUlps) {
  const auto& [config, relaxation, kernel] = GetParam();
  expect_equivalent(config, relaxation, kernel, 23, 17);
}

// Rows of one, two and three nodes: the fused sweep's end nodes coincide with, or border, the
// inside of the row, and a one-node-wide axis wraps onto itself.
TEST_P(Equivalence, ThinLatticesMatchReference) {
  const auto& [config, relaxation, kernel] = GetParam();
  for (const auto& [nx, ny] : {std::pair{1, 6}, {2, 6}, {3, 5}, {6, 1}, {6, 2}, {6, 3}})
    expect_equivalent(config, relaxation, kernel, nx, ny);
}

// The in-place sweep against the fused one, bit for bit after every step (both layouts), on the
// sizes above; then, from the swapped layout, a switch to the fused kernel puts the populations
// back in place and the two carry on with the same bits.
class InPlace : public ::testing::TestWithParam<std::tuple<Config, Relaxation>> {};

TEST_P(InPlace, GivesTheFusedBitsInBothLayouts) {
  const auto& [config, relaxation] = GetParam();
  for (const auto& [nx, ny] : {std::pair{23, 17}, {1, 6}, {2, 6}, {3, 5}, {6, 1}, {6, 2}, {6, 3}}) {
    Lattice fused = random_lattice(config, relaxation, nx, ny);
    Lattice in_place = fused;
    in_place.set_kernel(StepKernel::in_place);
    for (int s = 0; s < 5; ++s) {
      step_all<Lattice>({&fused, &in_place}, s);
      ASSERT_EQ(in_place.swapped(), s % 2 == 0);
      ASSERT_EQ(max_ulps(fused, in_place), 0.0) << config.name << " on " << nx << " x " << ny << ", step " << s;
    }
    in_place.set_kernel(StepKernel::fused);
    EXPECT_FALSE(in_place.swapped());
    step_all<Lattice>({&fused, &in_place}, 5);
    EXPECT_EQ(max_ulps(fused, in_place), 0.0) << config.name << " on " << nx << " x " << ny << ", after the switch";
  }
}

// The row pointers the immersed boundary reads patches through give population() on their range,
// in both layouts, on every row; the swapped layout leaves edge rows and end nodes to population().
TEST_P(InPlace, RowSourcesGivePopulationOnTheirRange) {
  const auto& [config, relaxation] = GetParam();
  Lattice lat = random_lattice(config, relaxation, 23, 17);
  lat.set_kernel(StepKernel::in_place);
  for (int s = 0; s < 2; ++s) {
    step_all<Lattice>({&lat}, s);
    for (int y = 0; y < 17; ++y) {
      const double* src[ibdem::d2q9::Q];
      const auto [lo, hi] = lat.row_sources(y, src);
      const bool inside_row = y > 0 && y < 16;
      EXPECT_EQ(lo, lat.swapped() ? 1 : 0);
      EXPECT_EQ(hi, lat.swapped() ? (inside_row ? 21 : 0) : 22);
      for (int x = lo; x <= hi; ++x)
        for (int q = 0; q < ibdem::d2q9::Q; ++q)
          ASSERT_EQ(src[q][x], lat.population(q, x, y)) << "q " << q << " at (" << x << ", " << y << "), step " << s;
    }
  }
}

// Every boundary kind and every corner combination used.
auto configs() {
  return ::testing::Values(Config{"periodic", {P, P, P, P}, false},
                           Config{"periodic_body_force", {P, P, P, P}, true},
                           Config{"walls", {W, W, W, W}, false},
                           Config{"walls_body_force", {W, W, W, W}, true},
                           Config{"channel_x", {P, P, W, W}, true},
                           Config{"channel_y", {W, W, P, P}, false},
                           Config{"inlet_outlet_x", {I, O, W, W}, false},
                           Config{"inlet_outlet_y", {W, W, I, O}, false},
                           Config{"outlet_inlet_lid", {O, I, W, I}, false},
                           Config{"inlet_outlet_periodic_y", {I, O, P, P}, true},
                           Config{"outlets_all_round", {O, O, O, O}, false});
}

std::string relaxation_name(Relaxation r) { return r == Relaxation::trt ? "_trt" : "_bgk"; }

INSTANTIATE_TEST_SUITE_P(
    Boundaries, Equivalence,
    ::testing::Combine(configs(), ::testing::Values(Relaxation::bgk, Relaxation::trt),
                       ::testing::Values(StepKernel::fused, StepKernel::in_place)),
    [](const auto& info) {
      return std::get<0>(info.param).name + relaxation_name(std::get<1>(info.param)) +
             (std::get<2>(info.param) == StepKernel::in_place ? "_in_place" : "_fused");
    });

INSTANTIATE_TEST_SUITE_P(
    Boundaries, InPlace, ::testing::Combine(configs(), ::testing::Values(Relaxation::bgk, Relaxation::trt)),
    [](const auto& info) { return std::get<0>(info.param).name + relaxation_name(std::get<1>(info.param)); });

}  // namespace

// ---- Three dimensions (D3Q19): the generic sweep, the box's faces, edges and corners ----

class Equivalence3 : public ::testing::TestWithParam<Param> {};

TEST_P(Equivalence3, MatchesReferenceToAFewUlps) {
  const auto& [config, relaxation, kernel] = GetParam();
  expect_equivalent<Lattice3>(config, relaxation, kernel, 11, 9, 7);
}

// Thin boxes: rows of one to three nodes, and one-node-wide y or z axes that wrap onto themselves
// or have both walls on the same node.
TEST_P(Equivalence3, ThinBoxesMatchReference) {
  const auto& [config, relaxation, kernel] = GetParam();
  for (const auto& [nx, ny, nz] : {std::tuple{1, 5, 4}, {2, 4, 3}, {3, 4, 5}, {6, 1, 3}, {5, 3, 1}, {4, 2, 2}})
    expect_equivalent<Lattice3>(config, relaxation, kernel, nx, ny, nz);
}

// In place against the fused sweep, bit for bit in both layouts, then back to the fused kernel.
class InPlace3 : public ::testing::TestWithParam<std::tuple<Config, Relaxation>> {};

TEST_P(InPlace3, GivesTheFusedBitsInBothLayouts) {
  const auto& [config, relaxation] = GetParam();
  for (const auto& [nx, ny, nz] : {std::tuple{11, 9, 7}, {1, 5, 4}, {3, 4, 5}, {5, 3, 1}}) {
    Lattice3 fused = random_lattice<Lattice3>(config, relaxation, nx, ny, nz);
    Lattice3 in_place = fused;
    fused.set_kernel(StepKernel::fused);
    in_place.set_kernel(StepKernel::in_place);
    for (int s = 0; s < 4; ++s) {
      step_all<Lattice3>({&fused, &in_place}, s);
      ASSERT_EQ(in_place.swapped(), s % 2 == 0);
      ASSERT_EQ(max_ulps(fused, in_place), 0.0) << config.name << " on " << nx << " x " << ny << " x " << nz << ", step " << s;
    }
    in_place.set_kernel(StepKernel::fused);
    step_all<Lattice3>({&fused, &in_place}, 4);
    EXPECT_EQ(max_ulps(fused, in_place), 0.0) << config.name << ", after the switch";
  }
}

// Row pointers in both layouts on every row of a box, as in the plane.
TEST_P(InPlace3, RowSourcesGivePopulationOnTheirRange) {
  const auto& [config, relaxation] = GetParam();
  Lattice3 lat = random_lattice<Lattice3>(config, relaxation, 8, 6, 5);
  lat.set_kernel(StepKernel::in_place);
  for (int s = 0; s < 2; ++s) {
    step_all<Lattice3>({&lat}, s);
    for (int row = 0; row < 6 * 5; ++row) {
      const double* src[Lattice3::Q];
      const auto [lo, hi] = lat.row_sources(row, src);
      const int y = row % 6, z = row / 6;
      const bool inside_row = y > 0 && y < 5 && z > 0 && z < 4;
      EXPECT_EQ(lo, lat.swapped() ? 1 : 0);
      EXPECT_EQ(hi, lat.swapped() ? (inside_row ? 6 : 0) : 7);
      for (int x = lo; x <= hi; ++x)
        for (int q = 0; q < Lattice3::Q; ++q)
          ASSERT_EQ(src[q][x], lat.population(q, x, y, z)) << "q " << q << " at (" << x << ", " << y << ", " << z << ")";
    }
  }
}

// Faces of every kind, the edges and corners where they meet.
auto configs3() {
  // left, right, bottom, top, back, front
  return ::testing::Values(Config{"periodic", {P, P, P, P, P, P}, true},
                           Config{"walls", {W, W, W, W, W, W}, false},
                           Config{"walls_body_force", {W, W, W, W, W, W}, true},
                           Config{"duct_x", {P, P, W, W, W, W}, true},
                           Config{"slab_z", {P, P, P, P, W, W}, true},
                           Config{"inlet_outlet_x", {I, O, W, W, W, W}, false},
                           Config{"inlet_outlet_z", {W, W, P, P, I, O}, false},
                           Config{"lid_outlets", {O, O, W, I, P, P}, false},
                           Config{"outlets_all_round", {O, O, O, O, O, O}, false});
}

INSTANTIATE_TEST_SUITE_P(
    Boxes, Equivalence3,
    ::testing::Combine(configs3(), ::testing::Values(Relaxation::bgk, Relaxation::trt),
                       ::testing::Values(StepKernel::fused, StepKernel::in_place)),
    [](const auto& info) {
      return std::get<0>(info.param).name + relaxation_name(std::get<1>(info.param)) +
             (std::get<2>(info.param) == StepKernel::in_place ? "_in_place" : "_fused");
    });

INSTANTIATE_TEST_SUITE_P(
    Boxes, InPlace3, ::testing::Combine(configs3(), ::testing::Values(Relaxation::bgk, Relaxation::trt)),
    [](const auto& info) { return std::get<0>(info.param).name + relaxation_name(std::get<1>(info.param)); });
