// A single head-on impact must give back what the contact law was calibrated from (METHOD.md
// §4, BENCHMARKS.md A1–A5): the rebound speed ratio e_n, the contact duration T_c = π/ω_d and
// the peak overlap δ_max = (δ_max/R) R_eq, and the integrator must be second order in Δt.
//
// Error scale.  For a second-order integrator the relative errors of e_n, T_c and δ_max are
// C (ω_0 Δt)² with C of order one.  Measured over eight positions of the first touch within a
// step (worst case), for e_n ∈ {0.1, 0.5, 0.75, 1} at 100 steps per contact
// ((ω_0 Δt)² = 1.5e-3 at e_n = 0.1, 1.0e-3 at e_n = 1): C_e ≤ 1.4 (largest at e_n = 0.1, where
// γ_n Δt is largest), C_T ≤ 0.4, C_δ ≤ 0.6.  δ_max is read at the steps, which alone costs up to
// ½(ω_d Δt/2)² ≈ 0.12 (ω_0 Δt)² (that is all of the error at e_n = 1).  The checks below bound
// e_n by 2 (ω_0 Δt)² and T_c, δ_max by (ω_0 Δt)²: a first-order defect (error ∝ ω_0 Δt, ~30
// times larger at 100 steps) cannot pass them.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "impact.hpp"

namespace ibdem::dem {
namespace {

using testing::head_on_impact;
using testing::ImpactResult;

constexpr int kPhases = 8;

struct WorstErrors {
  double restitution = 0.0, duration = 0.0, overlap = 0.0;
  double scale = 0.0;  // (ω_0 Δt)²
};

WorstErrors worst_over_phases(double e, int steps, bool wall, double u0 = 1.0) {
  WorstErrors w;
  for (int k = 0; k < kPhases; ++k) {
    const ImpactResult r = head_on_impact(e, steps, (k + 0.5) / kPhases, wall, u0);
    EXPECT_EQ(r.episodes, 1);
    // The contact log's e_n is the same quantity, read at the interpolated exit crossing.
    EXPECT_NEAR(r.logged_restitution, r.restitution, 1e-12);
    w.restitution = std::max(w.restitution, std::abs(r.restitution / e - 1.0));
    w.duration = std::max(w.duration, std::abs(r.duration / r.duration_target - 1.0));
    w.overlap = std::max(w.overlap, std::abs(r.max_overlap / r.overlap_target - 1.0));
    w.scale = (r.omega0 * r.dt) * (r.omega0 * r.dt);
  }
  return w;
}

void expect_calibration_recovered(bool wall) {
  for (double e : {0.1, 0.5, 0.75, 1.0}) {
    SCOPED_TRACE(std::string(wall ? "disk-wall" : "disk-disk") + ", e_n = " + std::to_string(e));
    const WorstErrors w = worst_over_phases(e, 100, wall);
    EXPECT_LE(w.restitution, 2.0 * w.scale);
    EXPECT_LE(w.duration, w.scale);
    EXPECT_LE(w.overlap, w.scale);
    std::printf("  %s e_n=%.2f at 100 steps/contact: |de/e|=%.2e |dT/T_c|=%.2e |dd/d_max|=%.2e "
                "(w0 dt)^2=%.2e\n", wall ? "wall" : "disk", e, w.restitution, w.duration, w.overlap,
                w.scale);
  }
}

TEST(Impact, DiskDiskRecoversRestitutionDurationAndPeakOverlap) { expect_calibration_recovered(false); }

TEST(Impact, DiskWallRecoversRestitutionDurationAndPeakOverlap) { expect_calibration_recovered(true); }

// The problem has no scale of its own: at U = U_0 the relative errors are the same for any U_0
// (the paper's V_1x = 0.1 … 10), so the calibration holds at every impact speed of Table 1–2.
TEST(Impact, CalibrationHoldsAtEveryImpactSpeed) {
  const WorstErrors ref = worst_over_phases(0.75, 100, false, 1.0);
  for (double u0 : {0.1, 0.5, 10.0}) {
    SCOPED_TRACE("U_0 = " + std::to_string(u0));
    const WorstErrors w = worst_over_phases(0.75, 100, false, u0);
    EXPECT_NEAR(w.restitution, ref.restitution, 1e-9);
    EXPECT_NEAR(w.duration, ref.duration, 1e-9);
    EXPECT_NEAR(w.overlap, ref.overlap, 1e-9);
  }
}

// Least-squares slope of log(error) against log(Δt) (Eigen QR on the design matrix [1, log Δt]).
double observed_order(const std::vector<double>& dt, const std::vector<double>& err) {
  const int n = static_cast<int>(dt.size());
  Eigen::MatrixXd a(n, 2);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    a(i, 0) = 1.0;
    a(i, 1) = std::log(dt[i]);
    b(i) = std::log(err[i]);
  }
  const Eigen::VectorXd x = a.colPivHouseholderQr().solve(b);
  return x(1);
}

// BENCHMARKS.md A5.  The damping force jumps at first touch; without the zero-crossing
// treatment the e_n error is first order.  Order ≈ 2 is asserted as |p − 2| ≤ 0.25: a
// first-order component would pull the fitted slope towards 1 over this range.
TEST(Impact, RestitutionErrorIsSecondOrderForInelasticImpacts) {
  const std::vector<int> steps = {25, 50, 100, 200, 400};
  for (double e : {0.1, 0.5, 0.75}) {
    for (bool wall : {false, true}) {
      SCOPED_TRACE(std::string(wall ? "disk-wall" : "disk-disk") + ", e_n = " + std::to_string(e));
      std::vector<double> dt, err_e, err_t;
      for (int n : steps) {
        const WorstErrors w = worst_over_phases(e, n, wall);
        dt.push_back(1.0 / n);
        err_e.push_back(w.restitution);
        err_t.push_back(w.duration);
      }
      const double p_e = observed_order(dt, err_e), p_t = observed_order(dt, err_t);
      std::printf("  %s e_n=%.2f: observed order of e_n error %.3f, of T_c error %.3f\n",
                  wall ? "wall" : "disk", e, p_e, p_t);
      EXPECT_NEAR(p_e, 2.0, 0.25);
      EXPECT_NEAR(p_t, 2.0, 0.25);
    }
  }
}

// Elastic impact: the scheme is time-symmetric there, and the e_n error falls at least at
// second order (it is far smaller than the inelastic one); T_c stays second order.
TEST(Impact, ElasticImpactIsAtLeastSecondOrder) {
  const std::vector<int> steps = {25, 50, 100, 200, 400};
  std::vector<double> dt, err_e, err_t;
  for (int n : steps) {
    const WorstErrors w = worst_over_phases(1.0, n, false);
    dt.push_back(1.0 / n);
    err_e.push_back(w.restitution);
    err_t.push_back(w.duration);
  }
  const double p_e = observed_order(dt, err_e), p_t = observed_order(dt, err_t);
  std::printf("  e_n=1: observed order of e_n error %.3f, of T_c error %.3f\n", p_e, p_t);
  EXPECT_GE(p_e, 1.75);
  EXPECT_NEAR(p_t, 2.0, 0.25);
}

}  // namespace
}  // namespace ibdem::dem
