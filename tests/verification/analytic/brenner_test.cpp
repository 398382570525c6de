// Brenner's (1961) series for a sphere moving towards a wall against the paper's own table and
// against both limits: the reflection far away and the Cox-Brenner expansion near contact; and
// Stimson & Jeffery's (1926) for two spheres settling in line, against its touching value and the
// reflection far apart.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "solver/dem/lubrication.hpp"
#include "verification/analytic/brenner.hpp"

namespace ibdem::analytic {
namespace {

nlohmann::json brenner_data() {
  std::ifstream in(std::string(IBDEM_SOURCE_DIR) + "/reference_data/brenner_1961.json");
  return nlohmann::json::parse(in).at("values");
}

TEST(Brenner, SeriesReproducesBrennersTable) {
  const auto t = brenner_data().at("table");
  const auto alpha = t.at("alpha").get<std::vector<double>>();
  const auto lambda = t.at("lambda").get<std::vector<double>>();
  ASSERT_EQ(alpha.size(), lambda.size());
  for (std::size_t i = 0; i < alpha.size(); ++i)  // five significant figures: half a unit of the last
    EXPECT_NEAR(brenner_wall_correction(std::cosh(alpha[i])), lambda[i], 0.5e-4 * std::pow(10.0, std::floor(std::log10(lambda[i]))))
        << "alpha = " << alpha[i];
}

TEST(Brenner, NearContactIsTheCoxBrennerExpansion) {
  const auto c = brenner_data().at("near_contact");
  const double k = c.at("log_coefficient").get<double>(), c0 = c.at("constant").get<double>();
  for (double gap : {1e-3, 1e-4, 1e-5}) {
    const double expansion = 1.0 / gap + k * std::log(1.0 / gap) + c0;
    // The expansion's next term is O(gap ln gap); its constant is given to four decimals.
    EXPECT_NEAR(brenner_wall_correction(1.0 + gap), expansion, 1e-4 + 5.0 * gap * std::log(1.0 / gap)) << gap;
  }
}

TEST(Brenner, FarFromTheWallIsTheReflection) {
  // Lorentz's first reflection and the next term of the method of reflections in a/h (Happel &
  // Brenner 1965): lambda = 1 / (1 - (9/8) x + (1/2) x^3) + O(x^4), x = a/h.
  for (double h : {30.0, 100.0, 1000.0}) {
    const double x = 1.0 / h;
    EXPECT_NEAR(brenner_wall_correction(h), 1.0 / (1.0 - 1.125 * x + 0.5 * x * x * x), 2.0 * std::pow(x, 4)) << h;
  }
  EXPECT_NEAR(brenner_wall_correction(1e6), 1.0, 2e-6);
}

TEST(Brenner, ItsNearContactLimitIsTheLubricationCorrectionsSphereWallResistance) {
  // solver/dem/lubrication.hpp takes 6 pi mu a^2 / h for a sphere and a wall: Brenner's drag
  // 6 pi mu a U lambda with lambda -> a / h.
  const double mu = 0.1, a = 6.0;
  for (double gap : {1e-3, 1e-4}) {
    const double brenner = 6.0 * std::numbers::pi * mu * a * brenner_wall_correction(1.0 + gap / a);
    EXPECT_NEAR(dem::lubrication_resistance(3, mu, a, gap) / brenner, 1.0, 3.0 * (gap / a) * std::log(a / gap)) << gap;
  }
}

TEST(Brenner, RejectsASphereThroughTheWall) {
  EXPECT_THROW(brenner_wall_correction(1.0), std::invalid_argument);
  EXPECT_THROW(brenner_wall_correction(0.5), std::invalid_argument);
  EXPECT_THROW(brenner_wall_correction(std::nan("")), std::invalid_argument);
}

TEST(StimsonJeffery, TouchingSpheresHaveThePapersValue) {
  std::ifstream in(std::string(IBDEM_SOURCE_DIR) + "/reference_data/stimson_jeffery_1926.json");
  const double touching = nlohmann::json::parse(in).at("values").at("touching").at("lambda").get<double>();
  // Three decimals: half a unit of the last; the series at a gap of 1e-6 radii is its limit to 1e-5.
  EXPECT_NEAR(stimson_jeffery_correction(2.0 + 1e-6), touching, 0.5e-3);
}

TEST(StimsonJeffery, FarApartEachSphereFeelsTheOthersStokeslet) {
  // U = F / (6 pi mu a) + F / (4 pi mu l): lambda = 1 - (3/2) x + (9/4) x^2 + O(x^3), x = a / l,
  // the O(x^3) term below 3 x^3.
  for (double l : {20.0, 40.0, 100.0}) {
    const double x = 1.0 / l;
    EXPECT_NEAR(stimson_jeffery_correction(l), 1.0 - 1.5 * x + 2.25 * x * x, 3.0 * x * x * x) << l;
  }
  // Between the limits it rises monotonically from 0.645 to 1.
  double previous = stimson_jeffery_correction(2.001);
  for (double l = 2.1; l < 30.0; l += 0.5) {
    const double lambda = stimson_jeffery_correction(l);
    EXPECT_GT(lambda, previous) << l;
    EXPECT_LT(lambda, 1.0) << l;
    previous = lambda;
  }
  EXPECT_THROW(stimson_jeffery_correction(2.0), std::invalid_argument);
}

}  // namespace
}  // namespace ibdem::analytic
