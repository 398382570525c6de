// The drafting-kissing-tumbling events read off a synthetic two-disk time series whose event
// times are known in closed form.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "verification/run/two_disk_metrics.hpp"

namespace {

using ibdem::json;

// Lower disk settles at 1 cm/s from y = 6.8; the upper one starts 0.4 above.  Gap: 0.2 until
// t = 0.2, closing at 0.25 cm/s to 0 at t = 1, zero until t = 1.5, opening at 0.25 cm/s after.
// The line of centres turns from vertical at t = 1.2 to upside down at t = 2.2 (angle linear).
// With bounce, the disks part once while kissing: the gap rises to 3 dx and back in a tent
// over 1.2 < t < 1.3, above dx for |t - 1.25| < 0.05 (2/3), i.e. for 1/15 s.
struct Synthetic {
  double D = 0.2, dx = 0.01;
  bool bounce = false;
  double gap(double t) const {
    if (t < 0.2) return 0.2;
    if (t < 1.0) return 0.2 - 0.25 * (t - 0.2);
    if (bounce && std::abs(t - 1.25) < 0.05) return 3 * dx * (1 - std::abs(t - 1.25) / 0.05);
    if (t < 1.5) return 0.0;
    return 0.25 * (t - 1.5);
  }
  double angle(double t) const { return t < 1.2 ? 0.0 : std::min(std::numbers::pi, std::numbers::pi * (t - 1.2)); }
  ibdem::RunOutput make(double h) const {
    ibdem::RunOutput out;
    out.series.columns = {"t", "x_0", "y_0", "u_0", "v_0", "x_1", "y_1", "u_1", "v_1"};
    auto rel = [&](double t) {
      const double r = D + gap(t);
      return std::pair<double, double>(r * std::sin(angle(t)), r * std::cos(angle(t)));
    };
    for (double t = 0.0; t <= 3.0 + 1e-12; t += h) {
      const auto [rx, ry] = rel(t);
      const auto [rx1, ry1] = rel(t + 1e-6);
      const double yl = 6.8 - t;
      // Particle 0 is the lower disk here, so the analysis must find the upper one itself.
      out.series.rows.push_back({t, 1.0, yl, 0.0, -1.0, 1.0 + rx, yl + ry, (rx1 - rx) / 1e-6, -1.0 + (ry1 - ry) / 1e-6});
    }
    out.summary["particles"] = json::array({{{"max_reynolds", 20.0}}, {{"max_reynolds", 31.5}}});
    out.summary["contacts"] = json::array({{{"bodies", {0, 1}}, {"first_time", 0.99}, {"duration", 0.4},
                                            {"count", 1}, {"max_overlap_over_radius", 0.0018}}});
    return out;
  }
};

ibdem::CaseSpec two_disks() {
  ibdem::CaseSpec c;
  ibdem::ParticleSpec lower, upper;
  lower.diameter = upper.diameter = 0.2;
  lower.position = {1.0, 6.8};
  upper.position = {1.0, 7.2};
  c.particles = {lower, upper};
  return c;
}

TEST(TwoDiskMetrics, EventTimesOfAKnownSequence) {
  const Synthetic s;
  ibdem::RunOutput out = s.make(0.001);
  ibdem::CaseSpec c = two_disks();
  c.particles[1].position = {0.999, 7.2};  // the usual symmetry-breaking offset of the upper disk
  ibdem::add_two_disk_metrics(c, s.dx, out);
  const json& m = out.summary["metrics"];
  EXPECT_EQ(m["upper_particle"], 1);
  EXPECT_NEAR(m["initial_offset"].get<double>(), 0.001, 1e-12);
  // Drafting: the gap starts closing at t = 0.2 at 0.25 cm/s, i.e. 25 % faster than the lower disk.
  EXPECT_NEAR(m["drafting_time"].get<double>(), 0.2, 2e-3);
  // Kissing: gap = dx at 0.2 + (0.2 - 0.01)/0.25 = 0.96 s, before the contact log's 0.99.
  EXPECT_NEAR(m["kissing_time"].get<double>(), 0.96, 2e-3);
  EXPECT_NEAR(m["kissing_end_time"].get<double>(), 1.5 + 0.01 / 0.25, 2e-3);
  // Kissing duration: the time with the gap below dx, here one episode from 0.96 to 1.54 s;
  // the contact model's active time is the log's, reported beside it.
  EXPECT_NEAR(m["kissing_duration"].get<double>(), 1.54 - 0.96, 4e-3);
  EXPECT_EQ(m["kissing_episodes"], 1);
  EXPECT_DOUBLE_EQ(m["contact_active_time"].get<double>(), 0.4);
  // Horizontal line of centres at angle pi/2: t = 1.7.
  EXPECT_NEAR(m["tumbling_time"].get<double>(), 1.7, 2e-3);
  // One diameter below: -(D + gap) cos(angle) = D, with gap = 0.25 (t - 1.5), solved below.
  double lo = 1.7, hi = 2.2;
  for (int k = 0; k < 60; ++k) {
    const double t = 0.5 * (lo + hi);
    ((0.2 + 0.25 * (t - 1.5)) * std::cos(std::numbers::pi * (t - 1.2)) + 0.2 > 0 ? lo : hi) = t;
  }
  EXPECT_NEAR(m["overtaking_time"].get<double>(), lo, 2e-3);
  EXPECT_EQ(m["sequence_ok"], 1);
  EXPECT_NEAR(m["min_gap"].get<double>(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(m["max_reynolds"].get<double>(), 31.5);
  EXPECT_DOUBLE_EQ(m["peak_overlap_over_radius"].get<double>(), 0.0018);
}

TEST(TwoDiskMetrics, KissingDurationIsTheTotalTimeWithTheGapBelowOneSpacing) {
  Synthetic s;
  s.bounce = true;
  ibdem::RunOutput out = s.make(0.001);
  ibdem::add_two_disk_metrics(two_disks(), s.dx, out);
  const json& m = out.summary["metrics"];
  // The kiss is interrupted by 1/15 s with the gap above dx; the duration leaves it out, and the
  // event times of the first episode are unchanged.
  EXPECT_NEAR(m["kissing_time"].get<double>(), 0.96, 2e-3);
  EXPECT_NEAR(m["kissing_end_time"].get<double>(), 1.25 - 0.05 * 2.0 / 3.0, 2e-3);
  EXPECT_NEAR(m["kissing_duration"].get<double>(), 1.54 - 0.96 - 1.0 / 15.0, 4e-3);
  EXPECT_EQ(m["kissing_episodes"], 2);
  // The contact model's active time is independent of the gap test.
  EXPECT_DOUBLE_EQ(m["contact_active_time"].get<double>(), 0.4);
}

TEST(TwoDiskMetrics, NoTumblingMeansNoSequence) {
  Synthetic s;
  ibdem::RunOutput out = s.make(0.01);
  // Cut the series before the pair turns.
  while (out.series.rows.back()[0] > 1.3) out.series.rows.pop_back();
  ibdem::add_two_disk_metrics(two_disks(), s.dx, out);
  const json& m = out.summary["metrics"];
  EXPECT_TRUE(m["tumbling_time"].is_null());
  EXPECT_TRUE(m["overtaking_time"].is_null());
  EXPECT_EQ(m["sequence_ok"], 0);
}

}  // namespace
