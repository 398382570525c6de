#include "solver/ib/direct_forcing.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "solver/core/parallel.hpp"

namespace ibdem::ib {
namespace {

constexpr double kPi = std::numbers::pi;

struct Fluid {
  explicit Fluid(const Grid& g, double rho0 = 1.0)
      : rho(g.cells(), rho0), ux(g.cells(), 0.0), uy(g.cells(), 0.0), fx(g.cells(), 0.0),
        fy(g.cells(), 0.0) {}
  std::vector<double> rho, ux, uy, fx, fy;
};

double sum(const std::vector<double>& a) {
  double s = 0.0;
  for (double v : a) s += v;
  return s;
}

Markers disk(int owner, double R, int n, const RigidMotion& body) {
  Markers m;
  add_disk_markers(m, owner, R, n, body);
  return m;
}

TEST(DirectForcing, TranslatingDiskInFluidAtRestPushesTheFluidAlongItsVelocity) {
  const Grid g{80, 80, false, false};
  Fluid fl(g);
  const Vec2 U(0.01, 0.005);
  const double R = 10.0;
  const Markers m = disk(0, R, 63, RigidMotion{Vec2(40.3, 39.8), 0.0, U, 0.0});
  DirectForcing ib(g, {});
  const ForcingResult r = ib.apply(m, fl.rho, fl.ux, fl.uy, fl.fx, fl.fy);
  ASSERT_EQ(r.force_on_fluid.size(), 1u);
  // u^nof = 0 and rho = 1: every F_b = 2 U (Eq. 12), so sum_b F_b ds_b = 2 U (2 pi R).
  const Vec2 expected = 2.0 * U * 2.0 * kPi * R;
  EXPECT_NEAR(r.force_on_fluid[0].x(), expected.x(), 1e-12);
  EXPECT_NEAR(r.force_on_fluid[0].y(), expected.y(), 1e-12);
  EXPECT_NEAR(r.torque_on_fluid[0], 0.0, 1e-12);
  // The reaction on the disk, -force_on_fluid, opposes its motion.
  EXPECT_LT((-r.force_on_fluid[0]).dot(U), 0.0);
  EXPECT_NEAR(std::abs(cross(r.force_on_fluid[0], U)), 0.0, 1e-14);
  // The force density on the lattice carries the same total.
  EXPECT_NEAR(sum(fl.fx), expected.x(), 1e-12);
  EXPECT_NEAR(sum(fl.fy), expected.y(), 1e-12);
  EXPECT_EQ(r.active_markers, m.size());
}

TEST(DirectForcing, RotatingDiskExertsTorqueOfItsOwnSign) {
  const Grid g{60, 60, true, true};
  Fluid fl(g);
  const double R = 10.0, omega = 2e-3;
  const Markers m = disk(0, R, 63, RigidMotion{Vec2(30.0, 30.0), 0.2, Vec2::Zero(), omega});
  DirectForcing ib(g, {});
  const ForcingResult r = ib.apply(m, fl.rho, fl.ux, fl.uy, fl.fx, fl.fy);
  // F_b = 2 omega x (X_b - X_p): torque sum_b R * 2 omega R ds = 2 omega R^2 (2 pi R).
  EXPECT_NEAR(r.torque_on_fluid[0], 2.0 * omega * R * R * 2.0 * kPi * R, 1e-10);
  EXPECT_NEAR(r.force_on_fluid[0].norm(), 0.0, 1e-13);
  // Torque of the spread force density about X_p equals the marker torque (first moment).
  double t = 0.0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      t += cross(Vec2(i + 0.5 - 30.0, j + 0.5 - 30.0),
                 Vec2(fl.fx[g.index(i, j)], fl.fy[g.index(i, j)]));
  EXPECT_NEAR(t, r.torque_on_fluid[0], 1e-10);
}

TEST(DirectForcing, MarkerForceIsEquation12OnANonUniformField) {
  const Grid g{64, 48, true, false};
  Fluid fl(g);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t n = g.index(i, j);
      fl.rho[n] = 1.0 + 0.01 * std::sin(0.3 * i) * std::cos(0.2 * j);
      fl.ux[n] = 0.02 * std::sin(2.0 * kPi * i / g.nx);
      fl.uy[n] = 0.01 * std::cos(0.1 * j);
    }
  const Markers m =
      disk(0, 8.0, 50, RigidMotion{Vec2(5.0, 20.0), 0.1, Vec2(-0.01, 0.02), 1e-3});
  for (int iterations : {1, 3}) {
    std::fill(fl.fx.begin(), fl.fx.end(), 0.0);
    std::fill(fl.fy.begin(), fl.fy.end(), 0.0);
    DirectForcing ib(g, {TransferOptions{}, iterations});
    const ForcingResult r = ib.apply(m, fl.rho, fl.ux, fl.uy, fl.fx, fl.fy);
    const TransferOptions o{};
    if (iterations == 1) {
      for (std::size_t b = 0; b < m.size(); ++b) {
        const double rho_b = interpolate_reference(g, o, fl.rho, m.x[b], m.y[b]);
        const double u_b = interpolate_reference(g, o, fl.ux, m.x[b], m.y[b]);
        const double v_b = interpolate_reference(g, o, fl.uy, m.x[b], m.y[b]);
        EXPECT_NEAR(r.marker_fx[b], 2.0 * rho_b * (m.u_target[b] - u_b), 1e-14);
        EXPECT_NEAR(r.marker_fy[b], 2.0 * rho_b * (m.v_target[b] - v_b), 1e-14);
      }
    }
    // The reported slip is that of the corrected velocity u^nof + f / (2 rho), recomputed here
    // from the force density handed back and the reference interpolation.
    std::vector<double> uc(g.cells()), vc(g.cells());
    for (std::size_t n = 0; n < g.cells(); ++n) {
      uc[n] = fl.ux[n] + 0.5 * fl.fx[n] / fl.rho[n];
      vc[n] = fl.uy[n] + 0.5 * fl.fy[n] / fl.rho[n];
    }
    double max_slip = 0.0;
    for (std::size_t b = 0; b < m.size(); ++b) {
      const double du = m.u_target[b] - interpolate_reference(g, o, uc, m.x[b], m.y[b]);
      const double dv = m.v_target[b] - interpolate_reference(g, o, vc, m.x[b], m.y[b]);
      max_slip = std::max(max_slip, std::hypot(du, dv));
    }
    EXPECT_NEAR(r.max_slip, max_slip, 1e-14) << iterations << " iterations";
    // Total force is conserved across the periodic seam the disk straddles.
    EXPECT_NEAR(sum(fl.fx), r.force_on_fluid[0].x(), 1e-12);
    EXPECT_NEAR(sum(fl.fy), r.force_on_fluid[0].y(), 1e-12);
  }
}

TEST(DirectForcing, MultiDirectForcingReducesSlipMonotonically) {
  const Grid g{80, 80, false, false};
  Fluid fl(g);
  const Vec2 U(0.02, -0.01);
  const Markers m = disk(0, 12.5, 79, RigidMotion{Vec2(40.0, 41.0), 0.0, U, 1e-3});
  double prev_max = 1e300, prev_rms = 1e300;
  for (int iterations = 1; iterations <= 8; ++iterations) {
    std::fill(fl.fx.begin(), fl.fx.end(), 0.0);
    std::fill(fl.fy.begin(), fl.fy.end(), 0.0);
    DirectForcing ib(g, {TransferOptions{}, iterations});
    const ForcingResult r = ib.apply(m, fl.rho, fl.ux, fl.uy, fl.fx, fl.fy);
    std::cout << "iterations " << iterations << ": max slip / |U| = " << r.max_slip / U.norm()
              << ", rms slip / |U| = " << r.rms_slip / U.norm() << "\n";
    EXPECT_LT(r.max_slip, prev_max) << iterations;
    EXPECT_LT(r.rms_slip, prev_rms) << iterations;
    EXPECT_LE(r.rms_slip, r.max_slip);
    prev_max = r.max_slip;
    prev_rms = r.rms_slip;
  }
  // A single pass leaves most of the slip (the marker self-interaction is ~3/8, METHOD.md §2);
  // eight passes should remove most of it.
  EXPECT_LT(prev_rms, 0.2 * U.norm());
}

TEST(DirectForcing, MaskedMarkersAreLeftOut) {
  const Grid g{100, 80, false, false};
  Fluid fl(g);
  const double R = 10.0;
  const std::vector<Disk> disks = {Disk{Vec2(40.0, 40.0), R}, Disk{Vec2(59.0, 40.0), R}};
  const std::vector<RigidMotion> bodies = {
      RigidMotion{disks[0].centre, 0.0, Vec2(0.01, 0.0), 0.0},
      RigidMotion{disks[1].centre, 0.0, Vec2(-0.01, 0.0), 0.0}};
  Markers m;
  for (int k = 0; k < 2; ++k) add_disk_markers(m, k, R, 64, bodies[k]);
  mask_markers_inside_disks(m, disks, g);
  // The same marker set with the masked markers removed must give the same forcing.
  Markers kept;
  for (std::size_t b = 0; b < m.size(); ++b) {
    if (!m.active[b]) continue;
    for (auto [dst, src] : {std::pair{&kept.x, &m.x}, {&kept.y, &m.y}, {&kept.ds, &m.ds},
                            {&kept.u_target, &m.u_target}, {&kept.v_target, &m.v_target},
                            {&kept.arm_x, &m.arm_x}, {&kept.arm_y, &m.arm_y},
                            {&kept.body_x, &m.body_x}, {&kept.body_y, &m.body_y}})
      dst->push_back((*src)[b]);
    kept.owner.push_back(m.owner[b]);
    kept.active.push_back(1);
  }
  ASSERT_LT(kept.size(), m.size());
  DirectForcing ib(g, {TransferOptions{}, 2});
  Fluid fl2(g);
  const ForcingResult r1 = ib.apply(m, fl.rho, fl.ux, fl.uy, fl.fx, fl.fy);
  const ForcingResult r2 = ib.apply(kept, fl2.rho, fl2.ux, fl2.uy, fl2.fx, fl2.fy);
  EXPECT_EQ(r1.active_markers, kept.size());
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR((r1.force_on_fluid[k] - r2.force_on_fluid[k]).norm(), 0.0, 1e-14);
    EXPECT_NEAR(r1.torque_on_fluid[k], r2.torque_on_fluid[k], 1e-13);
  }
  EXPECT_NEAR(r1.max_slip, r2.max_slip, 1e-15);
  for (std::size_t n = 0; n < g.cells(); ++n) {
    ASSERT_NEAR(fl.fx[n], fl2.fx[n], 1e-15);
    ASSERT_NEAR(fl.fy[n], fl2.fy[n], 1e-15);
  }
  for (std::size_t b = 0; b < m.size(); ++b)
    if (!m.active[b]) {
      EXPECT_EQ(r1.marker_fx[b], 0.0);
    }
}

TEST(DirectForcing, AddsToTheCallersForceDensityAndConservesItNearAWall) {
  const Grid g{60, 60, false, false};
  Fluid fl(g);
  std::fill(fl.fx.begin(), fl.fx.end(), 1e-4);  // e.g. a driving body force already there
  // A disk half a cell from the left wall: part of every kernel falls beyond the wall.
  const Markers m = disk(0, 8.0, 50, RigidMotion{Vec2(8.5, 30.0), 0.0, Vec2(0.0, 0.01), 0.0});
  DirectForcing ib(g, {TransferOptions{}, 3});
  const ForcingResult r = ib.apply(m, fl.rho, fl.ux, fl.uy, fl.fx, fl.fy);
  EXPECT_NEAR(sum(fl.fx) - 1e-4 * g.cells(), r.force_on_fluid[0].x(), 1e-12);
  EXPECT_NEAR(sum(fl.fy), r.force_on_fluid[0].y(), 1e-12);
  // A second call starts from clean scratch: the same input gives the same force again.
  Fluid fl2(g);
  const ForcingResult r2 = ib.apply(m, fl2.rho, fl2.ux, fl2.uy, fl2.fx, fl2.fy);
  EXPECT_NEAR((r2.force_on_fluid[0] - r.force_on_fluid[0]).norm(), 0.0, 1e-15);
  EXPECT_NEAR(sum(fl2.fy), r.force_on_fluid[0].y(), 1e-12);
}

// A random, non-uniform fluid state: rho near 1, velocities of a few hundredths.
void randomise(Fluid& fl, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (std::size_t n = 0; n < fl.rho.size(); ++n) {
    fl.rho[n] = 1.0 + 0.02 * uni(rng);
    fl.ux[n] = 0.03 * uni(rng);
    fl.uy[n] = 0.03 * uni(rng);
  }
}

// Disks of radius 6 on a square array of pitch 14, jittered, so that the stencils of
// neighbouring disks share nodes; random rigid motions.
Markers disk_array(std::mt19937_64& rng, int per_side, int markers_each) {
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Markers m;
  for (int k = 0; k < per_side * per_side; ++k) {
    const Vec2 c(5.0 + 14.0 * (k % per_side) + uni(rng), 5.0 + 14.0 * (k / per_side) + uni(rng));
    add_disk_markers(m, k, 6.0, markers_each,
                     RigidMotion{c, uni(rng), Vec2(0.01 * uni(rng), 0.01 * uni(rng)), 1e-3 * uni(rng)});
  }
  return m;
}

// One pass over the markers of all bodies gives the force field of one pass per body, summed:
// the marker forces bit for bit (one pass interpolates before it spreads), the field to round-off
// where the stencils of several bodies overlap (the order of the additions differs there).
TEST(DirectForcing, OnePassOverAllBodiesEqualsOnePassPerBody) {
  const Grid g{70, 70, true, false};
  std::mt19937_64 rng(5);
  Fluid fl(g);
  randomise(fl, rng);
  const Markers all = disk_array(rng, 5, 40);
  DirectForcing ib(g, {});
  const ForcingResult r = ib.apply(all, fl.rho, fl.ux, fl.uy, fl.fx, fl.fy);
  std::vector<double> fx(g.cells(), 0.0), fy(g.cells(), 0.0);
  int shared = 0;
  for (int k = 0; k < all.owners(); ++k) {
    Markers one = all;
    for (std::size_t b = 0; b < one.size(); ++b) one.active[b] = one.owner[b] == k;
    std::vector<double> gx(g.cells(), 0.0), gy(g.cells(), 0.0);
    const ForcingResult rk = ib.apply(one, fl.rho, fl.ux, fl.uy, gx, gy);
    for (std::size_t b = 0; b < all.size(); ++b)
      if (all.owner[b] == k) {
        ASSERT_EQ(rk.marker_fx[b], r.marker_fx[b]);
        ASSERT_EQ(rk.marker_fy[b], r.marker_fy[b]);
      }
    EXPECT_EQ(rk.force_on_fluid[k], r.force_on_fluid[k]);
    for (std::size_t n = 0; n < g.cells(); ++n) {
      shared += (gx[n] != 0.0 && fx[n] != 0.0);
      fx[n] += gx[n];
      fy[n] += gy[n];
    }
  }
  ASSERT_GT(shared, 100);  // the bodies' stencils do overlap
  double scale = 0.0;
  for (std::size_t n = 0; n < g.cells(); ++n) scale = std::max({scale, std::abs(fx[n]), std::abs(fy[n])});
  const double tol = 8.0 * std::numeric_limits<double>::epsilon() * scale;
  for (std::size_t n = 0; n < g.cells(); ++n) {
    ASSERT_NEAR(fl.fx[n], fx[n], tol) << "node " << n;
    ASSERT_NEAR(fl.fy[n], fy[n], tol) << "node " << n;
  }
}

// The largest |a - b| over the largest |a| (0 for fields of zeros).
double relative_difference(const std::vector<double>& a, const std::vector<double>& b) {
  EXPECT_EQ(a.size(), b.size());
  double scale = 0.0, diff = 0.0;
  for (std::size_t k = 0; k < a.size() && k < b.size(); ++k)
    scale = std::max(scale, std::abs(a[k])), diff = std::max(diff, std::abs(a[k] - b[k]));
  return scale > 0.0 ? diff / scale : diff;
}

// The stencils by rows sum a regular marker's 16 products column by column (separable), the
// grid's stencils node by node: the same products regrouped, a few roundings of the largest term
// apart.  The bound of the comparisons below, in units of the largest value compared.
constexpr double regrouped = 16.0 * std::numeric_limits<double>::epsilon();

// 441 disks of 40 markers on random fields: enough markers for the threaded loops.
struct Threaded {
  Grid g;
  Fluid base;
  Markers m;
};
Threaded threaded_case(unsigned seed) {
  const Grid g{310, 310, false, true};
  std::mt19937_64 rng(seed);
  Threaded t{g, Fluid(g), {}};
  randomise(t.base, rng);
  t.m = disk_array(rng, 21, 40);
  return t;
}

// Enough markers for the threaded loops: one and two threads give the same bits.
TEST(DirectForcing, ResultDoesNotDependOnTheThreadCount) {
  const auto [g, base, m] = threaded_case(8);
  ASSERT_GE(static_cast<std::ptrdiff_t>(m.size()), parallel_min_markers);
  std::vector<ForcingResult> results;
  std::vector<Fluid> fluids;
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    DirectForcing ib(g, {TransferOptions{}, 2});
    fluids.push_back(base);
    results.push_back(ib.apply(m, fluids.back().rho, fluids.back().ux, fluids.back().uy, fluids.back().fx,
                               fluids.back().fy));
  }
  omp_set_num_threads(1);
  EXPECT_EQ(results[0].marker_fx, results[1].marker_fx);
  EXPECT_EQ(results[0].marker_fy, results[1].marker_fy);
  EXPECT_EQ(results[0].max_slip, results[1].max_slip);
  EXPECT_EQ(fluids[0].fx, fluids[1].fx);
  EXPECT_EQ(fluids[0].fy, fluids[1].fy);
}

// The slot-map forcing into zero fields (the coupled solver's: stencils by rows, the single pass,
// the spreading split over two threads by ranges of entries) gives the grid-field forcing's
// marker forces, slips, loads and force density to rounding (the sums regrouped), and the same
// bits on one thread and on two, with the markers many enough for the threaded loops and disks
// that share stencil nodes.
TEST(DirectForcing, ForcingIntoZeroFieldsAgreesWithTheGridForcingAndNotWithTheThreadCount) {
  const auto [g, base, m] = threaded_case(23);
  ASSERT_GE(static_cast<std::ptrdiff_t>(m.size()), parallel_min_markers);
  Fluid reference = base;
  DirectForcing on_grid(g, {});
  const ForcingResult r = on_grid.apply(m, reference.rho, reference.ux, reference.uy, reference.fx, reference.fy);
  std::vector<std::uint32_t> slot(g.cells());
  for (std::size_t n = 0; n < slot.size(); ++n) slot[n] = static_cast<std::uint32_t>(n);
  std::vector<ForcingResult> results;
  std::vector<Fluid> fluids;
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    fluids.push_back(base);
    Fluid& a = fluids.back();
    DirectForcing ib(g, {});
    results.push_back(ib.apply_into_zero(m, slot, a.rho, a.ux, a.uy, a.fx, a.fy));
    omp_set_num_threads(1);
  }
  const ForcingResult& c = results[0];
  double worst = 0.0;
  for (const double d :
       {relative_difference(r.marker_fx, c.marker_fx), relative_difference(r.marker_fy, c.marker_fy),
        relative_difference(reference.fx, fluids[0].fx), relative_difference(reference.fy, fluids[0].fy),
        relative_difference(r.torque_on_fluid, c.torque_on_fluid)}) {
    EXPECT_LE(d, regrouped);
    worst = std::max(worst, d);
  }
  EXPECT_NEAR(c.max_slip, r.max_slip, regrouped * r.max_slip);
  EXPECT_NEAR(c.rms_slip, r.rms_slip, regrouped * r.max_slip);
  EXPECT_EQ(r.active_markers, c.active_markers);
  ASSERT_EQ(r.force_on_fluid.size(), c.force_on_fluid.size());
  for (std::size_t o = 0; o < r.force_on_fluid.size(); ++o)
    EXPECT_LE((c.force_on_fluid[o] - r.force_on_fluid[o]).norm(), regrouped * r.force_on_fluid[o].norm());
  std::cout << "rows against the grid's stencils: largest difference " << worst / std::numeric_limits<double>::epsilon()
            << " eps of the largest value\n";
  // The same bits on two threads.
  EXPECT_EQ(results[0].marker_fx, results[1].marker_fx);
  EXPECT_EQ(results[0].marker_fy, results[1].marker_fy);
  EXPECT_EQ(results[0].max_slip, results[1].max_slip);
  EXPECT_EQ(results[0].rms_slip, results[1].rms_slip);
  EXPECT_EQ(results[0].torque_on_fluid, results[1].torque_on_fluid);
  for (std::size_t o = 0; o < r.force_on_fluid.size(); ++o)
    EXPECT_EQ(results[0].force_on_fluid[o], results[1].force_on_fluid[o]);
  EXPECT_EQ(fluids[0].fx, fluids[1].fx);
  EXPECT_EQ(fluids[0].fy, fluids[1].fy);
}

// Fields that hold only the nodes near the markers (the coupled solver's patch), in another
// order than the grid's: the same marker forces, slips and force density to rounding (stencils by
// rows, the sums regrouped), with one and with two forcing iterations, near a wall and across a
// periodic seam; nothing written off the patch.
TEST(DirectForcing, CompactFieldsAgreeWithGridFields) {
  const Grid g{75, 80, true, false};
  std::mt19937_64 rng(21);
  Fluid grid_fl(g);
  randomise(grid_fl, rng);
  Markers m = disk_array(rng, 5, 40);
  // One disk across the seam x = 0 and against the wall y = 0.
  add_disk_markers(m, 25, 6.0, 40, RigidMotion{Vec2(1.3, 5.2), 0.3, Vec2(0.01, -0.004), 2e-3});
  // Slots: the nodes within reach of a marker, numbered from the top row down.
  std::vector<std::uint32_t> slot(g.cells(), 0);
  std::vector<std::size_t> nodes;
  for (int y = g.ny - 1; y >= 0; --y)
    for (int x = 0; x < g.nx; ++x) {
      bool near = false;
      for (std::size_t b = 0; b < m.size() && !near; ++b) {
        double dx = std::abs(x + 0.5 - m.x[b]);
        dx = std::min(dx, g.nx - dx);
        near = dx < 2.5 && std::abs(y + 0.5 - m.y[b]) < 2.5;
      }
      if (!near) continue;
      slot[g.index(x, y)] = static_cast<std::uint32_t>(nodes.size());
      nodes.push_back(g.index(x, y));
    }
  for (int iterations : {1, 2}) {
    Fluid a = grid_fl;
    std::vector<double> rho(nodes.size()), ux(nodes.size()), uy(nodes.size());
    std::vector<double> fx(nodes.size(), 0.0), fy(nodes.size(), 0.0);
    for (std::size_t k = 0; k < nodes.size(); ++k)
      rho[k] = a.rho[nodes[k]], ux[k] = a.ux[nodes[k]], uy[k] = a.uy[nodes[k]];
    DirectForcing on_grid(g, {TransferOptions{}, iterations}), on_patch(g, {TransferOptions{}, iterations});
    const ForcingResult r = on_grid.apply(m, a.rho, a.ux, a.uy, a.fx, a.fy);
    const ForcingResult c = on_patch.apply(m, slot, rho, ux, uy, fx, fy);
    EXPECT_LE(relative_difference(r.marker_fx, c.marker_fx), regrouped) << iterations << " iterations";
    EXPECT_LE(relative_difference(r.marker_fy, c.marker_fy), regrouped) << iterations << " iterations";
    EXPECT_NEAR(c.max_slip, r.max_slip, regrouped * r.max_slip);
    EXPECT_NEAR(c.rms_slip, r.rms_slip, regrouped * r.max_slip);
    EXPECT_LE(relative_difference(r.torque_on_fluid, c.torque_on_fluid), regrouped);
    ASSERT_EQ(r.force_on_fluid.size(), c.force_on_fluid.size());
    for (std::size_t o = 0; o < r.force_on_fluid.size(); ++o)
      EXPECT_LE((c.force_on_fluid[o] - r.force_on_fluid[o]).norm(), regrouped * r.force_on_fluid[o].norm());
    std::vector<char> on_patch_node(g.cells(), 0);
    std::vector<double> grid_at_patch(nodes.size());
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      grid_at_patch[k] = a.fx[nodes[k]];
      on_patch_node[nodes[k]] = 1;
    }
    EXPECT_LE(relative_difference(grid_at_patch, fx), regrouped) << iterations << " iterations";
    for (std::size_t k = 0; k < nodes.size(); ++k) grid_at_patch[k] = a.fy[nodes[k]];
    EXPECT_LE(relative_difference(grid_at_patch, fy), regrouped) << iterations << " iterations";
    for (std::size_t n = 0; n < g.cells(); ++n)  // the grid pass wrote nothing off the patch
      if (!on_patch_node[n]) ASSERT_TRUE(a.fx[n] == 0.0 && a.fy[n] == 0.0) << "node " << n;
  }
  // A stencil node without a slot in the fields is refused.
  std::vector<double> few(nodes.size() / 2, 1.0), few_f(nodes.size() / 2, 0.0);
  DirectForcing ib(g, {});
  EXPECT_THROW(ib.apply(m, slot, few, few, few, few_f, few_f), std::invalid_argument);
}

TEST(DirectForcing, RejectsBadInput) {
  const Grid g{10, 10, false, false};
  EXPECT_THROW(DirectForcing(g, {TransferOptions{}, 0}), std::invalid_argument);
  DirectForcing ib(g, {});
  Fluid fl(g);
  std::vector<double> short_field(5, 0.0);
  const Markers m = disk(0, 3.0, 12, RigidMotion{Vec2(5.0, 5.0), 0.0, Vec2::Zero(), 0.0});
  EXPECT_THROW(ib.apply(m, short_field, fl.ux, fl.uy, fl.fx, fl.fy), std::invalid_argument);
}

TEST(DirectForcing, TimingOfOnePassWithSixtyMarkers) {
  // Not a pass/fail check (shared machine): records the cost of one forcing pass at the
  // paper's single-disk resolution, 200 x 600 lattice, D = 25, N_L = 60.
  const Grid g{200, 600, false, false};
  Fluid fl(g);
  const Markers m = disk(0, 12.5, 60, RigidMotion{Vec2(100.0, 400.0), 0.0, Vec2(0.0, -0.01), 0.0});
  for (int iterations : {1, 3}) {
    DirectForcing ib(g, {TransferOptions{}, iterations});
    const int reps = 20000;
    double checksum = 0.0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < reps; ++k)
      checksum += ib.apply(m, fl.rho, fl.ux, fl.uy, fl.fx, fl.fy).force_on_fluid[0].y();
    const auto t1 = std::chrono::steady_clock::now();
    const double us = std::chrono::duration<double, std::micro>(t1 - t0).count() / reps;
    std::cout << "one forcing pass, 60 markers, Peskin-4, " << iterations
              << " iteration(s): " << us << " us\n";
    RecordProperty("microseconds_per_pass_iterations_" + std::to_string(iterations),
                   std::to_string(us));
    EXPECT_TRUE(std::isfinite(checksum));
  }
}

}  // namespace
}  // namespace ibdem::ib
