#pragma once
// The D2Q9 velocity set (METHOD.md Eq. 2). Ordering, used everywhere in ibdem:
//
//    6   2   5        i : 0 rest, 1 +x, 2 +y, 3 -x, 4 -y, 5 (+x,+y), 6 (-x,+y), 7 (-x,-y), 8 (+x,-y)
//      \ | /
//    3 - 0 - 1        opposite(i) reverses e_i: 1<->3, 2<->4, 5<->7, 6<->8.
//      / | \        x to the right, y up
//    7   4   8

#include <array>

namespace ibdem::d2q9 {

inline constexpr int Q = 9;
inline constexpr std::array<int, Q> ex = {0, 1, 0, -1, 0, 1, -1, -1, 1};
inline constexpr std::array<int, Q> ey = {0, 0, 1, 0, -1, 1, 1, -1, -1};
inline constexpr std::array<double, Q> w = {4.0 / 9.0,  1.0 / 9.0,  1.0 / 9.0,
                                            1.0 / 9.0,  1.0 / 9.0,  1.0 / 36.0,
                                            1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0};
inline constexpr std::array<int, Q> opposite = {0, 3, 4, 1, 2, 7, 8, 5, 6};
inline constexpr double cs2 = 1.0 / 3.0;  // speed of sound squared, lattice units

namespace detail {
constexpr double sum_w() {
  double s = 0.0;
  for (int i = 0; i < Q; ++i) s += w[i];
  return s;
}
constexpr double sum_we(int a) {
  double s = 0.0;
  for (int i = 0; i < Q; ++i) s += w[i] * (a == 0 ? ex[i] : ey[i]);
  return s;
}
constexpr double sum_wee(int a, int b) {
  double s = 0.0;
  for (int i = 0; i < Q; ++i) s += w[i] * (a == 0 ? ex[i] : ey[i]) * (b == 0 ? ex[i] : ey[i]);
  return s;
}
constexpr bool opposites_reverse() {
  for (int i = 0; i < Q; ++i)
    if (ex[opposite[i]] != -ex[i] || ey[opposite[i]] != -ey[i]) return false;
  return true;
}
constexpr bool near(double a, double b) { return (a - b) < 1e-15 && (b - a) < 1e-15; }
}  // namespace detail

static_assert(detail::near(detail::sum_w(), 1.0), "sum w = 1");
static_assert(detail::near(detail::sum_we(0), 0.0) && detail::near(detail::sum_we(1), 0.0),
              "sum w e = 0");
static_assert(detail::near(detail::sum_wee(0, 0), cs2) && detail::near(detail::sum_wee(1, 1), cs2) &&
                  detail::near(detail::sum_wee(0, 1), 0.0),
              "sum w e e = c_s^2 I");
static_assert(detail::opposites_reverse(), "opposite(i) reverses e_i");

}  // namespace ibdem::d2q9
