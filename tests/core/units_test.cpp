// LatticeUnits (solver/core/units.hpp): the time step of Eq. 7, round trips of every quantity,
// and the dimensional consistency of the factors (each one is the product of the base factors
// its dimension says: a wrong exponent anywhere breaks one of these identities).

#include "solver/core/units.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace ibdem {
namespace {

// A spread of unit systems: cgs (the paper's), SI-like, and lattice-like.
std::vector<LatticeUnitsSpec> specs() {
  return {{2.0, 200, 0.1, 0.65, 1.0},       // the paper's sedimentation channel in cgs
          {1.0, 32, 0.01, 0.8, 1.0},        // B2 Taylor-Green
          {0.05, 1000, 1e-6, 0.51, 1000.0},  // water in SI
          {100.0, 100, 1.0 / 6.0, 1.0, 1.0},  // lattice-like: dx = 1, dt = 1
          {3.0, 7, 12.5, 3.7, 0.02}};
}

// Relative equality to a few ulps: every conversion is one or two multiplications or divisions,
// each rounding by at most half an ulp.
void expect_rel(double a, double b, const std::string& what) {
  EXPECT_LE(std::abs(a - b), 8 * 2.22e-16 * std::max(std::abs(a), std::abs(b))) << what << ": " << a << " vs " << b;
}

TEST(LatticeUnits, TimeStepIsTauMinusHalfDxSquaredOverThreeNu) {
  for (const auto& s : specs()) {
    const LatticeUnits u = LatticeUnits::from_viscosity(s);
    const double dx = s.width / s.cells_across_width;
    expect_rel(u.dx(), dx, "dx");
    expect_rel(u.dt(), (s.tau - 0.5) * dx * dx / (3.0 * s.kinematic_viscosity), "dt");
    EXPECT_EQ(u.tau(), s.tau);
    EXPECT_EQ(u.rho(), s.fluid_density);
    // The lattice viscosity c_s^2 (tau - 1/2) is the physical one in lattice units.
    expect_rel(u.viscosity_lu(), (s.tau - 0.5) / 3.0, "nu_lu");
    expect_rel(u.viscosity_lu(), s.kinematic_viscosity * u.dt() / (u.dx() * u.dx()), "nu dt / dx^2");
  }
}

TEST(LatticeUnits, LatticeLikeSystemIsTheIdentity) {
  // dx = 1, tau = 1, nu = 1/6 gives dt = 1 and rho_f = 1: every conversion is the identity.
  const LatticeUnits u = LatticeUnits::from_viscosity({100.0, 100, 1.0 / 6.0, 1.0, 1.0});
  expect_rel(u.dt(), 1.0, "dt");
  for (double v : {0.37, -2.5, 1e-3}) {
    expect_rel(u.velocity_to_lu(v), v, "velocity");
    expect_rel(u.force_to_lu(v), v, "force");
    expect_rel(u.torque_to_lu(v), v, "torque");
    expect_rel(u.mass_to_lu(v), v, "mass");
  }
}

struct Pair {
  const char* name;
  std::function<double(const LatticeUnits&, double)> to_lu, to_phys;
};

TEST(LatticeUnits, EveryQuantityRoundTrips) {
  const std::vector<Pair> pairs = {
      {"length", [](const LatticeUnits& u, double v) { return u.length_to_lu(v); },
       [](const LatticeUnits& u, double v) { return u.length_to_phys(v); }},
      {"time", [](const LatticeUnits& u, double v) { return u.time_to_lu(v); },
       [](const LatticeUnits& u, double v) { return u.time_to_phys(v); }},
      {"velocity", [](const LatticeUnits& u, double v) { return u.velocity_to_lu(v); },
       [](const LatticeUnits& u, double v) { return u.velocity_to_phys(v); }},
      {"acceleration", [](const LatticeUnits& u, double v) { return u.acceleration_to_lu(v); },
       [](const LatticeUnits& u, double v) { return u.acceleration_to_phys(v); }},
      {"angular_velocity", [](const LatticeUnits& u, double v) { return u.angular_velocity_to_lu(v); },
       [](const LatticeUnits& u, double v) { return u.angular_velocity_to_phys(v); }},
      {"density", [](const LatticeUnits& u, double v) { return u.density_to_lu(v); },
       [](const LatticeUnits& u, double v) { return u.density_to_phys(v); }},
      {"mass", [](const LatticeUnits& u, double v) { return u.mass_to_lu(v); },
       [](const LatticeUnits& u, double v) { return u.mass_to_phys(v); }},
      {"force", [](const LatticeUnits& u, double v) { return u.force_to_lu(v); },
       [](const LatticeUnits& u, double v) { return u.force_to_phys(v); }},
      {"torque", [](const LatticeUnits& u, double v) { return u.torque_to_lu(v); },
       [](const LatticeUnits& u, double v) { return u.torque_to_phys(v); }},
      {"force_density", [](const LatticeUnits& u, double v) { return u.force_density_to_lu(v); },
       [](const LatticeUnits& u, double v) { return u.force_density_to_phys(v); }},
  };
  for (const auto& s : specs()) {
    const LatticeUnits u = LatticeUnits::from_viscosity(s);
    for (const auto& p : pairs)
      for (double v : {1.0, -3.25, 1e-7, 4.2e5}) {
        expect_rel(p.to_phys(u, p.to_lu(u, v)), v, std::string(p.name) + " phys->lu->phys");
        expect_rel(p.to_lu(u, p.to_phys(u, v)), v, std::string(p.name) + " lu->phys->lu");
      }
  }
}

TEST(LatticeUnits, FactorsHaveTheDimensionsTheyClaim) {
  for (const auto& s : specs()) {
    const LatticeUnits u = LatticeUnits::from_viscosity(s);
    const double L = 0.7, T = 0.3, M = 2.5;  // arbitrary physical amounts
    const double l = u.length_to_lu(L), t = u.time_to_lu(T);
    const double m = u.mass_to_lu(M);  // mass per unit depth
    // velocity = L/T, acceleration = L/T^2, rate = 1/T
    expect_rel(u.velocity_to_lu(L / T), l / t, "velocity");
    expect_rel(u.acceleration_to_lu(L / (T * T)), l / (t * t), "acceleration");
    expect_rel(u.angular_velocity_to_lu(1.0 / T), 1.0 / t, "angular velocity");
    expect_rel(u.rate_to_lu(1.0 / T), 1.0 / t, "rate");
    // density (2D: mass per area of the section) = M / L^2
    expect_rel(u.density_to_lu(M / (L * L)), m / (l * l), "density");
    // force = M L / T^2, torque = M L^2 / T^2, force density = force / L^2
    expect_rel(u.force_to_lu(M * L / (T * T)), m * l / (t * t), "force");
    expect_rel(u.torque_to_lu(M * L * L / (T * T)), m * l * l / (t * t), "torque");
    expect_rel(u.force_density_to_lu(M * L / (T * T) / (L * L)), m * l / (t * t) / (l * l), "force density");
    // stiffness = force / length; pressure = force / length (2D) = density * velocity^2
    expect_rel(u.stiffness_to_lu(M / (T * T)), m / (t * t), "stiffness");
    expect_rel(u.pressure_to_phys(m / (t * t)), M / (T * T), "pressure");
    expect_rel(u.pressure_to_phys(u.density_to_lu(M / (L * L)) * std::pow(u.velocity_to_lu(L / T), 2)),
               M / (L * L) * (L / T) * (L / T), "pressure = rho u^2");
    // Newton: force = mass * acceleration in either system.
    expect_rel(u.force_to_lu(M * 9.81), m * u.acceleration_to_lu(9.81), "F = m a");
  }
}

TEST(LatticeUnits, RefusesInvalidSpecifications) {
  EXPECT_THROW(LatticeUnits::from_viscosity({0.0, 10, 0.1, 0.8, 1.0}), std::invalid_argument);
  EXPECT_THROW(LatticeUnits::from_viscosity({1.0, 0, 0.1, 0.8, 1.0}), std::invalid_argument);
  EXPECT_THROW(LatticeUnits::from_viscosity({1.0, 10, 0.0, 0.8, 1.0}), std::invalid_argument);
  EXPECT_THROW(LatticeUnits::from_viscosity({1.0, 10, 0.1, 0.5, 1.0}), std::invalid_argument);
  EXPECT_THROW(LatticeUnits::from_viscosity({1.0, 10, 0.1, 0.8, 0.0}), std::invalid_argument);
  EXPECT_THROW(LatticeUnits::from_viscosity({NAN, 10, 0.1, 0.8, 1.0}), std::invalid_argument);
  EXPECT_THROW(LatticeUnits::from_viscosity({1.0, 10, NAN, 0.8, 1.0}), std::invalid_argument);
  EXPECT_THROW(LatticeUnits::from_viscosity({1.0, 10, 0.1, NAN, 1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace ibdem
