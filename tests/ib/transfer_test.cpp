#include "solver/ib/transfer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <vector>

#include <omp.h>

#include "solver/core/parallel.hpp"

namespace ibdem::ib {
namespace {

constexpr Kernel kKernels[] = {Kernel::Peskin4, Kernel::Roma3, Kernel::Hat2};
constexpr WallTreatment kWalls[] = {WallTreatment::Renormalise, WallTreatment::Truncate};

// Sums of a few hundred O(1) products: a relative round-off bound well above 1e-16 * terms.
constexpr double kTransferRoundOff = 1e-12;

enum class Place { Interior, NearWall, AcrossSeam };

struct MarkerLayout {
  Grid grid;
  std::vector<double> x, y;
};

// Markers placed where each property is tested: in the interior (more than two cells from any
// boundary), within two cells of the walls (some beyond the last node, between it and the wall),
// or straddling the periodic seam at x = 0 = nx.
MarkerLayout make_setup(Place place, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  MarkerLayout s;
  s.grid = Grid{40, 30, place == Place::AcrossSeam, false};
  for (int b = 0; b < count; ++b) {
    double x = 0.0, y = 0.0;
    switch (place) {
      case Place::Interior:
        x = 5.0 + 30.0 * u01(rng);
        y = 5.0 + 20.0 * u01(rng);
        break;
      case Place::NearWall:
        // Alternate between the left, right, bottom and top walls, and the corners.
        x = b % 4 == 0 ? 2.5 * u01(rng) : (b % 4 == 1 ? 40.0 - 2.5 * u01(rng) : 5.0 + 30.0 * u01(rng));
        y = b % 4 == 2 ? 2.5 * u01(rng) : (b % 4 == 3 ? 30.0 - 2.5 * u01(rng) : 5.0 + 20.0 * u01(rng));
        if (b % 7 == 0) {
          x = 2.0 * u01(rng);
          y = 30.0 - 2.0 * u01(rng);
        }
        break;
      case Place::AcrossSeam:
        // x in [-2, 2): some wrapped below 0 (a disk crossing the seam keeps unwrapped markers).
        x = -2.0 + 4.0 * u01(rng);
        if (b % 3 == 0) x += 40.0;
        y = 5.0 + 20.0 * u01(rng);
        break;
    }
    s.x.push_back(x);
    s.y.push_back(y);
  }
  return s;
}

std::vector<double> random_field(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> f(n);
  for (double& v : f) v = u(rng);
  return f;
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

double summed(const std::vector<double>& a) {
  double s = 0.0;
  for (double v : a) s += v;
  return s;
}

class TransferTest : public ::testing::TestWithParam<Place> {};

TEST_P(TransferTest, StencilPathMatchesReferencePath) {
  const MarkerLayout s = make_setup(GetParam(), 24, 7);
  const auto field = random_field(s.grid.cells(), 11);
  const auto value = random_field(s.x.size(), 12);
  const std::vector<double> ds(s.x.size(), 0.9);
  for (Kernel k : kKernels)
    for (WallTreatment w : kWalls) {
      const TransferOptions o{k, w};
      Stencils st;
      build_stencils(s.grid, o, s.x, s.y, st);
      std::vector<double> at(s.x.size());
      interpolate(st, field, at);
      std::vector<double> spread_fast(s.grid.cells(), 0.0), spread_ref(s.grid.cells(), 0.0);
      spread(st, value, ds, spread_fast);
      for (std::size_t b = 0; b < s.x.size(); ++b) {
        EXPECT_NEAR(at[b], interpolate_reference(s.grid, o, field, s.x[b], s.y[b]), kTransferRoundOff)
            << kernel_name(k) << " marker " << b;
        spread_reference(s.grid, o, value[b] * ds[b], s.x[b], s.y[b], spread_ref);
      }
      for (std::size_t n = 0; n < spread_ref.size(); ++n)
        ASSERT_NEAR(spread_fast[n], spread_ref[n], kTransferRoundOff) << kernel_name(k) << " node " << n;
    }
}

// Away from walls the weights are the products of the kernel evaluated here one node at a time:
// build_stencils evaluates it for many markers at once in vector registers, and the bits must not
// depend on that (1001 markers: full vectors and a remainder).
TEST(Transfer, StencilWeightsAreTheKernelProductsBitForBit) {
  for (Place place : {Place::Interior, Place::AcrossSeam}) {
    const MarkerLayout s = make_setup(place, 1001, 51);
    for (Kernel k : kKernels) {
      Stencils st;
      build_stencils(s.grid, {k, WallTreatment::Renormalise}, s.x, s.y, st);
      const int n = stencil_size(k);
      for (std::size_t b = 0; b < s.x.size(); ++b) {
        const double sx = s.x[b] - 0.5, sy = s.y[b] - 0.5;
        const int jx = static_cast<int>(std::floor(sx - 0.5 * n)) + 1;
        const int jy = static_cast<int>(std::floor(sy - 0.5 * n)) + 1;
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < n; ++i) {
            const double w = delta_1d(k, sx - (jx + i)) * delta_1d(k, sy - (jy + j));
            ASSERT_EQ(st.weight[b * n * n + j * n + i], w)
                << kernel_name(k) << " marker " << b << " node " << i << ", " << j;
          }
      }
    }
  }
}

// Spreading both components in one pass adds the same terms in the same order as two passes.
TEST_P(TransferTest, SpreadingTwoComponentsInOnePassGivesTheBitsOfTwoPasses) {
  const MarkerLayout s = make_setup(GetParam(), 30, 31);
  auto vx = random_field(s.x.size(), 32);
  const auto vy = random_field(s.x.size(), 33);
  vx[3] = 0.0;  // a marker with one component zero
  std::vector<double> ds(s.x.size(), 0.7);
  ds[5] = 0.0;  // and one left out
  for (Kernel k : kKernels) {
    Stencils st;
    build_stencils(s.grid, {k, WallTreatment::Renormalise}, s.x, s.y, st);
    auto ax = random_field(s.grid.cells(), 34), ay = random_field(s.grid.cells(), 35);
    auto bx = ax, by = ay;
    spread(st, vx, ds, ax);
    spread(st, vy, ds, ay);
    spread(st, vx, vy, ds, bx, by);
    EXPECT_EQ(ax, bx) << kernel_name(k);
    EXPECT_EQ(ay, by) << kernel_name(k);
  }
}

// With a slot map the stencil nodes are the slots of the grid nodes, the weights unchanged.
TEST_P(TransferTest, SlotMapRenumbersTheStencilNodes) {
  const MarkerLayout s = make_setup(GetParam(), 20, 41);
  std::vector<std::uint32_t> slot(s.grid.cells());
  for (std::size_t n = 0; n < slot.size(); ++n) slot[n] = static_cast<std::uint32_t>(slot.size() - 1 - n);
  Stencils grid_st, slot_st;
  build_stencils(s.grid, {}, s.x, s.y, grid_st);
  build_stencils(s.grid, {}, s.x, s.y, slot_st, slot);
  EXPECT_EQ(grid_st.weight, slot_st.weight);
  ASSERT_EQ(grid_st.node.size(), slot_st.node.size());
  for (std::size_t k = 0; k < grid_st.node.size(); ++k) ASSERT_EQ(slot_st.node[k], slot[grid_st.node[k]]);
  EXPECT_THROW(build_stencils(s.grid, {}, s.x, s.y, slot_st, std::span(slot).first(3)), std::invalid_argument);
}

// The stencils by rows hold the nodes and weights of build_stencils, bit for bit, for every
// kernel and wall treatment: with slots in lattice order (rows are runs wherever no wall or seam
// cuts the stencil along x) and numbered backwards (no marker's rows are runs).
TEST_P(TransferTest, StencilsByRowsAreTheNodeByNodeStencils) {
  const MarkerLayout s = make_setup(GetParam(), 60, 43);
  std::vector<std::uint32_t> forward(s.grid.cells()), backward(s.grid.cells());
  for (std::size_t n = 0; n < forward.size(); ++n)
    forward[n] = static_cast<std::uint32_t>(n), backward[n] = static_cast<std::uint32_t>(forward.size() - 1 - n);
  for (const Kernel k : kKernels)
    for (const WallTreatment w : kWalls)
      for (const auto* slot : {&forward, &backward}) {
        const TransferOptions o{k, w};
        Stencils st;
        RowStencils rows;
        build_stencils(s.grid, o, s.x, s.y, st, *slot);
        build_row_stencils(s.grid, o, s.x, s.y, *slot, rows);
        ASSERT_EQ(rows.markers(), st.markers());
        std::size_t regular = 0;
        for (std::size_t b = 0; b < st.markers(); ++b) {
          regular += rows.regular(b);
          int visited = 0;
          rows.for_each_node(b, [&](int e, std::uint32_t n, double weight) {
            ASSERT_EQ(e, visited++);
            ASSERT_EQ(n, st.node[b * st.nodes_per_marker + e]) << "marker " << b << " node " << e;
            ASSERT_EQ(weight, st.weight[b * st.nodes_per_marker + e]) << "marker " << b << " node " << e;
          });
          ASSERT_EQ(visited, st.nodes_per_marker);
        }
        // Interior markers in lattice order are all regular; backwards none is.
        if (slot == &backward) EXPECT_EQ(regular, 0u);
        if (slot == &forward && GetParam() == Place::Interior) EXPECT_EQ(regular, st.markers());
        if (slot == &forward && GetParam() != Place::Interior) EXPECT_GT(regular, 0u);
      }
}

TEST_P(TransferTest, InterpolationAndSpreadingAreAdjoint) {
  // <I u, F ds>_markers = <u, S F>_grid (dx^2 = 1).
  const MarkerLayout s = make_setup(GetParam(), 40, 21);
  const auto u = random_field(s.grid.cells(), 22);
  const auto F = random_field(s.x.size(), 23);
  std::vector<double> ds(s.x.size());
  for (std::size_t b = 0; b < ds.size(); ++b) ds[b] = 0.5 + 0.01 * b;
  for (Kernel k : kKernels)
    for (WallTreatment w : kWalls) {
      Stencils st;
      build_stencils(s.grid, {k, w}, s.x, s.y, st);
      std::vector<double> Iu(s.x.size()), SF(s.grid.cells(), 0.0);
      interpolate(st, u, Iu);
      spread(st, F, ds, SF);
      double lhs = 0.0;
      for (std::size_t b = 0; b < F.size(); ++b) lhs += Iu[b] * F[b] * ds[b];
      const double rhs = dot(u, SF);
      EXPECT_NEAR(lhs, rhs, kTransferRoundOff * (std::abs(lhs) + 1.0)) << kernel_name(k);
    }
}

TEST_P(TransferTest, TotalSpreadForceEqualsTotalMarkerForce) {
  const MarkerLayout s = make_setup(GetParam(), 40, 31);
  const auto F = random_field(s.x.size(), 32);
  const std::vector<double> ds(s.x.size(), 1.3);
  double marker_total = 0.0;
  for (std::size_t b = 0; b < F.size(); ++b) marker_total += F[b] * ds[b];
  for (Kernel k : kKernels) {
    Stencils st;
    build_stencils(s.grid, {k, WallTreatment::Renormalise}, s.x, s.y, st);
    std::vector<double> f(s.grid.cells(), 0.0);
    spread(st, F, ds, f);
    // Renormalised weights sum to 1 for every marker, at walls too.
    EXPECT_NEAR(summed(f), marker_total, kTransferRoundOff) << kernel_name(k);
  }
}

INSTANTIATE_TEST_SUITE_P(Places, TransferTest,
                         ::testing::Values(Place::Interior, Place::NearWall, Place::AcrossSeam),
                         [](const auto& info) {
                           switch (info.param) {
                             case Place::Interior: return "Interior";
                             case Place::NearWall: return "NearWall";
                             case Place::AcrossSeam: return "AcrossSeam";
                           }
                           return "Unknown";
                         });

TEST(Transfer, TruncatedWallsLoseExactlyTheWeightBeyondTheWall) {
  // What holds at a wall without renormalisation: the spread total is short by F ds times the
  // kernel weight that fell beyond the wall, and that loss is really there (> 0).
  const MarkerLayout s = make_setup(Place::NearWall, 40, 41);
  const std::vector<double> F(s.x.size(), 1.0), ds(s.x.size(), 1.0);
  for (Kernel k : kKernels) {
    Stencils st;
    build_stencils(s.grid, {k, WallTreatment::Truncate}, s.x, s.y, st);
    std::vector<double> f(s.grid.cells(), 0.0);
    spread(st, F, ds, f);
    double kept = 0.0;
    for (std::size_t b = 0; b < s.x.size(); ++b) {
      // Full-plane weights of in-domain nodes, computed independently of the stencil code.
      double wx = 0.0, wy = 0.0;
      for (int i = 0; i < s.grid.nx; ++i) wx += delta_1d(k, s.x[b] - (i + 0.5));
      for (int j = 0; j < s.grid.ny; ++j) wy += delta_1d(k, s.y[b] - (j + 0.5));
      kept += wx * wy;
    }
    EXPECT_NEAR(summed(f), kept, kTransferRoundOff) << kernel_name(k);
    EXPECT_LT(summed(f), summed(F) - 1.0) << kernel_name(k);
  }
}

TEST(Transfer, InteriorSpreadingConservesFirstMoment) {
  // sum_x x f(x) = sum_b X_b F_b ds_b in the interior (torque about any point is carried over).
  const MarkerLayout s = make_setup(Place::Interior, 30, 51);
  const auto F = random_field(s.x.size(), 52);
  const std::vector<double> ds(s.x.size(), 1.0);
  for (Kernel k : kKernels) {
    Stencils st;
    build_stencils(s.grid, {k, WallTreatment::Renormalise}, s.x, s.y, st);
    std::vector<double> f(s.grid.cells(), 0.0);
    spread(st, F, ds, f);
    double mx = 0.0, my = 0.0, ex = 0.0, ey = 0.0;
    for (int j = 0; j < s.grid.ny; ++j)
      for (int i = 0; i < s.grid.nx; ++i) {
        mx += (i + 0.5) * f[s.grid.index(i, j)];
        my += (j + 0.5) * f[s.grid.index(i, j)];
      }
    for (std::size_t b = 0; b < F.size(); ++b) {
      ex += s.x[b] * F[b] * ds[b];
      ey += s.y[b] * F[b] * ds[b];
    }
    EXPECT_NEAR(mx, ex, 1e-10) << kernel_name(k);
    EXPECT_NEAR(my, ey, 1e-10) << kernel_name(k);
  }
}

TEST(Transfer, InterpolatesLinearFieldsExactlyInTheInteriorAndConstantsAtWalls) {
  const Grid g{40, 30, false, false};
  std::vector<double> linear(g.cells()), one(g.cells(), 1.0);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) linear[g.index(i, j)] = 0.3 + 0.2 * (i + 0.5) - 0.7 * (j + 0.5);
  const MarkerLayout in = make_setup(Place::Interior, 30, 61);
  const MarkerLayout wall = make_setup(Place::NearWall, 30, 62);
  for (Kernel k : kKernels) {
    Stencils st;
    build_stencils(g, {k, WallTreatment::Renormalise}, in.x, in.y, st);
    std::vector<double> at(in.x.size());
    interpolate(st, linear, at);
    for (std::size_t b = 0; b < at.size(); ++b)
      EXPECT_NEAR(at[b], 0.3 + 0.2 * in.x[b] - 0.7 * in.y[b], 1e-12) << kernel_name(k);
    build_stencils(g, {k, WallTreatment::Renormalise}, wall.x, wall.y, st);
    at.resize(wall.x.size());
    interpolate(st, one, at);
    for (double v : at) EXPECT_NEAR(v, 1.0, 1e-14) << kernel_name(k);
  }
}

TEST(Transfer, PeriodicStencilWrapsAcrossTheSeam) {
  const Grid g{50, 20, true, true};
  const std::vector<double> x = {0.3, 50.3}, y = {19.9, -0.1};  // the same point, twice
  Stencils st;
  build_stencils(g, {Kernel::Peskin4, WallTreatment::Renormalise}, x, y, st);
  ASSERT_EQ(st.nodes_per_marker, 16);
  std::set<int> xs, ys;
  for (int k = 0; k < 16; ++k) {
    xs.insert(static_cast<int>(st.node[k] % 50));
    ys.insert(static_cast<int>(st.node[k] / 50));
    EXPECT_EQ(st.node[k], st.node[16 + k]);
    EXPECT_NEAR(st.weight[k], st.weight[16 + k], 1e-12);
  }
  EXPECT_EQ(xs, (std::set<int>{48, 49, 0, 1}));
  EXPECT_EQ(ys, (std::set<int>{18, 19, 0, 1}));
}

TEST(Transfer, SpreadingFailsConservationWhenWeightsArePerturbed) {
  // The conservation check is shown to fire: scaling one stencil weight breaks sum f = sum F ds.
  const MarkerLayout s = make_setup(Place::Interior, 10, 71);
  const std::vector<double> F(s.x.size(), 1.0), ds(s.x.size(), 1.0);
  Stencils st;
  build_stencils(s.grid, {}, s.x, s.y, st);
  st.weight[5] *= 1.001;
  std::vector<double> f(s.grid.cells(), 0.0);
  spread(st, F, ds, f);
  EXPECT_GT(std::abs(summed(f) - summed(F)), 100 * kTransferRoundOff);
}

// The transfer in a box: the 4 x 4 x 4 (3^3, 2^3) product stencils of a sphere's markers against
// the brute-force kernel at every node, their adjointness, the moments they carry over, and walls
// and seams along z as along x and y.
constexpr double kRoundOff3 = 1e-12;

struct BoxMarkers {
  Grid grid;
  std::vector<double> x, y, z;
};

// Markers spread over a 20 x 16 x 12 box: periodic along x and z, walls at y = 0 and 16; a third
// of them within two cells of a wall or of the seams (z near 0 or 12), the rest anywhere.
BoxMarkers box_markers(int count, unsigned seed, bool walls_in_z = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  BoxMarkers s;
  s.grid = Grid::box(20, 16, 12, true, false, !walls_in_z);
  for (int b = 0; b < count; ++b) {
    s.x.push_back(20.0 * u01(rng));
    s.y.push_back(b % 3 == 0 ? 2.0 * u01(rng) : 16.0 * u01(rng));
    s.z.push_back(b % 3 == 1 ? (b % 2 ? -1.5 + 3.0 * u01(rng) : 12.0 - 2.0 * u01(rng)) : 12.0 * u01(rng));
    if (walls_in_z && s.z.back() < 0.0) s.z.back() += 1.5;
  }
  return s;
}


TEST(Transfer3, StencilsOfABoxAreTheBruteForceKernelAtEveryNode) {
  for (bool walls_in_z : {false, true}) {
    const BoxMarkers s = box_markers(30, 3, walls_in_z);
    const auto field = random_field(s.grid.cells(), 4);
    const auto value = random_field(s.x.size(), 5);
    const std::vector<double> ds(s.x.size(), 1.1);
    for (Kernel k : {Kernel::Peskin4, Kernel::Roma3, Kernel::Hat2})
      for (WallTreatment w : {WallTreatment::Renormalise, WallTreatment::Truncate}) {
        const TransferOptions o{k, w};
        Stencils st;
        build_stencils(s.grid, o, s.x, s.y, s.z, st);
        const int n = stencil_size(k);
        ASSERT_EQ(st.nodes_per_marker, n * n * n);
        std::vector<double> at(s.x.size()), fast(s.grid.cells(), 0.0), ref(s.grid.cells(), 0.0);
        interpolate(st, field, at);
        spread(st, value, ds, fast);
        for (std::size_t b = 0; b < s.x.size(); ++b) {
          EXPECT_NEAR(at[b], interpolate_reference(s.grid, o, field, s.x[b], s.y[b], s.z[b]), kRoundOff3)
              << kernel_name(k) << " marker " << b << (walls_in_z ? " walls in z" : "");
          spread_reference(s.grid, o, value[b] * ds[b], s.x[b], s.y[b], s.z[b], ref);
        }
        for (std::size_t i = 0; i < ref.size(); ++i) ASSERT_NEAR(fast[i], ref[i], kRoundOff3) << kernel_name(k);
      }
  }
}

// <I u, F ds> = <u, S F> to round-off (spreading is interpolation's transpose), and with the
// renormalised walls every marker's weights sum to one: the force the fluid receives is the
// markers' total, and a linear field away from walls is interpolated exactly (first moments).
TEST(Transfer3, SpreadIsTheTransposeAndCarriesTheTotalAndTheFirstMoment) {
  const BoxMarkers s = box_markers(40, 8);
  const auto field = random_field(s.grid.cells(), 9);
  const auto value = random_field(s.x.size(), 10);
  const std::vector<double> ds(s.x.size(), 0.7);
  Stencils st;
  build_stencils(s.grid, {Kernel::Peskin4, WallTreatment::Renormalise}, s.x, s.y, s.z, st);
  std::vector<double> at(s.x.size()), spread_field(s.grid.cells(), 0.0);
  interpolate(st, field, at);
  spread(st, value, ds, spread_field);
  double lhs = 0.0, rhs = 0.0, total = 0.0, spread_total = 0.0;
  for (std::size_t b = 0; b < at.size(); ++b) lhs += at[b] * value[b] * ds[b], total += value[b] * ds[b];
  for (std::size_t i = 0; i < field.size(); ++i) rhs += field[i] * spread_field[i], spread_total += spread_field[i];
  EXPECT_NEAR(lhs, rhs, 1e-12 * (std::abs(lhs) + 1.0));
  EXPECT_NEAR(spread_total, total, 1e-12);
  // u(x, y, z) = 0.3 x - 0.2 y + 0.5 z + 1 at interior markers (the linear field has no seam).
  std::vector<double> linear(s.grid.cells());
  for (int k = 0; k < s.grid.nz; ++k)
    for (int j = 0; j < s.grid.ny; ++j)
      for (int i = 0; i < s.grid.nx; ++i)
        linear[s.grid.index(i, j, k)] = 0.3 * (i + 0.5) - 0.2 * (j + 0.5) + 0.5 * (k + 0.5) + 1.0;
  std::vector<double> xi, yi, zi;
  for (double x = 3.3; x < 17.0; x += 2.9)
    for (double z = 2.7; z < 9.5; z += 1.7) xi.push_back(x), yi.push_back(4.0 + 0.5 * z), zi.push_back(z);
  build_stencils(s.grid, {Kernel::Peskin4, WallTreatment::Renormalise}, xi, yi, zi, st);
  std::vector<double> li(xi.size());
  interpolate(st, linear, li);
  for (std::size_t b = 0; b < xi.size(); ++b)
    EXPECT_NEAR(li[b], 0.3 * xi[b] - 0.2 * yi[b] + 0.5 * zi[b] + 1.0, 1e-12) << "marker " << b;
}

// Three components spread in one pass give each field the bits of its own one-component pass.
TEST(Transfer3, SpreadingThreeComponentsInOnePassGivesTheBitsOfThreePasses) {
  const BoxMarkers s = box_markers(25, 12);
  std::vector<double> v[3] = {random_field(25, 13), random_field(25, 14), random_field(25, 15)};
  v[1][3] = 0.0, v[2][3] = 0.0, v[0][7] = 0.0;  // markers with some components zero
  const std::vector<double> ds(25, 0.8);
  Stencils st;
  build_stencils(s.grid, {Kernel::Peskin4, WallTreatment::Renormalise}, s.x, s.y, s.z, st);
  std::vector<double> one[3], all[3];
  for (int c = 0; c < 3; ++c) {
    one[c].assign(s.grid.cells(), 0.0);
    all[c].assign(s.grid.cells(), 0.0);
    spread(st, v[c], ds, one[c]);
  }
  const std::span<const double> values[3] = {v[0], v[1], v[2]};
  const std::span<double> fields[3] = {all[0], all[1], all[2]};
  spread(st, values, ds, fields);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(one[c], all[c]) << "component " << c;
}

// Enough markers for the threaded spreading (each thread a range of the field's entries, every
// marker's sums into it in the markers' order): one and two threads give the same bits, with
// markers across the seams and walls (stencils whose entries are not in order) and some
// components zero.
TEST(Transfer3, SpreadingOnTwoThreadsGivesTheBitsOfOne) {
  const int count = 3000;
  ASSERT_GE(count, parallel_min_markers);
  const BoxMarkers s = box_markers(count, 21);
  std::vector<double> v[3] = {random_field(count, 22), random_field(count, 23), random_field(count, 24)};
  for (int b = 0; b < count; b += 7) v[b % 3][b] = 0.0;
  const std::vector<double> ds(count, 0.9);
  Stencils st;
  build_stencils(s.grid, {Kernel::Peskin4, WallTreatment::Renormalise}, s.x, s.y, s.z, st);
  const std::span<const double> values[3] = {v[0], v[1], v[2]};
  std::vector<double> out[2][3];
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    for (auto& f : out[threads - 1]) f.assign(s.grid.cells(), 0.0);
    const std::span<double> fields[3] = {out[threads - 1][0], out[threads - 1][1], out[threads - 1][2]};
    spread(st, values, ds, fields);
  }
  omp_set_num_threads(1);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(out[0][c], out[1][c]) << "component " << c;
}

TEST(Transfer3, MarkersAndGridMustAgreeOnTheDimension) {
  const std::vector<double> x{3.0}, y{3.0}, z{3.0};
  Stencils st;
  EXPECT_THROW(build_stencils(Grid{10, 10, true, true}, {}, x, y, z, st), std::invalid_argument);
  EXPECT_THROW(build_stencils(Grid::box(10, 10, 10, true, true, true), {}, x, y, st), std::invalid_argument);
}

}  // namespace
}  // namespace ibdem::ib
