// The three-dimensional lattice (D3Q19) as a fluid: conservation in a periodic box, the plane
// channel reproduced with the same steady state as the plane lattice, the square duct against
// its series solution at second order, the same duct along another axis, and a checkpoint that
// resumes bit for bit.  Its kernels against the reference loop: equivalence_test.cpp.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "random_state.hpp"
#include "solver/core/archive.hpp"
#include "solver/lbm/lattice.hpp"
#include "verification/analytic/duct.hpp"
#include "verification/analytic/fluid.hpp"

namespace ibdem::lbm {
namespace {

using Vec3 = Lattice3::Vec;
constexpr BoundaryKind P = BoundaryKind::periodic;
constexpr BoundaryKind W = BoundaryKind::wall;

// Steps until the largest change of u_x over `check` steps is below tol times its maximum.
template <class L>
void run_to_steady(L& lat, double tol, int check = 200, int max_steps = 200000) {
  const Grid& g = lat.grid();
  std::vector<double> before(g.cells(), 0.0);
  for (int done = 0; done < max_steps; done += check) {
    for (int s = 0; s < check; ++s) lat.step();
    double change = 0.0, peak = 0.0;
    for (std::size_t c = 0; c < g.cells(); ++c) {
      const int x = static_cast<int>(c % g.nx), y = static_cast<int>((c / g.nx) % g.ny), z = static_cast<int>(c / (g.nx * g.ny));
      const double u = lat.velocity(x, y, z)[0];
      change = std::max(change, std::abs(u - before[c]));
      peak = std::max(peak, std::abs(u));
      before[c] = u;
    }
    if (change < tol * peak) return;
  }
  FAIL() << "no steady state in " << max_steps << " steps";
}

TEST(Lattice3Fluid, PeriodicBoxConservesMassAndGainsTheAppliedMomentum) {
  const Grid g = Grid::box(9, 7, 6, true, true, true);
  Lattice3 lat(g, 0.7, BoundarySpec::from_grid(g), Collision{Relaxation::trt, 0.25});
  testing::randomise(lat, 3);
  lat.set_body_force_density(Vec3(1e-6, -2e-6, 3e-6));
  const double mass = lat.total_mass();
  // Roundoff of the sums over Q cells populations of size up to about 1/3 (a few eps each).
  const double roundoff = 16.0 * std::numeric_limits<double>::epsilon() * Lattice3::Q * static_cast<double>(g.cells());
  for (int s = 0; s < 20; ++s) {
    lat.clear_force_density();
    testing::random_forces(lat, 90 + s, 25, 1e-4);
    double applied[3] = {0.0, 0.0, 0.0};
    for (int z = 0; z < g.nz; ++z)
      for (int y = 0; y < g.ny; ++y)
        for (int x = 0; x < g.nx; ++x)
          for (int a = 0; a < 3; ++a) applied[a] += lat.force_density(a, x, y, z) + lat.body_force_density()[a];
    const Vec3 before = lat.total_unforced_momentum();
    lat.step();
    const Vec3 gained = lat.total_unforced_momentum() - before;
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(gained[a], applied[a], roundoff) << "axis " << a << ", step " << s;
    EXPECT_NEAR(lat.total_mass(), mass, roundoff);
  }
}

// A channel between walls at y = 0 and y = ny, periodic in x and z: both velocity sets project
// onto the same one-dimensional lattice across the channel, so D3Q19 reaches the steady state of
// D2Q9, which is the parabola plus the bounce-back slip of analytic::Poiseuille.
TEST(Lattice3Fluid, PlaneChannelHasTheSteadyStateOfThePlaneLattice) {
  const int ny = 12;
  const double tau = 0.8, g = 1e-6, nu = (tau - 0.5) / 3.0;
  const Grid g3 = Grid::box(1, ny, 2, true, false, true);
  Lattice3 lat3(g3, tau, BoundarySpec::from_grid(g3));
  lat3.set_body_force_density(Vec3(g, 0.0, 0.0));
  const Grid g2{1, ny, true, false};
  Lattice lat2(g2, tau, BoundarySpec::from_grid(g2));
  lat2.set_body_force_density(g, 0.0);
  run_to_steady(lat3, 1e-13);
  run_to_steady(lat2, 1e-13);
  const analytic::Poiseuille exact{static_cast<double>(ny), g, nu, false};
  const double slip = exact.bounce_back_slip(1.0, (tau - 0.5) * (tau - 0.5));
  for (int y = 0; y < ny; ++y) {
    const double u3 = lat3.velocity(0, y, 1)[0], u2 = lat2.velocity(0, y)[0];
    // Roundoff: the two sum other populations (of size ~1/9) in other orders, a few hundred eps.
    EXPECT_NEAR(u3, u2, 1e-14) << "y = " << y;
    EXPECT_NEAR(u3, exact.profile(y + 0.5) + slip, 1e-10 * exact.centreline_velocity()) << "y = " << y;
    EXPECT_NEAR(lat3.velocity(0, y, 0)[2], 0.0, 1e-15);
  }
}

// Relative L2 error of the steady duct flow (N x N section, walls on y and z, flow along x)
// against the series solution at the nodes.
double duct_error(int n, Relaxation relaxation) {
  const double tau = 0.8, nu = (tau - 0.5) / 3.0;
  const double g = 1e-3 / (n * n);  // the same centreline Mach number (about 4e-4) at every N
  const Grid grid = Grid::box(1, n, n, true, false, false);
  Lattice3 lat(grid, tau, BoundarySpec::from_grid(grid), Collision{relaxation, 3.0 / 16.0});
  lat.set_body_force_density(Vec3(g, 0.0, 0.0));
  run_to_steady(lat, 1e-10);
  const analytic::DuctPoiseuille exact{static_cast<double>(n), static_cast<double>(n), g, nu};
  double err = 0.0, norm = 0.0;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y) {
      const double ue = exact.velocity(y + 0.5, z + 0.5);
      const double d = lat.velocity(0, y, z)[0] - ue;
      err += d * d;
      norm += ue * ue;
    }
  return std::sqrt(err / norm);
}

TEST(Lattice3Fluid, SquareDuctConvergesAtSecondOrderToTheSeriesSolution) {
  const double e8 = duct_error(8, Relaxation::bgk), e16 = duct_error(16, Relaxation::bgk);
  const double order = std::log2(e8 / e16);
  ::testing::Test::RecordProperty("bgk_error_16", std::to_string(e16));
  ::testing::Test::RecordProperty("bgk_order", std::to_string(order));
  EXPECT_GT(order, 1.8) << "errors " << e8 << ", " << e16;
  EXPECT_LT(e16, 0.02);
  // TRT at Lambda = 3/16 puts the walls exactly half way: smaller error at the same N.
  const double t16 = duct_error(16, Relaxation::trt);
  ::testing::Test::RecordProperty("trt_error_16", std::to_string(t16));
  EXPECT_LT(t16, e16);
}

// The duct along z (walls on x and y) gives the duct along x, node for node.
TEST(Lattice3Fluid, DuctAlongAnotherAxisGivesTheSameFlow) {
  const int n = 10;
  const double tau = 0.9, g = 1e-6;
  const Grid gx = Grid::box(1, n, n, true, false, false);
  const Grid gz = Grid::box(n, n, 1, false, false, true);
  Lattice3 along_x(gx, tau, BoundarySpec::from_grid(gx)), along_z(gz, tau, BoundarySpec::from_grid(gz));
  along_x.set_body_force_density(Vec3(g, 0.0, 0.0));
  along_z.set_body_force_density(Vec3(0.0, 0.0, g));
  for (int s = 0; s < 3000; ++s) along_x.step(), along_z.step();
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      // The two sum their populations in other orders: roundoff of populations of size ~1/18,
      // a few hundred eps, against a velocity of order 1e-6.
      EXPECT_NEAR(along_z.velocity(a, b, 0)[2], along_x.velocity(0, a, b)[0], 1e-14);
}

std::string saved(const Lattice3& lat) {
  Archive ar;
  lat.save(ar);
  return ar.finish();
}

// A box with an inlet, an outlet, walls, a body force and a force field at the moment of saving,
// stopped at an odd step of the in-place kernel (the swapped layout): the resumed run ends with
// the bytes of the straight one.  A plane checkpoint does not load into it.
TEST(Lattice3Checkpoint, ResumesBitForBitFromTheSwappedLayout) {
  BoundarySpec sides;
  sides.left = BoundaryKind::velocity_inlet;
  sides.right = BoundaryKind::pressure_outlet;
  sides.back = sides.front = P;
  const Grid g = Grid::box(10, 6, 5, false, false, true);
  const Collision trt{Relaxation::trt, 0.25};
  const auto make = [&] {
    Lattice3 lat(g, 0.75, sides, trt);
    testing::randomise(lat, 5);
    lat.set_body_force_density(Vec3(1e-6, 0.0, -1e-6));
    lat.set_inlet_velocity(Side::left, std::function<Vec3(double, double)>([](double y, double) { return Vec3(0.001 * y, 0.0, 0.0); }));
    lat.set_outlet_density(Side::right, 1.002);
    return lat;
  };
  const auto advance = [](Lattice3& lat, int from, int to, bool finish_last) {
    for (int k = from; k < to; ++k) {
      lat.clear_force_density();
      testing::random_forces(lat, 300 + k, 10, 1e-4);
      if (k + 1 < to || finish_last) lat.step();
    }
  };
  Lattice3 straight = make();
  advance(straight, 0, 60, true);
  Lattice3 first = make();
  advance(first, 0, 32, false);  // 31 steps taken, the forcing of the 32nd added
  ASSERT_TRUE(first.swapped());
  const std::string bytes = saved(first);
  Lattice3 resumed(g, 0.75, sides, trt);
  Reader in(bytes);
  resumed.load(in);
  in.expect_end();
  EXPECT_EQ(saved(resumed), bytes);
  resumed.step();
  advance(resumed, 32, 60, true);
  EXPECT_EQ(saved(resumed), saved(straight));

  Lattice plane(Grid{10, 6, false, false}, 0.75, BoundarySpec{}, trt);
  Archive ar;
  plane.save(ar);
  const std::string plane_bytes = ar.finish();
  Reader wrong(plane_bytes);
  EXPECT_THROW(resumed.load(wrong), ArchiveError);
}

TEST(Lattice3, RefusesAPlaneGridForAPlaneSetAndMismatchedZSides) {
  EXPECT_THROW(Lattice(Grid::box(4, 4, 3, false, false, false), 0.8, BoundarySpec{}), std::invalid_argument);
  BoundarySpec sides;  // walls everywhere, the grid periodic in z
  EXPECT_THROW(Lattice3(Grid::box(4, 4, 3, false, false, true), 0.8, sides), std::invalid_argument);
  sides.back = sides.front = P;
  EXPECT_NO_THROW(Lattice3(Grid::box(4, 4, 3, false, false, true), 0.8, sides));
}

}  // namespace
}  // namespace ibdem::lbm
