#pragma once
// Random near-equilibrium lattice states for the property and equivalence tests, on a lattice of
// either dimension.

#include <random>

#include "solver/lbm/lattice.hpp"

namespace ibdem::lbm::testing {

// f_i = f_i^eq(rho, u) (1 + noise xi_i): rho within 1 +- 0.02, |u_a| <= 0.05, |xi_i| <= 0.01,
// the regime of the paper's runs (Ma < 0.1) with a non-equilibrium part for the collision to act on.
template <class L>
void randomise(L& lat, unsigned seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  using Vec = typename L::Vec;
  lat.initialise_equilibrium(std::function<double(int, int, int)>([&](int, int, int) { return 1.0 + 0.02 * uni(gen); }),
                             std::function<Vec(int, int, int)>([&](int, int, int) {
                               Vec u;
                               for (int a = 0; a < L::D; ++a) u[a] = 0.05 * uni(gen);
                               return u;
                             }));
  const Grid& g = lat.grid();
  for (int z = 0; z < g.nz; ++z)
    for (int y = 0; y < g.ny; ++y)
      for (int x = 0; x < g.nx; ++x)
        for (int q = 0; q < L::Q; ++q)
          lat.set_population(q, x, y, z, lat.population(q, x, y, z) * (1.0 + 0.01 * uni(gen)));
}

// Force density of magnitude up to `amplitude` on `count` random nodes (repeats add up).
template <class L>
void random_forces(L& lat, unsigned seed, int count, double amplitude) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const Grid& g = lat.grid();
  std::uniform_int_distribution<int> px(0, g.nx - 1), py(0, g.ny - 1), pz(0, g.nz - 1);
  for (int i = 0; i < count; ++i) {
    const int x = px(gen), y = py(gen);
    const int z = L::D == 3 ? pz(gen) : 0;
    typename L::Vec f;
    for (int a = 0; a < L::D; ++a) f[a] = amplitude * uni(gen);
    lat.add_force_density(x, y, z, f);
  }
}

}  // namespace ibdem::lbm::testing
