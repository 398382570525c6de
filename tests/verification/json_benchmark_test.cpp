// A new obstacle flow written as JSON only, no C++: a fixed cylinder in a channel periodic along
// x with walls at the bottom and the top, driven by a body force, with the analysis
// "body_forces" and a field snapshot at the end (verification/run/coupled_run.cpp). The run must
// balance the force the body force puts into the fluid against the drag on the cylinder and the
// wall friction, and must write the snapshot; an analysis of another kind of run is refused.

#include <gtest/gtest.h>

#include <cmath>

#include "tests/verification/cli_process.hpp"

namespace ibdem::test {
namespace {

constexpr double kWidth = 1.0, kHeight = 0.5, kG = 0.05, kNu = 0.1;

json periodic_cylinder_case() {
  return json::parse(R"({
    "name": "periodic_cylinder",
    "description": "A fixed cylinder D = 0.125 at the centre of a channel 1 x 0.5, periodic along x, walls at y = 0 and 0.5, driven by a body force 0.05 along x; nu = 0.1.",
    "domain": { "width": 1.0, "height": 0.5, "cells_across_width": 64, "periodic": ["x"] },
    "fluid": { "density": 1.0, "kinematic_viscosity": 0.1, "tau": 0.8, "body_force": [0.05, 0.0] },
    "particles": [ { "diameter": 0.125, "density": 1.0, "position": [0.5, 0.25], "fixed": true } ],
    "contact": { "impact_velocity": 0.1 },
    "run": { "end_time": 2.0, "output_interval": 0.02, "analysis": ["body_forces"], "field_output": [2.0] }
  })");
}

TEST(JsonOnlyBenchmark, PeriodicCylinderBalancesTheBodyForceAndWritesItsSnapshot) {
  TempDir tmp;
  write_text(tmp / "case.json", periodic_cylinder_case().dump(2));
  const RunResult r = run_ibdem({"run", "case.json", "--out", "out", "--quiet", "--threads", "1"}, tmp.path());
  ASSERT_EQ(r.status.code, 0) << r.err;
  const json s = json::parse(read_text(tmp / "out" / "summary.json"));
  const json& m = s.at("metrics");
  const double fx = m.at("mean_force_x_0").get<double>(), fy = m.at("mean_force_y_0").get<double>();
  // The fluid takes rho g W H of momentum per unit time from the body force; the cylinder's
  // drag takes a part of it and the walls the rest, so 0 < F_x < rho g W H; the cylinder sits
  // on the channel's axis, so the lift is small against the drag.
  EXPECT_GT(fx, 0.0);
  EXPECT_LT(fx, kG * kWidth * kHeight);
  EXPECT_LT(std::abs(fy), 0.05 * fx);
  // The cylinder slows the flow below the mean of the unobstructed channel, g H^2 / (12 nu).
  const double ux = m.at("mean_fluid_velocity").at(0).get<double>();
  EXPECT_GT(ux, 0.0);
  EXPECT_LT(ux, kG * kHeight * kHeight / (12.0 * kNu));
  EXPECT_GT(m.at("force_averaging_time").get<double>(), 0.0);
  EXPECT_TRUE(fs::exists(tmp / "out" / "fields" / "field_0000.vti"));
  EXPECT_TRUE(fs::exists(tmp / "out" / "fields" / "fields.pvd"));
}

TEST(JsonOnlyBenchmark, AnalysisOfAnotherKindOfRunIsRefusedNamingTheKey) {
  TempDir tmp;
  json c = periodic_cylinder_case();
  c["run"]["analysis"] = "head_on";
  write_text(tmp / "case.json", c.dump(2));
  const RunResult r = run_ibdem({"run", "case.json", "--out", "out", "--quiet"}, tmp.path());
  EXPECT_EQ(r.status.code, 2);
  EXPECT_NE(r.err.find("run.analysis"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("head_on"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "out" / "summary.json"));
}

}  // namespace
}  // namespace ibdem::test
