#include "verification/run/observers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ibdem {

double lattice_mach(const lbm::Lattice& lat) {
  const Grid& g = lat.grid();
  double umax = 0.0;
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x) umax = std::max(umax, lat.velocity(x, y).norm());
  return umax / std::sqrt(d2q9::cs2);
}

std::set<long> field_output_steps(const CaseSpec& c, const LatticeUnits& u, long steps) {
  std::set<long> out;
  for (double t : c.run.field_output) out.insert(std::min(steps, static_cast<long>(std::llround(t / u.dt()))));
  return out;
}

void FieldSnapshots::add(const vtk::Image& im, std::vector<std::pair<std::string, std::string>>& files) {
  char name[64];
  std::snprintf(name, sizeof name, "field_%04zu.vti", written_.size());
  files.emplace_back(std::string("fields/") + name, vtk::image_data(im));
  written_.emplace_back(im.time, name);
}

void FieldSnapshots::finish(std::vector<std::pair<std::string, std::string>>& files) const {
  if (!written_.empty()) files.emplace_back("fields/fields.pvd", vtk::collection(written_));
}

}  // namespace ibdem
