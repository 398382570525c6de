#include "solver/dem/neighbor_search.hpp"

#include <algorithm>
#include <cmath>

namespace ibdem::dem {

namespace {

template <class D>
bool overlapping(const typename D::Particles& p, const typename D::Box& box, int i, int j, double margin) {
  const auto x = D::position(p);
  const typename D::Vec d = D::separation(box, value_at<typename D::Vec>(x, i), value_at<typename D::Vec>(x, j));
  const double reach = p.radius[i] + p.radius[j] + margin;
  return d.squaredNorm() < reach * reach;
}

template <class P>
bool both_prescribed(const P& p, int i, int j) { return p.prescribed[i] && p.prescribed[j]; }

template <class D>
void brute_force(const typename D::Particles& p, const typename D::Box& box, PairList& out, double margin) {
  out.clear();
  const int n = p.size();
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (!both_prescribed(p, i, j) && overlapping<D>(p, box, i, j, margin)) out.emplace_back(i, j);
}

}  // namespace

void brute_force_pairs(const Particles& p, const Box& box, PairList& out, double margin) {
  brute_force<Disks>(p, box, out, margin);
}
void brute_force_pairs(const Particles3& p, const Box3& box, PairList& out, double margin) {
  brute_force<Spheres>(p, box, out, margin);
}

template <class D>
void BasicCellList<D>::build(const typename D::Particles& p, const typename D::Box& box, double margin) {
  double r_max = 0.0;
  for (double r : p.radius) r_max = std::max(r_max, r);
  margin_ = margin;
  const double reach = std::max(2.0 * r_max + margin, 1e-300);
  for (int k = 0; k < D::dim; ++k) n_[k] = std::max(1, static_cast<int>(std::floor(D::length(box, k) / reach)));
  // A sparse box (few bodies in a large domain) would otherwise clear and scan far more cells
  // than there are particles at every step.  Larger cells are still correct (every
  // overlapping pair stays within neighbouring cells), so coarsen to about 4 cells per body,
  // halving the axis with the most cells (the first of equals).
  const long long max_cells = 4LL * p.size() + 64;
  while (static_cast<long long>(n_[0]) * n_[1] * n_[2] > max_cells) {
    const int k = static_cast<int>(std::max_element(n_.begin(), n_.begin() + D::dim) - n_.begin());
    n_[k] = std::max(1, n_[k] / 2);
  }
  for (int k = 0; k < D::dim; ++k) h_[k] = D::length(box, k) / n_[k];
  head_.assign(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2], -1);
  next_.assign(p.size(), -1);
  for (int i = p.size() - 1; i >= 0; --i) {
    const int c = cell_index(p, i);
    next_[i] = head_[c];
    head_[c] = i;
  }
}

template <class D>
int BasicCellList<D>::cell_index(const typename D::Particles& p, int i) const {
  const auto x = D::position(p);
  int index = 0;
  for (int k = D::dim - 1; k >= 0; --k)
    index = index * n_[k] + std::clamp(static_cast<int>(std::floor((*x[k])[i] / h_[k])), 0, n_[k] - 1);
  return index;
}

template <class D>
void BasicCellList<D>::pairs(const typename D::Particles& p, const typename D::Box& box, PairList& out) const {
  out.clear();
  // The neighbour cell of c along axis k at offset o, or −1 past a wall.
  const auto neighbour = [&](int c, int k, int o) {
    if (k >= D::dim) return o == 0 ? c : -1;
    int m = c + o;
    if (D::periodic(box, k)) return (m + n_[k]) % n_[k];
    return m < 0 || m >= n_[k] ? -1 : m;
  };
  const int reach_z = D::dim == 3 ? 1 : 0;
  for (int cz = 0; cz < n_[2]; ++cz)
    for (int cy = 0; cy < n_[1]; ++cy)
      for (int cx = 0; cx < n_[0]; ++cx)
        for (int i = head_[(cz * n_[1] + cy) * n_[0] + cx]; i >= 0; i = next_[i])
          // All neighbours, keeping j > i: simpler than a half stencil and correct when a
          // periodic axis has fewer than three cells (duplicates are removed below).
          for (int oz = -reach_z; oz <= reach_z; ++oz) {
            const int kz = neighbour(cz, 2, oz);
            if (kz < 0) continue;
            for (int oy = -1; oy <= 1; ++oy) {
              const int ky = neighbour(cy, 1, oy);
              if (ky < 0) continue;
              for (int ox = -1; ox <= 1; ++ox) {
                const int kx = neighbour(cx, 0, ox);
                if (kx < 0) continue;
                for (int j = head_[(kz * n_[1] + ky) * n_[0] + kx]; j >= 0; j = next_[j])
                  if (j > i && !both_prescribed(p, i, j) && overlapping<D>(p, box, i, j, margin_))
                    out.emplace_back(i, j);
              }
            }
          }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

template <class D>
bool BasicVerletPairs<D>::stale(const typename D::Particles& p, double margin) const {
  if (builds_ == 0 || margin != margin0_ || p.prescribed != prescribed0_) return true;
  const auto x = D::position(p);
  const double limit = 0.45 * skin_, limit2 = limit * limit;
  for (int i = 0; i < p.size(); ++i) {
    double d2 = 0.0;
    for (int k = 0; k < D::dim; ++k) {
      const double d = (*x[k])[i] - x0_[k][i];
      d2 += d * d;
    }
    if (!(d2 < limit2)) return true;
  }
  return false;
}

template <class D>
void BasicVerletPairs<D>::pairs(const typename D::Particles& p, const typename D::Box& box, double margin,
                                PairList& out) {
  if (stale(p, margin)) {
    double r_max = 0.0;
    for (double r : p.radius) r_max = std::max(r_max, r);
    skin_ = skin_over_radius_ * r_max;
    cells_.build(p, box, margin + skin_);
    cells_.pairs(p, box, near_);
    const auto x = D::position(p);
    for (int k = 0; k < D::dim; ++k) x0_[k] = *x[k];
    prescribed0_ = p.prescribed;
    margin0_ = margin;
    ++builds_;
  }
  out.clear();
  for (const auto& [i, j] : near_)
    if (overlapping<D>(p, box, i, j, margin)) out.emplace_back(i, j);
}

template class BasicCellList<Disks>;
template class BasicCellList<Spheres>;
template class BasicVerletPairs<Disks>;
template class BasicVerletPairs<Spheres>;

}  // namespace ibdem::dem
