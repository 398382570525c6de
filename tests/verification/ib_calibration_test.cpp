// The calibrated marker retraction (verification/run/ib_calibration.hpp) and how a case resolves
// ib.retraction: interpolation in tau, the ends of the calibrated range, unknown kernels, and the
// default of the case loader being the value of reference_data/ib_calibration.json.

#include "verification/run/ib_calibration.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "verification/run/case.hpp"
#include "verification/run/errors.hpp"

namespace ibdem {
namespace {

json table() {
  return json::parse(R"({ "peskin4": { "tau": [0.6, 0.8, 1.0], "retraction": [0.5, 0.4, 0.2],
                                       "multi_direct": { "5": { "tau": [0.8], "retraction": [0.45] } } } })");
}

TEST(CalibratedRetraction, InterpolatesLinearlyInTau) {
  EXPECT_DOUBLE_EQ(calibrated_retraction(table(), "peskin4", 0.8), 0.4);
  EXPECT_NEAR(calibrated_retraction(table(), "peskin4", 0.7), 0.45, 1e-12);
  EXPECT_NEAR(calibrated_retraction(table(), "peskin4", 0.95), 0.25, 1e-12);
}

TEST(CalibratedRetraction, OutsideTheCalibratedRangeUsesTheNearestEndAndSaysSo) {
  std::vector<std::string> w;
  EXPECT_DOUBLE_EQ(calibrated_retraction(table(), "peskin4", 0.55, 1, &w), 0.5);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("calibrated for tau in"), std::string::npos);
  EXPECT_DOUBLE_EQ(calibrated_retraction(table(), "peskin4", 1.5, 1, &w), 0.2);
  EXPECT_EQ(w.size(), 2u);
  EXPECT_DOUBLE_EQ(calibrated_retraction(table(), "peskin4", 1.0, 1, &w), 0.2);
  EXPECT_EQ(w.size(), 2u) << "the end itself is calibrated: no warning";
}

TEST(CalibratedRetraction, MultiDirectForcingHasItsOwnCalibrationWhereMeasured) {
  std::vector<std::string> w;
  EXPECT_DOUBLE_EQ(calibrated_retraction(table(), "peskin4", 0.8, 5, &w), 0.45);
  EXPECT_TRUE(w.empty());
  EXPECT_DOUBLE_EQ(calibrated_retraction(table(), "peskin4", 0.8, 3, &w), 0.4) << "3 passes: not calibrated";
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("uses the one-pass value"), std::string::npos);
}

TEST(CalibratedRetraction, TrtHasItsOwnCalibrationAndFallsBackToBgkWithAWarning) {
  json t = table();
  t["peskin4"]["trt"] = json::parse(R"({ "magic": 0.1875, "tau": [0.6, 1.0], "retraction": [0.3, 0.3] })");
  std::vector<std::string> w;
  EXPECT_DOUBLE_EQ(calibrated_retraction(t, "peskin4", 0.7, 1, &w, "trt"), 0.3);
  EXPECT_TRUE(w.empty());
  EXPECT_NEAR(calibrated_retraction(t, "peskin4", 0.7, 1, &w, "bgk"), 0.45, 1e-12) << "BGK ignores the trt entry";
  EXPECT_DOUBLE_EQ(calibrated_retraction(t, "peskin4", 0.8, 5, &w, "trt"), 0.3) << "no five-pass TRT entry";
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("uses the one-pass value"), std::string::npos);
  EXPECT_DOUBLE_EQ(calibrated_retraction(table(), "peskin4", 0.8, 1, &w, "trt"), 0.4);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[1].find("calibrated for BGK only"), std::string::npos);
}

TEST(CalibratedRetraction, UnknownKernelNamesTheKey) {
  try {
    calibrated_retraction(table(), "roma3", 0.8);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "ib.retraction");
  }
}

json disk_case() {
  return json::parse(R"({
    "name": "disk",
    "domain": { "width": 2.0, "height": 2.0, "cells_across_width": 40 },
    "fluid": { "kinematic_viscosity": 0.1, "tau": 0.8 },
    "particles": [ { "diameter": 0.5, "density": 1.5, "position": [1.0, 1.0] } ],
    "run": { "end_time": 0.1 }
  })");
}

TEST(CalibratedRetraction, IsTheDefaultOfEveryKernelInTheShippedTable) {
  for (const char* kernel : {"peskin4", "roma3", "hat2"})
    for (double tau : {0.55, 0.7, 0.8, 1.0}) {
      json doc = disk_case();
      doc["fluid"]["tau"] = tau;
      doc["ib"] = {{"kernel", kernel}};
      const CaseSpec c = parse_case(doc);
      EXPECT_EQ(c.ib.retraction_mode, "calibrated");
      EXPECT_DOUBLE_EQ(c.ib.retraction, calibrated_retraction(kernel, tau)) << kernel << " tau " << tau;
      EXPECT_GT(c.ib.retraction, 0.0) << "the recommended scheme retracts the markers";
      doc["ib"]["retraction"] = "calibrated";
      EXPECT_DOUBLE_EQ(parse_case(doc).ib.retraction, c.ib.retraction) << "explicit \"calibrated\" is the default";
      doc["fluid"]["relaxation"] = "trt";
      std::vector<std::string> w;
      EXPECT_DOUBLE_EQ(parse_case(doc, &w).ib.retraction, calibrated_retraction(kernel, tau, 1, nullptr, "trt"))
          << kernel << " tau " << tau << ", TRT";
      for (const auto& m : w) EXPECT_EQ(m.find("calibrated for BGK only"), std::string::npos) << m;
    }
}

// S2's case (verification/cases/sphere_array.json): a sphere held in its periodic cell.
json sphere_case() {
  std::ifstream in(std::string(IBDEM_SOURCE_DIR) + "/verification/cases/sphere_array.json");
  json doc = json::parse(in);
  return doc;
}

// Spheres: S2, S8 and S9 calibrate every kernel at the three tau of the suite, with BGK and TRT.
TEST(CalibratedRetraction, SpheresHaveEveryKernelWithBgkAndTrtAtTheSuitesTau) {
  for (const char* kernel : {"peskin4", "roma3", "hat2"})
    for (double tau : {0.575, 0.65, 0.8}) {
      json doc = sphere_case();
      doc["fluid"]["tau"] = tau;
      doc["ib"] = {{"kernel", kernel}};
      std::vector<std::string> w;
      const CaseSpec c = parse_case(doc, &w);
      EXPECT_DOUBLE_EQ(c.ib.retraction, calibrated_retraction(kernel, tau, 1, nullptr, "bgk", 3)) << kernel << " " << tau;
      EXPECT_NE(c.ib.retraction, calibrated_retraction(kernel, tau)) << "the 3D table, not the plane's";
      for (const auto& m : w) EXPECT_EQ(m.find("ib.retraction"), std::string::npos) << kernel << " " << tau << ": " << m;
      doc["fluid"]["relaxation"] = "trt";
      w.clear();
      const double trt = parse_case(doc, &w).ib.retraction;
      EXPECT_DOUBLE_EQ(trt, calibrated_retraction(kernel, tau, 1, nullptr, "trt", 3)) << kernel << " " << tau << ", TRT";
      EXPECT_NE(trt, c.ib.retraction) << kernel << " " << tau << ": TRT's own value";
      for (const auto& m : w) EXPECT_EQ(m.find("calibrated for BGK only"), std::string::npos) << m;
    }
}

TEST(CalibratedRetraction, ANumberIsTakenAsGivenAndZeroIsThePaperScheme) {
  json doc = disk_case();
  doc["ib"] = {{"retraction", 0}};
  const CaseSpec c = parse_case(doc);
  EXPECT_EQ(c.ib.retraction_mode, "given");
  EXPECT_EQ(c.ib.retraction, 0.0);
  doc["ib"]["retraction"] = "auto";
  try {
    parse_case(doc);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "ib.retraction");
  }
}

}  // namespace
}  // namespace ibdem
