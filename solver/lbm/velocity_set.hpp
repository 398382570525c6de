#pragma once
// Velocity sets as types (STYLE.md "The dimension is a parameter"): D, Q, the velocities e_i,
// the weights w_i as exact fractions, the opposite of each direction and c_s^2, with the moment
// conditions that the second-order equilibrium (METHOD.md Eq. 3) needs checked at compile time.
// D2Q9 in the ordering documented in d2q9.hpp, whose per-component arrays the hand-unrolled 2D
// kernels read (they are taken from this table).
//
// D3Q19 ordering: 0 rest; 1-6 the axes +x, -x, +y, -y, +z, -z; 7-18 the twelve edge diagonals in
// pairs (+x+y, -x-y), (+x-y, -x+y), (+x+z, -x-z), (+x-z, -x+z), (+y+z, -y-z), (+y-z, -y+z):
// every direction i >= 1 is followed (odd i) or preceded (even i) by its opposite.

#include <array>
#include <cstddef>

namespace ibdem::lbm {

struct D2Q9 {
  static constexpr int D = 2, Q = 9;
  static constexpr std::array<std::array<int, D>, Q> e = {
      {{0, 0}, {1, 0}, {0, 1}, {-1, 0}, {0, -1}, {1, 1}, {-1, 1}, {-1, -1}, {1, -1}}};
  static constexpr std::array<double, Q> w = {4.0 / 9.0,  1.0 / 9.0,  1.0 / 9.0,  1.0 / 9.0, 1.0 / 9.0,
                                              1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0};
  static constexpr std::array<int, Q> opposite = {0, 3, 4, 1, 2, 7, 8, 5, 6};
  static constexpr double cs2 = 1.0 / 3.0;
};

struct D3Q19 {
  static constexpr int D = 3, Q = 19;
  static constexpr std::array<std::array<int, D>, Q> e = {{{0, 0, 0},
                                                           {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1},
                                                           {1, 1, 0}, {-1, -1, 0}, {1, -1, 0}, {-1, 1, 0},
                                                           {1, 0, 1}, {-1, 0, -1}, {1, 0, -1}, {-1, 0, 1},
                                                           {0, 1, 1}, {0, -1, -1}, {0, 1, -1}, {0, -1, 1}}};
  static constexpr std::array<double, Q> w = {
      1.0 / 3.0,  1.0 / 18.0, 1.0 / 18.0, 1.0 / 18.0, 1.0 / 18.0, 1.0 / 18.0, 1.0 / 18.0,
      1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0,
      1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0, 1.0 / 36.0};
  static constexpr std::array<int, Q> opposite = {0, 2, 1, 4, 3, 6, 5, 8, 7, 10, 9, 12, 11, 14, 13, 16, 15, 18, 17};
  static constexpr double cs2 = 1.0 / 3.0;
};

namespace velocity_set_detail {

constexpr bool near(double a, double b) { return (a - b) < 1e-15 && (b - a) < 1e-15; }
constexpr int delta(int a, int b) { return a == b ? 1 : 0; }

// The weighted moments of the velocities up to fourth order against the isotropic Gaussian ones:
// sum w = 1, sum w e_a = 0, sum w e_a e_b = c_s^2 delta_ab, odd third moments 0, and
// sum w e_a e_b e_c e_d = c_s^4 (delta_ab delta_cd + delta_ac delta_bd + delta_ad delta_bc).
template <class S>
constexpr bool moments_are_isotropic() {
  double s0 = 0.0;
  for (int q = 0; q < S::Q; ++q) s0 += S::w[q];
  if (!near(s0, 1.0)) return false;
  for (int a = 0; a < S::D; ++a) {
    double s1 = 0.0;
    for (int q = 0; q < S::Q; ++q) s1 += S::w[q] * S::e[q][a];
    if (!near(s1, 0.0)) return false;
    for (int b = 0; b < S::D; ++b) {
      double s2 = 0.0;
      for (int q = 0; q < S::Q; ++q) s2 += S::w[q] * S::e[q][a] * S::e[q][b];
      if (!near(s2, S::cs2 * delta(a, b))) return false;
      for (int c = 0; c < S::D; ++c) {
        double s3 = 0.0;
        for (int q = 0; q < S::Q; ++q) s3 += S::w[q] * S::e[q][a] * S::e[q][b] * S::e[q][c];
        if (!near(s3, 0.0)) return false;
        for (int d = 0; d < S::D; ++d) {
          double s4 = 0.0;
          for (int q = 0; q < S::Q; ++q) s4 += S::w[q] * S::e[q][a] * S::e[q][b] * S::e[q][c] * S::e[q][d];
          const int iso = delta(a, b) * delta(c, d) + delta(a, c) * delta(b, d) + delta(a, d) * delta(b, c);
          if (!near(s4, S::cs2 * S::cs2 * iso)) return false;
        }
      }
    }
  }
  return true;
}

template <class S>
constexpr bool opposites_reverse() {
  for (int q = 0; q < S::Q; ++q) {
    if (S::opposite[S::opposite[q]] != q) return false;
    for (int a = 0; a < S::D; ++a)
      if (S::e[S::opposite[q]][a] != -S::e[q][a]) return false;
  }
  return true;
}

template <class S>
constexpr bool directions_distinct() {
  for (int p = 0; p < S::Q; ++p)
    for (int q = p + 1; q < S::Q; ++q) {
      bool same = true;
      for (int a = 0; a < S::D; ++a) same = same && S::e[p][a] == S::e[q][a];
      if (same) return false;
    }
  return true;
}

}  // namespace velocity_set_detail

// Compile-time proof that a set is fit for the second-order equilibrium.
template <class S>
constexpr bool valid_velocity_set() {
  return velocity_set_detail::moments_are_isotropic<S>() && velocity_set_detail::opposites_reverse<S>() &&
         velocity_set_detail::directions_distinct<S>() && S::e[0] == std::array<int, S::D>{};
}

static_assert(valid_velocity_set<D2Q9>(), "D2Q9: moments, opposites, distinct directions, rest first");
static_assert(valid_velocity_set<D3Q19>(), "D3Q19: moments, opposites, distinct directions, rest first");

}  // namespace ibdem::lbm
