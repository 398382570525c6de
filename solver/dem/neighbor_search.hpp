#pragma once
// Contact search for disks and spheres.  The cell list is the fast path; brute_force_pairs is its
// O(N²) twin, kept so that the cell list can be changed and checked against it (STYLE.md).
// Both return the pairs (i < j) whose bodies overlap (δ > 0), or whose surfaces are closer than
// a margin (the lubrication correction's reach), sorted, minimum image on periodic axes.  Pairs
// where both bodies have prescribed motion are left out: no contact force can change their
// motion.

#include <array>
#include <cstdint>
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

// The pairs of BasicCellList::pairs (the same list, in the same order) from a list of the pairs
// closer than the margin plus a skin, built by the cell list and kept while no body has moved by
// 0.45 skin since: two bodies then come at most 0.9 skin closer, so every pair now within the
// margin is on the list, and the list is filtered with the cell list's own test.  Rebuilt when a
// body moved further (a wrap across a periodic side counts as a long move), the bodies, their
// prescribed flags or the margin changed.  The DEM's sub-steps move bodies by small fractions of
// a radius, so most of them filter a short list instead of binning every body again.
template <class D>
class BasicVerletPairs {
 public:
  // skin as a fraction of the largest radius.
  explicit BasicVerletPairs(double skin_over_radius = 0.25) : skin_over_radius_(skin_over_radius) {}
  void pairs(const typename D::Particles& p, const typename D::Box& box, double margin, PairList& out);
  long builds() const { return builds_; }

 private:
  bool stale(const typename D::Particles& p, double margin) const;
  double skin_over_radius_;
  BasicCellList<D> cells_;
  PairList near_;                                // pairs closer than margin + skin at the build
  std::array<std::vector<double>, D::dim> x0_;   // positions at the build
  std::vector<std::uint8_t> prescribed0_;
  double margin0_ = -1.0, skin_ = 0.0;
  long builds_ = 0;
};

using CellList = BasicCellList<Disks>;
using SphereCellList = BasicCellList<Spheres>;

extern template class BasicCellList<Disks>;
extern template class BasicCellList<Spheres>;
extern template class BasicVerletPairs<Disks>;
extern template class BasicVerletPairs<Spheres>;

}  // namespace ibdem::dem
