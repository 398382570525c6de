#include "solver/ib/delta_kernel.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ibdem::ib {
namespace {

constexpr Kernel kAll[] = {Kernel::Peskin4, Kernel::Roma3, Kernel::Hat2};

// Round-off of sums of at most five terms of order 1 (the square roots cancel to ~1e-16).
constexpr double kRoundOff = 1e-13;

TEST(DeltaKernel, MomentConditionsHoldForEveryKernel) {
  for (Kernel k : kAll) {
    const MomentCheck c = check_moments(k, 4999, kRoundOff);
    EXPECT_TRUE(c.passed) << kernel_name(k) << ": sum " << c.sum_error << " first "
                          << c.first_moment_error << " square " << c.square_sum_error;
  }
}

TEST(DeltaKernel, SquareSumConstants) {
  // METHOD.md §2 (Peskin 2002) for the 4-point function; Roma, Peskin & Berger 1999 for the 3-point.
  EXPECT_EQ(square_sum_constant(Kernel::Peskin4), 3.0 / 8.0);
  EXPECT_EQ(square_sum_constant(Kernel::Roma3), 0.5);
  EXPECT_FALSE(square_sum_constant(Kernel::Hat2).has_value());
  // The hat's square sum varies with the shift (1 at r = 0, 1/2 at r = 1/2), so it is left out
  // of its moment check rather than checked against a wrong constant.
  EXPECT_NEAR(hat2(0.0) * hat2(0.0), 1.0, 0.0);
  EXPECT_NEAR(2.0 * hat2(0.5) * hat2(0.5), 0.5, 0.0);
}

TEST(DeltaKernel, ShownToFailForWrongKernels) {
  // Peskin-4 with its outer branch perturbed by 1 %: the zeroth moment must fail.
  auto perturbed = [](double r) {
    const double a = std::abs(r);
    return a >= 1.0 ? 1.01 * peskin4(r) : peskin4(r);
  };
  const MomentCheck c1 = check_moments(perturbed, 2.0, 3.0 / 8.0);
  EXPECT_FALSE(c1.passed);
  EXPECT_GT(c1.sum_error, 1e-4);
  // Peskin's cosine kernel (1 + cos(pi r / 2)) / 4 has the zeroth moment and even the square
  // sum 3/8, but not the first moment: linear fields are not interpolated exactly.
  auto cosine = [](double r) {
    return std::abs(r) < 2.0 ? 0.25 * (1.0 + std::cos(0.5 * std::numbers::pi * r)) : 0.0;
  };
  const MomentCheck c2 = check_moments(cosine, 2.0, 3.0 / 8.0);
  EXPECT_FALSE(c2.passed);
  EXPECT_LT(c2.sum_error, kRoundOff);
  EXPECT_LT(c2.square_sum_error, kRoundOff);
  EXPECT_GT(c2.first_moment_error, 1e-2);
  // Roma-3 checked against Peskin's constant: the square-sum check fires.
  const MomentCheck c3 = check_moments(roma3, 1.5, 3.0 / 8.0);
  EXPECT_FALSE(c3.passed);
  EXPECT_NEAR(c3.square_sum_error, 0.125, 1e-12);
}

TEST(DeltaKernel, SymmetricAndCompactlySupported) {
  for (Kernel k : kAll) {
    const double w = half_width(k);
    EXPECT_EQ(w, 0.5 * stencil_size(k));
    for (int i = 0; i <= 1000; ++i) {
      const double r = 2.5 * i / 1000.0;
      EXPECT_EQ(delta_1d(k, r), delta_1d(k, -r)) << kernel_name(k) << " r = " << r;
      if (r >= w) {
        EXPECT_EQ(delta_1d(k, r), 0.0) << kernel_name(k) << " r = " << r;
      } else {
        EXPECT_GT(delta_1d(k, r), 0.0) << kernel_name(k) << " r = " << r;
      }
    }
  }
}

TEST(DeltaKernel, ContinuousAtBranchJoinsAndKnownValues) {
  const double e = 1e-12;
  EXPECT_DOUBLE_EQ(peskin4(0.0), 0.5);
  EXPECT_DOUBLE_EQ(peskin4(1.0), 0.25);
  EXPECT_NEAR(peskin4(1.0 - e), peskin4(1.0 + e), 1e-10);
  EXPECT_NEAR(peskin4(2.0 - e), 0.0, 1e-6);
  EXPECT_DOUBLE_EQ(roma3(0.0), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(roma3(0.5), 0.5);
  EXPECT_DOUBLE_EQ(roma3(1.0), 1.0 / 6.0);
  EXPECT_NEAR(roma3(0.5 - e), roma3(0.5 + e), 1e-10);
  EXPECT_NEAR(roma3(1.5 - e), 0.0, 1e-6);
  EXPECT_DOUBLE_EQ(delta_2d(Kernel::Peskin4, 0.0, 1.0), 0.125);
}

TEST(DeltaKernel, NamesRoundTrip) {
  for (Kernel k : kAll) EXPECT_EQ(parse_kernel(kernel_name(k)), k);
  EXPECT_THROW(parse_kernel("gauss"), std::invalid_argument);
}

}  // namespace
}  // namespace ibdem::ib
