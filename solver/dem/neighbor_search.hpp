#pragma once
// Disk–disk contact search.  The cell list is the fast path; brute_force_pairs is its O(N²)
// twin, kept so that the cell list can be changed and checked against it (STYLE.md).
// Both return the pairs (i < j) whose disks overlap (δ > 0), sorted, minimum image on
// periodic axes.  Pairs where both bodies have prescribed motion are left out: no contact
// force can change their motion.

#include <utility>
#include <vector>

#include "solver/dem/particles.hpp"

namespace ibdem::dem {

using PairList = std::vector<std::pair<int, int>>;

void brute_force_pairs(const Particles& p, const Box& box, PairList& out);

class CellList {
 public:
  // Bins the particles into square-ish cells no smaller than the largest diameter, so that
  // every overlapping pair lies in the same or a neighbouring cell, and no more than about
  // four cells per particle (coarser in a sparse box).  Positions outside the box (a disk
  // pressed into a wall) go to the nearest edge cell.
  void build(const Particles& p, const Box& box);
  void pairs(const Particles& p, const Box& box, PairList& out) const;

  int cells_x() const { return nx_; }
  int cells_y() const { return ny_; }

 private:
  int cell_index(double x, double y) const;
  int nx_ = 0, ny_ = 0;
  double hx_ = 0.0, hy_ = 0.0;
  std::vector<int> head_;  // first particle in each cell, −1 if none
  std::vector<int> next_;  // next particle in the same cell
};

}  // namespace ibdem::dem
