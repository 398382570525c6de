// Cost of the immersed boundary and the DEM in one coupled step against the number of disks, at
// a fixed solid fraction: k x k disks of D = 20 spacings (63 markers each) on a square array of
// pitch 50 spacings in a closed box of 50 k x 50 k nodes (solid fraction 0.126), k = 8, 16, 32,
// 64, i.e. 64 ... 4096 disks.  The k = 8 row is the 64 disks in 400 x 400 of tracker issue 13.
//
// The disks (rho_p / rho_f = 1.01, the DKT case's contact model and scales: tau 0.65, g 0.0245,
// U_0 0.0565 in lattice units) sit on the array with a deterministic jitter; the bottom row rests
// on the bottom wall, so a contact is possible at every step and the DEM sub-cycles the whole
// system (DEM sub-steps per fluid step: counter "substeps"), as it does in a settling suspension
// once the first disk has landed.
//
// Counters, per coupled step, from CoupledSolver::timings() over the timed steps:
//   ib_ms, dem_ms, lattice_ms, ib_dem_ms, and ib_dem_share = (ib + dem) / (ib + dem + lattice);
//   node_updates_per_marker = ((ib + dem) / markers) / (lattice / nodes); the IB's parts patch_ms,
//   moments_ms, forcing_ms, loads_ms, hand_over_ms.
// The log-log slope of ib_dem_ms against the number of markers is computed from the JSON output:
//   build/tests/ibdem_perf --benchmark_filter=CoupledStep --benchmark_repetitions=3
//     --benchmark_format=json --benchmark_out=coupled.json && python3 tests/perf/scaling_slope.py coupled.json

#include <benchmark/benchmark.h>
#include <omp.h>

#include <random>

#include "solver/coupling/coupled_solver.hpp"

namespace {

using namespace ibdem;
using namespace ibdem::coupling;

constexpr double pitch = 50.0, radius = 10.0;
constexpr int markers_per_disk = 63;

dem::ContactModel dkt_contacts() {
  dem::ContactParameters p;
  p.delta_max_over_radius = 0.002;
  p.restitution = 1.0;
  p.friction = 0.3;
  p.impact_velocity = 0.0565;
  p.tangential_stiffness_ratio = 1.0;
  p.tangential_damping = 0.0;
  return dem::ContactModel(p);
}

CoupledSolver make_suspension(int k) {
  const int n = static_cast<int>(pitch) * k;
  const Grid g{n, n, false, false};
  lbm::Lattice lat(g, 0.65, lbm::BoundarySpec::from_grid(g));
  lat.initialise_uniform(1.0, 0.0, 0.0);
  CouplingOptions opt;
  opt.gravity = Vec2(0.0, -0.0245);
  opt.marker_retraction = 0.438;
  CoupledSolver s(std::move(lat), dem::System(dkt_contacts(), dem::Box::closed(n, n, false, false)), opt);
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> jitter(-5.0, 5.0);
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) {
      BodySpec b;
      b.radius = radius;
      b.density = 1.01;
      b.markers = markers_per_disk;
      const double x = (i + 0.5) * pitch + jitter(rng), y = (j + 0.5) * pitch + jitter(rng);
      b.position = Vec2(x, j == 0 ? radius : y);
      s.add_body(b);
    }
  return s;
}

void BM_CoupledStep(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  omp_set_num_threads(static_cast<int>(state.range(1)));
  CoupledSolver s = make_suspension(k);
  for (int i = 0; i < 2; ++i) s.step();  // past the first step's internal-momentum start
  const Timings before = s.timings();
  for (auto _ : state) {
    s.step();
    benchmark::ClobberMemory();
  }
  const Timings& after = s.timings();
  const double steps = static_cast<double>(after.steps - before.steps);
  const double ib = (after.ib - before.ib) / steps, dem = (after.dem - before.dem) / steps;
  const double lattice = (after.lattice - before.lattice) / steps;
  state.counters["disks"] = k * k;
  state.counters["markers"] = k * k * markers_per_disk;
  state.counters["nodes"] = static_cast<double>(s.lattice().grid().cells());
  state.counters["substeps"] = s.substeps();
  state.counters["ib_ms"] = 1e3 * ib;
  state.counters["dem_ms"] = 1e3 * dem;
  state.counters["lattice_ms"] = 1e3 * lattice;
  state.counters["ib_dem_ms"] = 1e3 * (ib + dem);
  state.counters["ib_dem_share"] = (ib + dem) / (ib + dem + lattice);
  // Node updates a marker costs: (IB + DEM) / markers over lattice / nodes (tracker issue 26).
  const double markers = k * k * markers_per_disk, nodes = static_cast<double>(s.lattice().grid().cells());
  state.counters["node_updates_per_marker"] = ((ib + dem) / markers) / (lattice / nodes);
  const Timings::IbParts &p0 = before.ib_parts, &p1 = after.ib_parts;
  const double ib_steps = static_cast<double>(p1.steps - p0.steps);
  state.counters["patch_ms"] = 1e3 * (p1.patch - p0.patch) / ib_steps;
  state.counters["moments_ms"] = 1e3 * (p1.moments - p0.moments) / ib_steps;
  state.counters["forcing_ms"] = 1e3 * (p1.forcing - p0.forcing) / ib_steps;
  state.counters["loads_ms"] = 1e3 * (p1.loads - p0.loads) / ib_steps;
  state.counters["hand_over_ms"] = 1e3 * (p1.hand_over - p0.hand_over) / ib_steps;
}

}  // namespace

BENCHMARK(BM_CoupledStep)
    ->ArgNames({"k", "threads"})
    ->ArgsProduct({{8, 16, 32, 64}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
