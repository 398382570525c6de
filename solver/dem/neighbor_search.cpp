#include "solver/dem/neighbor_search.hpp"

#include <algorithm>
#include <cmath>

namespace ibdem::dem {

namespace {

bool overlapping(const Particles& p, const Box& box, int i, int j) {
  const Vec2 d = box.separation(p.x[i], p.y[i], p.x[j], p.y[j]);
  const double reach = p.radius[i] + p.radius[j];
  return d.squaredNorm() < reach * reach;
}

bool both_prescribed(const Particles& p, int i, int j) { return p.prescribed[i] && p.prescribed[j]; }

}  // namespace

void brute_force_pairs(const Particles& p, const Box& box, PairList& out) {
  out.clear();
  const int n = p.size();
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (!both_prescribed(p, i, j) && overlapping(p, box, i, j)) out.emplace_back(i, j);
}

void CellList::build(const Particles& p, const Box& box) {
  double r_max = 0.0;
  for (double r : p.radius) r_max = std::max(r_max, r);
  const double reach = std::max(2.0 * r_max, 1e-300);
  nx_ = std::max(1, static_cast<int>(std::floor(box.width / reach)));
  ny_ = std::max(1, static_cast<int>(std::floor(box.height / reach)));
  // A sparse box (few disks in a large domain) would otherwise clear and scan far more cells
  // than there are particles at every step.  Larger cells are still correct (every
  // overlapping pair stays within neighbouring cells), so coarsen to about 4 cells per disk.
  const long long max_cells = 4LL * p.size() + 64;
  while (static_cast<long long>(nx_) * ny_ > max_cells) {
    if (nx_ >= ny_) nx_ = std::max(1, nx_ / 2);
    else ny_ = std::max(1, ny_ / 2);
  }
  hx_ = box.width / nx_;
  hy_ = box.height / ny_;
  head_.assign(static_cast<std::size_t>(nx_) * ny_, -1);
  next_.assign(p.size(), -1);
  for (int i = p.size() - 1; i >= 0; --i) {
    const int c = cell_index(p.x[i], p.y[i]);
    next_[i] = head_[c];
    head_[c] = i;
  }
}

int CellList::cell_index(double x, double y) const {
  const int cx = std::clamp(static_cast<int>(std::floor(x / hx_)), 0, nx_ - 1);
  const int cy = std::clamp(static_cast<int>(std::floor(y / hy_)), 0, ny_ - 1);
  return cy * nx_ + cx;
}

void CellList::pairs(const Particles& p, const Box& box, PairList& out) const {
  out.clear();
  for (int cy = 0; cy < ny_; ++cy) {
    for (int cx = 0; cx < nx_; ++cx) {
      for (int i = head_[cy * nx_ + cx]; i >= 0; i = next_[i]) {
        // All nine neighbours, keeping j > i: simpler than a half stencil and correct when a
        // periodic axis has fewer than three cells (duplicates are removed below).
        for (int oy = -1; oy <= 1; ++oy) {
          int ky = cy + oy;
          if (box.periodic_y) ky = (ky + ny_) % ny_;
          else if (ky < 0 || ky >= ny_) continue;
          for (int ox = -1; ox <= 1; ++ox) {
            int kx = cx + ox;
            if (box.periodic_x) kx = (kx + nx_) % nx_;
            else if (kx < 0 || kx >= nx_) continue;
            for (int j = head_[ky * nx_ + kx]; j >= 0; j = next_[j])
              if (j > i && !both_prescribed(p, i, j) && overlapping(p, box, i, j))
                out.emplace_back(i, j);
          }
        }
      }
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

}  // namespace ibdem::dem
