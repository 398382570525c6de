#pragma once
// Regularised delta functions of the immersed boundary, in lattice units (h = dx = 1).
// The two-dimensional kernel is the tensor product D(x - X) = d(x - X) d(y - Y) (METHOD.md Eq. 15).
//
// Every kernel here satisfies the discrete moment conditions for any shift r:
//   sum_j d(r - j) = 1                (total force and momentum are carried over exactly)
//   sum_j (r - j) d(r - j) = 0        (torque and linear fields are carried over exactly)
// and, where noted, sum_j d(r - j)^2 = const (the interaction of a marker with itself does not
// depend on where it sits in its cell, Peskin 2002 §6).

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "solver/core/mul_add.hpp"

namespace ibdem::ib {

enum class Kernel {
  Peskin4,  // Peskin's 4-point function, METHOD.md Eq. 16; sum d^2 = 3/8
  Roma3,    // Roma, Peskin & Berger 1999, 3-point function; sum d^2 = 1/2
  Hat2,     // linear hat (bilinear interpolation); sum d^2 is not constant
};

// The kernels evaluate every branch and select one (the square root of a branch not taken may
// be NaN and is discarded), so that a loop over many markers vectorises; the value is that of the
// branch alone. The fused multiply-adds are those GCC's default -ffp-contract=fast made of the
// plain formulas, written out so that the scalar and the vectorised evaluation give the same bits
// wherever they are compiled (4a and 2a are exact, so 4a a is rounded once).

// Peskin's 4-point function (Eq. 16).
inline double peskin4(double r) {
  const double a = std::abs(r);
  // 1 + 4a - 4a^2 and -7 + 12a - 4a^2
  const double inner = 0.125 * ((3.0 - 2.0 * a) + std::sqrt(mul_add(-a, 4.0 * a, 1.0 + 4.0 * a)));
  const double outer = 0.125 * ((5.0 - 2.0 * a) - std::sqrt(mul_add(-a, 4.0 * a, mul_add(12.0, a, -7.0))));
  return a < 1.0 ? inner : (a < 2.0 ? outer : 0.0);
}

// Roma, Peskin & Berger (1999), J. Comput. Phys. 153, 509-534: the narrowest kernel with the
// zeroth and first moment conditions and a constant square sum.
inline double roma3(double r) {
  const double a = std::abs(r);
  const double b = 1.0 - a;
  // (1 + sqrt(1 - 3a^2)) / 3 and (5 - 3a - sqrt(1 - 3b^2)) / 6
  const double inner = (1.0 + std::sqrt(mul_add(-3.0 * a, a, 1.0))) / 3.0;
  const double outer = (mul_add(-3.0, a, 5.0) - std::sqrt(mul_add(-3.0 * b, b, 1.0))) / 6.0;
  return a <= 0.5 ? inner : (a < 1.5 ? outer : 0.0);
}

inline double hat2(double r) {
  const double a = std::abs(r);
  return a < 1.0 ? 1.0 - a : 0.0;
}

// Number of lattice nodes per axis that a kernel can touch; the support is |r| < size/2.
constexpr int stencil_size(Kernel k) {
  switch (k) {
    case Kernel::Peskin4: return 4;
    case Kernel::Roma3: return 3;
    case Kernel::Hat2: return 2;
  }
  return 4;
}
constexpr int max_stencil_size = 4;

constexpr double half_width(Kernel k) { return 0.5 * stencil_size(k); }

// sum_j d(r - j)^2 where it is independent of r.
inline std::optional<double> square_sum_constant(Kernel k) {
  switch (k) {
    case Kernel::Peskin4: return 3.0 / 8.0;
    case Kernel::Roma3: return 0.5;
    case Kernel::Hat2: return std::nullopt;
  }
  return std::nullopt;
}

inline double delta_1d(Kernel k, double r) {
  switch (k) {
    case Kernel::Peskin4: return peskin4(r);
    case Kernel::Roma3: return roma3(r);
    case Kernel::Hat2: return hat2(r);
  }
  return 0.0;
}

// D(x - X) of Eq. 15 with h = 1.
inline double delta_2d(Kernel k, double rx, double ry) { return delta_1d(k, rx) * delta_1d(k, ry); }

inline std::string_view kernel_name(Kernel k) {
  switch (k) {
    case Kernel::Peskin4: return "peskin4";
    case Kernel::Roma3: return "roma3";
    case Kernel::Hat2: return "hat2";
  }
  return "?";
}

inline Kernel parse_kernel(std::string_view name) {
  for (Kernel k : {Kernel::Peskin4, Kernel::Roma3, Kernel::Hat2})
    if (kernel_name(k) == name) return k;
  throw std::invalid_argument("unknown delta kernel '" + std::string(name) +
                              "' (allowed: peskin4, roma3, hat2)");
}

// Largest deviation from the moment conditions over a set of shifts, for any candidate kernel d
// with support |r| < support. This is the property the kernels are held to, written as a
// function so that a test can also show it rejecting a wrong kernel.
struct MomentCheck {
  double sum_error = 0.0;           // max_r |sum_j d(r - j) - 1|
  double first_moment_error = 0.0;  // max_r |sum_j (r - j) d(r - j)|
  double square_sum_error = 0.0;    // max_r |sum_j d(r - j)^2 - expected|, 0 if not checked
  bool passed = false;
};

template <class D>
MomentCheck check_moments(D&& d, double support, std::optional<double> expected_square_sum,
                          int shifts = 997, double tolerance = 1e-12) {
  MomentCheck c;
  const int reach = static_cast<int>(std::ceil(support)) + 1;
  auto at_shift = [&](double r) {
    double s0 = 0.0, s1 = 0.0, s2 = 0.0;
    for (int j = -reach; j <= reach + 1; ++j) {
      const double v = d(r - j);
      s0 += v;
      s1 += (r - j) * v;
      s2 += v * v;
    }
    c.sum_error = std::max(c.sum_error, std::abs(s0 - 1.0));
    c.first_moment_error = std::max(c.first_moment_error, std::abs(s1));
    if (expected_square_sum)
      c.square_sum_error = std::max(c.square_sum_error, std::abs(s2 - *expected_square_sum));
  };
  // The sums are periodic in r with period 1, so shifts in [0, 1) cover every case; r = 1/2
  // (where the branches of Roma3 and the hat meet) is added to the uniform sample.
  for (int i = 0; i < shifts; ++i) at_shift(static_cast<double>(i) / shifts);
  at_shift(0.5);
  c.passed = c.sum_error <= tolerance && c.first_moment_error <= tolerance &&
             c.square_sum_error <= tolerance;
  return c;
}

inline MomentCheck check_moments(Kernel k, int shifts = 997, double tolerance = 1e-12) {
  return check_moments([k](double r) { return delta_1d(k, r); }, half_width(k),
                       square_sum_constant(k), shifts, tolerance);
}

}  // namespace ibdem::ib
