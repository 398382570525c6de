// Cost of one DEM contact step (search, contact forces, both half-kicks) in a dense periodic
// granular gas with friction and damping, per particle; cell list against the O(N²) twin.

#include <benchmark/benchmark.h>

#include <numbers>
#include <random>

#include "solver/dem/system.hpp"

namespace {

using namespace ibdem;
using namespace ibdem::dem;

System make_gas(int side, SearchMethod search) {
  ContactParameters cp;
  cp.delta_max_over_radius = 0.05;
  cp.restitution = 0.7;
  cp.friction = 0.3;
  cp.impact_velocity = 1.0;
  const double spacing = 10.0;
  Box box{side * spacing, side * spacing, true, true, false, false, false, false};
  System s(ContactModel(cp), box);
  s.set_search(search);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int i = 0; i < side * side; ++i) {
    ParticleSpec p;
    p.radius = 3.5 + uni(rng);
    p.mass = std::numbers::pi * p.radius * p.radius;
    p.position = Vec2((i % side + 0.5) * spacing, (i / side + 0.5) * spacing);
    p.velocity = Vec2(2.0 * uni(rng) - 1.0, 2.0 * uni(rng) - 1.0);
    s.add_particle(p);
  }
  return s;
}

void run(benchmark::State& state, SearchMethod search) {
  const int side = static_cast<int>(state.range(0));
  System s = make_gas(side, search);
  const double dt = s.time_step(50);
  for (int i = 0; i < 2000; ++i) s.step(dt);  // let contacts form
  for (auto _ : state) {
    s.step(dt);
    benchmark::ClobberMemory();
  }
  state.counters["particles"] = side * side;
  state.counters["contacts"] = s.active_contacts();
  state.counters["particle_steps/s"] = benchmark::Counter(
      static_cast<double>(side * side), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_DemStepCellList(benchmark::State& state) { run(state, SearchMethod::cell_list); }
void BM_DemStepBruteForce(benchmark::State& state) { run(state, SearchMethod::brute_force); }

}  // namespace

BENCHMARK(BM_DemStepCellList)->Arg(10)->Arg(32)->Arg(100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DemStepBruteForce)->Arg(10)->Arg(32)->Unit(benchmark::kMicrosecond);
