#pragma once
// Points binned on a uniform grid of cells over the rectangle [0, width) x [0, height), for
// neighbour queries in O(1) each: the cells are at least `reach` wide, so every point within
// `reach` of a query position (minimum image along periodic axes) lies in the query's cell or in
// one of the eight around it.  Positions beyond a non-periodic edge go to the edge cell (clamping
// keeps neighbouring positions in neighbouring cells); non-finite positions are not binned and
// queries at them find nothing.  A cell lists its points in increasing index order.

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

namespace ibdem {

class PointBins {
 public:
  void build(std::span<const double> x, std::span<const double> y, double width, double height,
             bool periodic_x, bool periodic_y, double reach) {
    width_ = width, height_ = height, periodic_x_ = periodic_x, periodic_y_ = periodic_y;
    // The margin keeps the rounding of v / h from splitting a pair just closer than reach.
    const double h = std::max(reach, 1e-300) * (1.0 + 1e-9);
    nx_ = static_cast<int>(std::clamp(std::floor(width / h), 1.0, 65536.0));
    ny_ = static_cast<int>(std::clamp(std::floor(height / h), 1.0, 65536.0));
    // Coarser cells stay correct; about four cells per point bounds the cost of a sparse box.
    const long long max_cells = 4LL * static_cast<long long>(x.size()) + 64;
    while (static_cast<long long>(nx_) * ny_ > max_cells) {
      if (nx_ >= ny_) nx_ = std::max(1, nx_ / 2);
      else ny_ = std::max(1, ny_ / 2);
    }
    hx_ = width / nx_, hy_ = height / ny_;
    // Counting sort of the point indices by cell.
    cell_of_.assign(x.size(), -1);
    start_.assign(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
      cell_of_[i] = cell_y(y[i]) * nx_ + cell_x(x[i]);
      ++start_[cell_of_[i] + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    order_.resize(static_cast<std::size_t>(start_.back()));
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < x.size(); ++i)
      if (cell_of_[i] >= 0) order_[fill[cell_of_[i]]++] = static_cast<int>(i);
  }

  // Calls f(i) for every binned point in the 3 x 3 cells around (x, y).  A point is visited
  // twice or more when a periodic axis has fewer than three cells.
  template <class F>
  void for_each_near(double x, double y, F&& f) const {
    if (!std::isfinite(x) || !std::isfinite(y) || nx_ == 0) return;
    const int cx = cell_x(x), cy = cell_y(y);
    for (int oy = -1; oy <= 1; ++oy) {
      int ky = cy + oy;
      if (periodic_y_) ky = (ky + ny_) % ny_;
      else if (ky < 0 || ky >= ny_) continue;
      for (int ox = -1; ox <= 1; ++ox) {
        int kx = cx + ox;
        if (periodic_x_) kx = (kx + nx_) % nx_;
        else if (kx < 0 || kx >= nx_) continue;
        const int c = ky * nx_ + kx;
        for (int k = start_[c]; k < start_[c + 1]; ++k) f(order_[k]);
      }
    }
  }

  int cells_x() const { return nx_; }
  int cells_y() const { return ny_; }

 private:
  static int axis_cell(double v, double length, double h, int cells, bool periodic) {
    if (periodic) v -= length * std::floor(v / length);
    return static_cast<int>(std::clamp(std::floor(v / h), 0.0, cells - 1.0));
  }
  int cell_x(double x) const { return axis_cell(x, width_, hx_, nx_, periodic_x_); }
  int cell_y(double y) const { return axis_cell(y, height_, hy_, ny_, periodic_y_); }

  int nx_ = 0, ny_ = 0;
  double hx_ = 1.0, hy_ = 1.0, width_ = 0.0, height_ = 0.0;
  bool periodic_x_ = false, periodic_y_ = false;
  std::vector<int> cell_of_, start_, order_;
};

}  // namespace ibdem
