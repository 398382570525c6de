// Throughput of the three-dimensional (D3Q19) step: the lattice's in-place sweep
// (BM_Lattice3InPlace, the generic collision of solver/lbm/collide_stream_fused.cpp, two steps
// per iteration so that both layouts count) against a bare two-lattice structure-of-arrays
// D3Q19 BGK kernel written here for the comparison (BM_Bare3TwoLattice: pull from the 19
// neighbour rows of a periodic box, nothing else), in the same run, at 64^3 and 200^3 on 1 and
// 2 threads, in million lattice updates per second:
//   build/tests/ibdem_perf --benchmark_filter='Lattice3InPlace|Bare3TwoLattice'
//     --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Both run a periodic box at rest with small random perturbations and tau = 0.6.

#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <utility>
#include <vector>

#include "solver/lbm/lattice.hpp"
#include "solver/lbm/velocity_set.hpp"

namespace {

using ibdem::Grid;
using ibdem::lbm::D3Q19;
using ibdem::lbm::Lattice3;

void counters(benchmark::State& state, double nodes, int steps, int threads) {
  state.counters["MLUPS"] =
      benchmark::Counter(nodes * steps * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["threads"] = threads;
}

// The lattice's in-place step on a periodic box; with "forced" the square duct of S1 instead
// (walls on the x and y sides, periodic along z, a body force along z at every node), the set-up
// whose MLUPS `ibdem run verification/cases/duct_poiseuille.json` reports.
void BM_Lattice3InPlace(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), threads = static_cast<int>(state.range(1));
  const bool duct = state.range(2) != 0;
  omp_set_num_threads(threads);
  const Grid g = Grid::box(n, n, n, !duct, !duct, true);
  Lattice3 lat(g, 0.6, ibdem::lbm::BoundarySpec::from_grid(g));
  lat.initialise_uniform(1.0, Lattice3::Vec(0.01, -0.005, 0.002));
  if (duct) lat.set_body_force_density(Lattice3::Vec(0.0, 0.0, 1e-6));
  lat.set_kernel(ibdem::lbm::StepKernel::in_place);
  for (int i = 0; i < 2; ++i) lat.step();
  for (auto _ : state) {
    lat.step();
    lat.step();
    benchmark::ClobberMemory();
  }
  counters(state, static_cast<double>(g.cells()), 2, threads);
}

struct FreeDeleter {
  void operator()(double* p) const { std::free(p); }
};

// The bare kernel: f_q(x) of the new lattice pulled from f_q(x - e_q) of the old one, BGK with
// the second-order equilibrium, one row (fixed y, z) at a time, the x wrap at the row's ends.
class Bare3 {
 public:
  explicit Bare3(int n) : n_(n), cells_(static_cast<std::size_t>(n) * n * n) {
    for (auto* b : {&a_, &b_}) {
      b->reset(static_cast<double*>(std::aligned_alloc(64, (19 * cells_ * sizeof(double) + 63) / 64 * 64)));
#pragma omp parallel for schedule(static)
      for (std::size_t c = 0; c < cells_; ++c)
        for (int q = 0; q < 19; ++q) (*b)[q * cells_ + c] = D3Q19::w[q];
    }
  }
  void step(double omega) {
    const double* in = a_.get();
    double* out = b_.get();
    const int n = n_;
#pragma omp parallel for schedule(static)
    for (int row = 0; row < n * n; ++row) {
      const int y = row % n, z = row / n;
      const double* src[19];
      double* dst[19];
      for (int q = 0; q < 19; ++q) {
        const int sy = (y - D3Q19::e[q][1] + n) % n, sz = (z - D3Q19::e[q][2] + n) % n;
        src[q] = in + q * cells_ + (static_cast<std::size_t>(sz) * n + sy) * n;
        dst[q] = out + q * cells_ + static_cast<std::size_t>(row) * n;
      }
      collide(src, dst, omega, 0, 1, true);
      collide(src, dst, omega, 1, n - 1, false);
      collide(src, dst, omega, n - 1, n, true);
    }
    std::swap(a_, b_);
  }

 private:
  // Nodes [x0, x1) of a row; wrap: read x - e_qx modulo n (the row's two end nodes).  The
  // direction loops unrolled and the node loop vectorised (ivdep: the two lattices never overlap).
  void collide(const double* const* src, double* const* dst, double omega, int x0, int x1, bool wrap) const {
    if (wrap) {
      for (int x = x0; x < x1; ++x) node(src, dst, omega, x, true);
      return;
    }
#pragma GCC ivdep
    for (int x = x0; x < x1; ++x) node(src, dst, omega, x, false);
  }

  [[gnu::always_inline]] void node(const double* const* src, double* const* dst, double omega, int x, bool wrap) const {
    const int n = n_;
    double f[19];
#pragma GCC unroll 19
    for (int q = 0; q < 19; ++q) f[q] = src[q][wrap ? (x - D3Q19::e[q][0] + n) % n : x - D3Q19::e[q][0]];
    double rho = 0.0, jx = 0.0, jy = 0.0, jz = 0.0;
#pragma GCC unroll 19
    for (int q = 0; q < 19; ++q) {
      rho += f[q];
      jx += D3Q19::e[q][0] * f[q];
      jy += D3Q19::e[q][1] * f[q];
      jz += D3Q19::e[q][2] * f[q];
    }
    const double ux = jx / rho, uy = jy / rho, uz = jz / rho;
    const double base = 1.0 - 1.5 * (ux * ux + uy * uy + uz * uz);
#pragma GCC unroll 19
    for (int q = 0; q < 19; ++q) {
      const double eu = D3Q19::e[q][0] * ux + D3Q19::e[q][1] * uy + D3Q19::e[q][2] * uz;
      const double feq = D3Q19::w[q] * rho * (base + 3.0 * eu + 4.5 * eu * eu);
      dst[q][x] = f[q] + omega * (feq - f[q]);
    }
  }

  int n_;
  std::size_t cells_;
  std::unique_ptr<double[], FreeDeleter> a_, b_;
};

void BM_Bare3TwoLattice(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), threads = static_cast<int>(state.range(1));
  omp_set_num_threads(threads);
  Bare3 bare(n);
  bare.step(1.0 / 0.6);
  for (auto _ : state) {
    bare.step(1.0 / 0.6);
    benchmark::ClobberMemory();
  }
  counters(state, static_cast<double>(n) * n * n, 1, threads);
}

void sizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"n", "threads"})->ArgsProduct({{64, 200}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();
}

}  // namespace

BENCHMARK(BM_Lattice3InPlace)->ArgNames({"n", "threads", "duct"})->ArgsProduct({{64, 200}, {1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Bare3TwoLattice)->Apply(sizes);
