// ibdem tune's analysis: deviations from the reference run, tolerances per metric, the
// recommendation, and the parsing of its command-line values.

#include <gtest/gtest.h>

#include "verification/run/errors.hpp"
#include "verification/suite/tune.hpp"

namespace {

using ibdem::json;
using ibdem::TuneOptions;

TuneOptions options(std::vector<double> values, std::vector<std::string> metrics) {
  TuneOptions o;
  o.param = "contact.delta_max_over_radius";
  o.values = std::move(values);
  o.reference_value = o.values.front();
  for (const auto& m : metrics) o.metrics.push_back(ibdem::parse_tune_metric(m, 0.01));
  return o;
}

json summary(double duration, double re) {
  return {{"contacts", {{{"duration", duration}}}}, {"particles", {{{"max_reynolds", re}}}}};
}

TEST(Tune, RecommendsTheLargestValueWithinEveryTolerance) {
  auto o = options({0.001, 0.002, 0.003, 0.004}, {"contacts.0.duration:0.05", "particles.0.max_reynolds"});
  // Relative deviations from the first run: duration 2 %, 4 %, 8 %; Re 0.5 %, 0.9 %, 0.2 %.
  const std::vector<json> s = {summary(1.0, 20.0), summary(1.02, 20.1), summary(1.04, 20.18), summary(1.08, 20.04)};
  const json a = ibdem::tune_analysis(o, s, {}, {"", "", "", ""});
  ASSERT_TRUE(a["recommendation"].is_number());
  EXPECT_DOUBLE_EQ(a["recommendation"].get<double>(), 0.003);  // 0.004 breaks the 5 % on duration
  EXPECT_TRUE(a["rows"][0]["reference"].get<bool>());
  EXPECT_NEAR(a["rows"][2]["deviations"][0]["deviation"].get<double>(), 0.04, 1e-12);
  EXPECT_FALSE(a["rows"][3]["within_tolerance"].get<bool>());
}

TEST(Tune, SmallestPreferenceAndNoRecommendation) {
  auto o = options({0.005, 0.004, 0.003}, {"particles.0.max_reynolds:0.001"});
  o.prefer_largest = false;
  const json a = ibdem::tune_analysis(o, {summary(1, 10), summary(1, 10.005), summary(1, 10.5)}, {}, {"", "", ""});
  EXPECT_DOUBLE_EQ(a["recommendation"].get<double>(), 0.004);
  const json b = ibdem::tune_analysis(o, {summary(1, 10), summary(1, 11), summary(1, 12)}, {}, {"", "", ""});
  EXPECT_TRUE(b["recommendation"].is_null());
}

TEST(Tune, FailedRunAndMissingMetricAreNotWithinTolerance) {
  auto o = options({1, 2, 3}, {"particles.0.max_reynolds", "metrics.absent"});
  const json a = ibdem::tune_analysis(o, {summary(1, 10), json(), summary(1, 10)}, {}, {"", "diverged", ""});
  EXPECT_FALSE(a["rows"][1]["within_tolerance"].get<bool>());
  EXPECT_EQ(a["rows"][1]["error"], "diverged");
  EXPECT_FALSE(a["rows"][2]["within_tolerance"].get<bool>());  // metrics.absent is missing
  EXPECT_TRUE(a["recommendation"].is_null());
}

TEST(Tune, SeriesDeviationIsRelativeToTheReferenceRange) {
  auto o = options({1, 2}, {"series:x_0:0.1"});
  // Reference x_0 goes 0 -> 2 linearly; the other run is offset by 0.1 halfway: 0.1 / 2 = 5 %.
  const std::string ref = "t,x_0\n0,0\n1,1\n2,2\n";
  const std::string run = "t,x_0\n0,0\n0.5,0.6\n2,2\n";
  const json a = ibdem::tune_analysis(o, {json::object(), json::object()}, {ref, run}, {"", ""});
  EXPECT_NEAR(a["rows"][1]["deviations"][0]["deviation"].get<double>(), 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(a["recommendation"].get<double>(), 2.0);
}

TEST(Tune, ParsesValuesAndMetricTolerances) {
  EXPECT_EQ(ibdem::parse_value_list("0.001,0.002,3e-3", "--values").size(), 3u);
  EXPECT_THROW(ibdem::parse_value_list("0.001,abc", "--values"), ibdem::InputError);
  EXPECT_THROW(ibdem::parse_value_list("0.001", "--values"), ibdem::InputError);
  EXPECT_THROW(ibdem::parse_value_list("1,1", "--values"), ibdem::InputError);
  EXPECT_THROW(ibdem::parse_value_list("1,nan", "--values"), ibdem::InputError);
  const auto m = ibdem::parse_tune_metric("series:x_1:0.02", 0.01);
  EXPECT_TRUE(m.series);
  EXPECT_EQ(m.path, "x_1");
  EXPECT_DOUBLE_EQ(m.tolerance, 0.02);
  const auto n = ibdem::parse_tune_metric("series:x_1", 0.01);
  EXPECT_EQ(n.path, "x_1");
  EXPECT_DOUBLE_EQ(n.tolerance, 0.01);
  EXPECT_THROW(ibdem::parse_tune_metric("metrics.a:-1", 0.01), ibdem::InputError);
}

}  // namespace
