// The velocity sets as types: the checks of velocity_set.hpp fire on a broken table (a weight
// moved between two directions, an opposite swapped), and D2Q9 is the table the 2D kernels use.

#include <gtest/gtest.h>

#include "solver/lbm/d2q9.hpp"
#include "solver/lbm/velocity_set.hpp"

namespace {

using ibdem::lbm::D2Q9;
using ibdem::lbm::D3Q19;
using ibdem::lbm::valid_velocity_set;

// D3Q19 with one weight moved from an axis to an edge direction: sum w still holds, the
// moments of first, second and fourth order do not.
struct D3Q19MovedWeight : D3Q19 {
  static constexpr std::array<double, Q> w = [] {
    auto v = D3Q19::w;
    v[1] -= 1.0 / 72.0;
    v[7] += 1.0 / 72.0;
    return v;
  }();
};

// D3Q19 with two opposites swapped.
struct D3Q19SwappedOpposite : D3Q19 {
  static constexpr std::array<int, Q> opposite = [] {
    auto o = D3Q19::opposite;
    o[7] = 10;
    o[10] = 7;
    return o;
  }();
};

TEST(VelocitySet, BothSetsHoldTheirMomentsAndTheChecksFireOnBrokenTables) {
  EXPECT_TRUE(valid_velocity_set<D2Q9>());
  EXPECT_TRUE(valid_velocity_set<D3Q19>());
  EXPECT_FALSE(valid_velocity_set<D3Q19MovedWeight>());
  EXPECT_FALSE(valid_velocity_set<D3Q19SwappedOpposite>());
}

TEST(VelocitySet, D2Q9IsTheTableOfTheTwoDimensionalKernels) {
  namespace t = ibdem::d2q9;
  static_assert(D2Q9::Q == t::Q && D2Q9::cs2 == t::cs2);
  for (int q = 0; q < D2Q9::Q; ++q) {
    EXPECT_EQ(D2Q9::e[q][0], t::ex[q]) << q;
    EXPECT_EQ(D2Q9::e[q][1], t::ey[q]) << q;
    EXPECT_EQ(D2Q9::w[q], t::w[q]) << q;
    EXPECT_EQ(D2Q9::opposite[q], t::opposite[q]) << q;
  }
}

TEST(VelocitySet, D3Q19HasSixAxisAndTwelveEdgeDirections) {
  int axis = 0, edge = 0;
  for (int q = 1; q < D3Q19::Q; ++q) {
    const int n = D3Q19::e[q][0] * D3Q19::e[q][0] + D3Q19::e[q][1] * D3Q19::e[q][1] + D3Q19::e[q][2] * D3Q19::e[q][2];
    if (n == 1) {
      ++axis;
      EXPECT_EQ(D3Q19::w[q], 1.0 / 18.0) << q;
    } else if (n == 2) {
      ++edge;
      EXPECT_EQ(D3Q19::w[q], 1.0 / 36.0) << q;
    }
  }
  EXPECT_EQ(axis, 6);
  EXPECT_EQ(edge, 12);
}

}  // namespace
