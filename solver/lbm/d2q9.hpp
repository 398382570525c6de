#pragma once
// The D2Q9 velocity set (METHOD.md Eq. 2). Ordering, used everywhere in ibdem:
//
//    6   2   5        i : 0 rest, 1 +x, 2 +y, 3 -x, 4 -y, 5 (+x,+y), 6 (-x,+y), 7 (-x,-y), 8 (+x,-y)
//      \ | /
//    3 - 0 - 1        opposite(i) reverses e_i: 1<->3, 2<->4, 5<->7, 6<->8.
//      / | \        x to the right, y up
//    7   4   8

#include <array>

#include "solver/lbm/velocity_set.hpp"

namespace ibdem::d2q9 {

// The table of lbm::D2Q9 (velocity_set.hpp), one array per component, as the hand-unrolled 2D
// kernels read it.
inline constexpr int Q = lbm::D2Q9::Q;
namespace detail {
constexpr std::array<int, Q> component(int a) {
  std::array<int, Q> c{};
  for (int q = 0; q < Q; ++q) c[q] = lbm::D2Q9::e[q][a];
  return c;
}
}  // namespace detail
inline constexpr std::array<int, Q> ex = detail::component(0);
inline constexpr std::array<int, Q> ey = detail::component(1);
inline constexpr std::array<double, Q> w = lbm::D2Q9::w;
inline constexpr std::array<int, Q> opposite = lbm::D2Q9::opposite;
inline constexpr double cs2 = lbm::D2Q9::cs2;  // speed of sound squared, lattice units

// Its moment conditions, opposites and distinct directions: valid_velocity_set<lbm::D2Q9>().

}  // namespace ibdem::d2q9
