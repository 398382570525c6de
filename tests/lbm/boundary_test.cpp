// Boundary conditions (lattice.hpp): bounce-back walls are closed, the velocity inlet imposes its
// profile and the pressure outlet its density, on the domain edge half a spacing beyond the nodes.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "solver/lbm/lattice.hpp"
#include "tests/lbm/random_state.hpp"

namespace {

using ibdem::Grid;
using ibdem::Vec2;
using ibdem::lbm::BoundaryKind;
using ibdem::lbm::BoundarySpec;
using ibdem::lbm::Lattice;
using ibdem::lbm::Side;
using ibdem::lbm::StepKernel;

constexpr double eps = std::numeric_limits<double>::epsilon();

class Walls : public ::testing::TestWithParam<StepKernel> {};

TEST_P(Walls, ClosedBoxConservesMass) {
  const Grid g{19, 14, false, false};
  Lattice lat(g, 0.6, BoundarySpec::from_grid(g));
  lat.set_kernel(GetParam());
  ibdem::lbm::testing::randomise(lat, 11);
  lat.set_body_force_density(1e-5, -2e-5);
  const double m0 = lat.total_mass();
  for (int s = 0; s < 300; ++s) {
    lat.clear_force_density();
    ibdem::lbm::testing::random_forces(lat, s, 20, 1e-4);
    lat.step();
  }
  // Bounce-back returns every population that meets a wall to its node: mass is exact up to
  // the round-off of the collision sums, ~cells * eps per step.
  EXPECT_NEAR(lat.total_mass(), m0, 300 * lat.cells() * eps);
}

TEST_P(Walls, ChannelWithWallsConservesMass) {
  const Grid g{16, 9, true, false};
  Lattice lat(g, 0.8, BoundarySpec::from_grid(g));
  lat.set_kernel(GetParam());
  ibdem::lbm::testing::randomise(lat, 12);
  lat.set_body_force_density(1e-4, 0.0);
  const double m0 = lat.total_mass();
  for (int s = 0; s < 300; ++s) lat.step();
  EXPECT_NEAR(lat.total_mass(), m0, 300 * lat.cells() * eps);
}

// The momentum budget of a step: sum_i e_i f_i grows by the applied force density and loses what
// the walls took (wall_momentum_transfer), for every node class, corners included.
void expect_momentum_budget(Lattice& lat, int steps, unsigned seed) {
  for (int s = 0; s < steps; ++s) {
    lat.clear_force_density();
    ibdem::lbm::testing::random_forces(lat, seed + s, 20, 1e-4);
    double fx = 0.0, fy = 0.0;
    for (int y = 0; y < lat.grid().ny; ++y)
      for (int x = 0; x < lat.grid().nx; ++x) {
        fx += lat.force_density_x(x, y) + lat.body_force_density().x();
        fy += lat.force_density_y(x, y) + lat.body_force_density().y();
      }
    const Vec2 before = lat.total_unforced_momentum();
    lat.step();
    const Vec2 expected = before + Vec2(fx, fy) - lat.wall_momentum_transfer();
    const Vec2 after = lat.total_unforced_momentum();
    // Round-off of sums over ~9 * cells populations of order 1/9.
    const double tol = 20.0 * lat.cells() * eps;
    ASSERT_NEAR(after.x(), expected.x(), tol) << "step " << s;
    ASSERT_NEAR(after.y(), expected.y(), tol) << "step " << s;
  }
}

TEST_P(Walls, MomentumChangeIsForceMinusWallTransferInClosedBox) {
  const Grid g{19, 14, false, false};
  Lattice lat(g, 0.6, BoundarySpec::from_grid(g));
  lat.set_kernel(GetParam());
  ibdem::lbm::testing::randomise(lat, 21);
  lat.set_body_force_density(1e-5, -2e-5);
  expect_momentum_budget(lat, 50, 100);
}

TEST_P(Walls, MomentumChangeIsForceMinusWallTransferInChannel) {
  for (const Grid g : {Grid{16, 9, true, false}, Grid{9, 16, false, true}}) {
    Lattice lat(g, 0.8, BoundarySpec::from_grid(g));
    lat.set_kernel(GetParam());
    ibdem::lbm::testing::randomise(lat, 22);
    lat.set_body_force_density(1e-4, 3e-5);
    expect_momentum_budget(lat, 50, 200);
  }
}

TEST_P(Walls, WallsCarryTheBodyForceOfFluidAtRest) {
  // A closed box under a uniform body force comes to rest with a hydrostatic density gradient;
  // the walls then take exactly the force the fluid receives.
  const Grid g{12, 10, false, false};
  Lattice lat(g, 0.9, BoundarySpec::from_grid(g));
  lat.set_kernel(GetParam());
  lat.initialise_uniform(1.0, 0.0, 0.0);
  lat.set_body_force_density(2e-6, -5e-6);
  for (int s = 0; s < 4000; ++s) lat.step();
  const Vec2 w = lat.wall_momentum_transfer();
  const double cells = static_cast<double>(lat.cells());
  EXPECT_NEAR(w.x(), 2e-6 * cells, 1e-3 * 2e-6 * cells);
  EXPECT_NEAR(w.y(), -5e-6 * cells, 1e-3 * 5e-6 * cells);
  // No wall: nothing is transferred.
  const Grid p{8, 8, true, true};
  Lattice open(p, 0.9, BoundarySpec::from_grid(p));
  ibdem::lbm::testing::randomise(open, 3);
  open.step();
  EXPECT_EQ(open.wall_momentum_transfer(), Vec2::Zero());
}

INSTANTIATE_TEST_SUITE_P(Kernels, Walls,
                         ::testing::Values(StepKernel::fused, StepKernel::reference, StepKernel::in_place),
                         [](const auto& info) { return std::string(ibdem::lbm::kernel_name(info.param)); });

TEST(InletOutlet, ChannelReachesPoiseuilleWithImposedProfileAndDensity) {
  // Left velocity inlet with the parabola of a channel of height H between walls on the domain
  // edges y = 0 and y = H, right pressure outlet at rho_out: the steady flow is that parabola
  // everywhere, with a linear pressure drop dp/dx = -8 rho nu U / H^2.
  const int nx = 60, ny = 16;
  const double H = ny, U = 0.01, tau = 0.9, rho_out = 1.0;
  const double nu = (tau - 0.5) / 3.0;
  const auto parabola = [&](double y) { return 4.0 * U * y * (H - y) / (H * H); };
  const Grid g{nx, ny, false, false};
  BoundarySpec sides;
  sides.left = BoundaryKind::velocity_inlet;
  sides.right = BoundaryKind::pressure_outlet;
  Lattice lat(g, tau, sides);
  lat.set_inlet_velocity(Side::left, [&](double y) { return Vec2(parabola(y), 0.0); });
  lat.set_outlet_density(Side::right, rho_out);
  // Viscous time H^2 / nu ~ 1900 steps; 15000 steps leave transients below 1e-6 of U.
  for (int s = 0; s < 15000; ++s) lat.step();
  ASSERT_FALSE(lat.check_health(0.5, 1.5).has_value());

  // Halfway bounce-back and the moving-wall inlet carry an O(dx^2) error that for BGK depends on
  // tau; at H = 16 it is well below 1 % of U, which bounds the profiles here.
  const double tol_u = 0.01 * U;
  for (int y = 0; y < ny; ++y) {
    const double yc = Grid::node_position(y);
    // Inlet: the velocity extrapolated from the first two nodes to the edge x = 0.
    const double u_edge = 1.5 * lat.velocity(0, y).x() - 0.5 * lat.velocity(1, y).x();
    EXPECT_NEAR(u_edge, parabola(yc), tol_u) << "inlet, y = " << y;
    EXPECT_NEAR(lat.velocity(nx / 2, y).x(), parabola(yc), tol_u) << "mid-channel, y = " << y;
    EXPECT_NEAR(lat.velocity(nx / 2, y).y(), 0.0, tol_u) << "mid-channel, y = " << y;
  }
  const int mid = ny / 2;
  const double drho_dx = -3.0 * 8.0 * nu * U / (H * H);  // c_s^2 drho = dp
  // The pressure gradient along the centre line, away from the open ends.
  const double grad = (lat.density(3 * nx / 4, mid) - lat.density(nx / 4, mid)) / (nx / 2);
  EXPECT_NEAR(grad, drho_dx, 0.02 * std::abs(drho_dx));
  // Outlet: the interior pressure line, extrapolated to the edge x = nx, meets rho_out.  BGK's
  // link-wise open boundaries leave a layer of a few spacings next to them (here a velocity
  // overshoot of ~3 % of U within 5 spacings of the outlet, growing with tau), which shifts the
  // line by about one spacing's pressure drop; two spacings bound it.  A condition that imposed
  // the density one node off, or not at all, misses by far more.
  const double x_mid = Grid::node_position(nx / 2);
  const double rho_edge = lat.density(nx / 2, mid) + grad * (nx - x_mid);
  EXPECT_NEAR(rho_edge, rho_out, 2.0 * std::abs(drho_dx));
}

TEST(InletOutlet, LidVelocityInletDrivesTheTopRow) {
  // A tangential velocity inlet is a moving wall: in a cavity the top row follows the lid.
  const Grid g{12, 12, false, false};
  BoundarySpec sides;
  sides.top = BoundaryKind::velocity_inlet;
  Lattice lat(g, 0.8, sides);
  lat.set_inlet_velocity(Side::top, [](double) { return Vec2(0.05, 0.0); });
  const double m0 = lat.total_mass();
  for (int s = 0; s < 2000; ++s) lat.step();
  EXPECT_GT(lat.velocity(6, 11).x(), 0.02);
  EXPECT_LT(lat.velocity(6, 1).x(), 0.0);  // return flow at the bottom
  // Tangential wall motion brings no mass in: e_i . u_w sums to zero over each node's links.
  EXPECT_NEAR(lat.total_mass(), m0, 1e-10 * m0);
}

TEST(Configuration, RejectsInconsistentSidesAndTau) {
  const Grid periodic_x{8, 8, true, false};
  BoundarySpec walls;
  EXPECT_THROW(Lattice(periodic_x, 0.7, walls), std::invalid_argument);
  BoundarySpec half;
  half.left = BoundaryKind::periodic;
  EXPECT_THROW(Lattice(periodic_x, 0.7, half), std::invalid_argument);
  EXPECT_NO_THROW(Lattice(periodic_x, 0.7, BoundarySpec::from_grid(periodic_x)));
  EXPECT_THROW(Lattice(periodic_x, 0.5, BoundarySpec::from_grid(periodic_x)),
               std::invalid_argument);
  Lattice lat(periodic_x, 0.7, BoundarySpec::from_grid(periodic_x));
  EXPECT_THROW(lat.set_outlet_density(Side::top, 1.0), std::invalid_argument);
  EXPECT_THROW(lat.set_inlet_velocity(Side::bottom, [](double) { return Vec2(0, 0); }),
               std::invalid_argument);
}

TEST(Health, ReportsFirstBadNode) {
  const Grid g{10, 6, true, true};
  Lattice lat(g, 0.7, BoundarySpec::from_grid(g));
  EXPECT_FALSE(lat.check_health(0.9, 1.1).has_value());
  lat.set_population(3, 7, 4, lat.population(3, 7, 4) + 0.5);
  lat.set_population(2, 2, 5, std::numeric_limits<double>::quiet_NaN());
  auto issue = lat.check_health(0.9, 1.1);
  ASSERT_TRUE(issue.has_value());
  EXPECT_EQ(issue->x, 7);
  EXPECT_EQ(issue->y, 4);
  EXPECT_NEAR(issue->value, 1.5, 1e-12);
  EXPECT_EQ(issue->what, "density out of range");
  lat.set_population(3, 7, 4, lat.population(3, 7, 4) - 0.5);
  issue = lat.check_health(0.9, 1.1);
  ASSERT_TRUE(issue.has_value());
  EXPECT_EQ(issue->x, 2);
  EXPECT_EQ(issue->y, 5);
  EXPECT_TRUE(std::isnan(issue->value));
  EXPECT_EQ(issue->what, "NaN");
}

TEST(Moments, FieldsMatchPointQueriesAndInitialState) {
  const Grid g{7, 5, false, true};
  Lattice lat(g, 0.7, BoundarySpec::from_grid(g));
  lat.initialise_equilibrium([](int x, int y) { return 1.0 + 0.01 * x - 0.005 * y; },
                             [](int x, int y) { return Vec2(0.01 * y, -0.02 * x / 7.0); });
  std::vector<double> rho, ux, uy;
  lat.density_field(rho);
  lat.velocity_field(ux, uy);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 7; ++x) {
      const std::size_t c = g.index(x, y);
      EXPECT_NEAR(rho[c], 1.0 + 0.01 * x - 0.005 * y, 4 * eps);
      EXPECT_NEAR(ux[c], 0.01 * y, 8 * eps);
      EXPECT_NEAR(uy[c], -0.02 * x / 7.0, 8 * eps);
      EXPECT_EQ(rho[c], lat.density(x, y));
      EXPECT_EQ(ux[c], lat.velocity(x, y).x());
    }
}

}  // namespace
