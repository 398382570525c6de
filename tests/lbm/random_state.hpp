#pragma once
// Random near-equilibrium lattice states for the property and equivalence tests.

#include <random>

#include "solver/lbm/lattice.hpp"

namespace ibdem::lbm::testing {

// f_i = f_i^eq(rho, u) (1 + noise xi_i): rho within 1 +- 0.02, |u_a| <= 0.05, |xi_i| <= 0.01,
// the regime of the paper's runs (Ma < 0.1) with a non-equilibrium part for the collision to act on.
inline void randomise(Lattice& lat, unsigned seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  lat.initialise_equilibrium([&](int, int) { return 1.0 + 0.02 * uni(gen); },
                             [&](int, int) { return Vec2(0.05 * uni(gen), 0.05 * uni(gen)); });
  const Grid& g = lat.grid();
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x)
      for (int q = 0; q < d2q9::Q; ++q)
        lat.set_population(q, x, y, lat.population(q, x, y) * (1.0 + 0.01 * uni(gen)));
}

// Force density of magnitude up to `amplitude` on `count` random nodes (repeats add up).
inline void random_forces(Lattice& lat, unsigned seed, int count, double amplitude) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::uniform_int_distribution<int> px(0, lat.grid().nx - 1), py(0, lat.grid().ny - 1);
  for (int i = 0; i < count; ++i)
    lat.add_force_density(px(gen), py(gen), amplitude * uni(gen), amplitude * uni(gen));
}

}  // namespace ibdem::lbm::testing
