#pragma once
// Contact search for disks and spheres.  The cell list is the fast path; brute_force_pairs is its
// O(N²) twin, kept so that the cell list can be changed and checked against it (STYLE.md).
// Both return the pairs (i < j) whose bodies overlap (δ > 0), or whose surfaces are closer than
// a margin (the lubrication correction's reach), sorted, minimum image on periodic axes.  Pairs
// where both bodies have prescribed motion are left out: no contact force can change their
// motion.

#include <array>
#include <utility>
#include <vector>

#include "solver/dem/dimension.hpp"

namespace ibdem::dem {

using PairList = std::vector<std::pair<int, int>>;

void brute_force_pairs(const Particles& p, const Box& box, PairList& out, double margin = 0.0);
void brute_force_pairs(const Particles3& p, const Box3& box, PairList& out, double margin = 0.0);

template <class D>
class BasicCellList {
 public:
  // Bins the particles into cells no smaller than the largest diameter plus the margin along
  // each axis, so that every pair closer than the margin lies in the same or a neighbouring
  // cell, and no more than about four cells per particle (coarser in a sparse box).  Positions
  // outside the box (a body pressed into a wall) go to the nearest edge cell.  pairs() uses the
  // margin of the last build().
  void build(const typename D::Particles& p, const typename D::Box& box, double margin = 0.0);
  void pairs(const typename D::Particles& p, const typename D::Box& box, PairList& out) const;

  int cells_x() const { return n_[0]; }
  int cells_y() const { return n_[1]; }
  int cells_z() const { return n_[2]; }

 private:
  int cell_index(const typename D::Particles& p, int i) const;
  std::array<int, 3> n_{0, 0, 1};      // cells along x, y, z (one along z in the plane)
  std::array<double, 3> h_{0, 0, 0};   // cell size
  double margin_ = 0.0;
  std::vector<int> head_;  // first particle in each cell, −1 if none
  std::vector<int> next_;  // next particle in the same cell
};

using CellList = BasicCellList<Disks>;
using SphereCellList = BasicCellList<Spheres>;

extern template class BasicCellList<Disks>;
extern template class BasicCellList<Spheres>;

}  // namespace ibdem::dem
