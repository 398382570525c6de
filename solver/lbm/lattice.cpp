#include "solver/lbm/lattice.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <utility>

namespace ibdem::lbm {

using d2q9::ex;
using d2q9::ey;
using d2q9::opposite;
using d2q9::Q;
using d2q9::w;

BoundarySpec BoundarySpec::from_grid(const Grid& g) {
  BoundarySpec s;
  const BoundaryKind kx = g.periodic_x ? BoundaryKind::periodic : BoundaryKind::wall;
  const BoundaryKind ky = g.periodic_y ? BoundaryKind::periodic : BoundaryKind::wall;
  s.left = s.right = kx;
  s.bottom = s.top = ky;
  return s;
}

BoundaryKind BoundarySpec::of(Side s) const {
  switch (s) {
    case Side::left: return left;
    case Side::right: return right;
    case Side::bottom: return bottom;
    case Side::top: return top;
  }
  return BoundaryKind::wall;
}

namespace {

const char* side_name(Side s) {
  switch (s) {
    case Side::left: return "left";
    case Side::right: return "right";
    case Side::bottom: return "bottom";
    case Side::top: return "top";
  }
  return "?";
}

// Which side decides a population leaving through a corner (see lattice.hpp).
int corner_rank(BoundaryKind k) {
  switch (k) {
    case BoundaryKind::velocity_inlet: return 0;
    case BoundaryKind::wall: return 1;
    case BoundaryKind::pressure_outlet: return 2;
    case BoundaryKind::periodic: return 3;
  }
  return 3;
}

}  // namespace

void Lattice::FreeDeleter::operator()(double* p) const { std::free(p); }

Lattice::Buffer Lattice::allocate(std::size_t n) {
  // 64-byte alignment: the start of every direction's array on a cache line when cells is a
  // multiple of 8, and never a split line at the base.
  const std::size_t bytes = ((n * sizeof(double) + 63) / 64) * 64;
  void* p = std::aligned_alloc(64, bytes == 0 ? 64 : bytes);
  if (p == nullptr) throw std::bad_alloc();
  return Buffer(static_cast<double*>(p));
}

Lattice::Lattice(const Grid& grid, double tau, const BoundarySpec& sides, const Collision& collision)
    : grid_(grid),
      tau_(tau),
      collision_(collision),
      omega_(1.0 / tau),
      omega_minus_(1.0 / collision.tau_minus(tau)),
      sides_(sides),
      cells_(grid.cells()) {
  if (grid.nx < 1 || grid.ny < 1) throw std::invalid_argument("lattice: grid must be at least 1 x 1");
  if (!(tau > 0.5)) throw std::invalid_argument("lattice: tau must be > 1/2 (Eq. 7)");
  if (collision.relaxation == Relaxation::trt && !(collision.magic > 0.0 && std::isfinite(collision.magic)))
    throw std::invalid_argument("lattice: the TRT magic parameter must be > 0");
  const auto check_axis = [](BoundaryKind a, BoundaryKind b, bool periodic, const char* axis) {
    const bool pa = a == BoundaryKind::periodic;
    const bool pb = b == BoundaryKind::periodic;
    if (pa != periodic || pb != periodic)
      throw std::invalid_argument(std::string("lattice: both ") + axis +
                                  " sides must be periodic exactly when the grid is periodic in " +
                                  axis);
  };
  check_axis(sides.left, sides.right, grid.periodic_x, "x");
  check_axis(sides.bottom, sides.top, grid.periodic_y, "y");

  cur_ = allocate(Q * cells_);
  fx_.assign(cells_, 0.0);
  fy_.assign(cells_, 0.0);
  forced_lo_.assign(grid.ny, grid.nx);
  forced_hi_.assign(grid.ny, -1);
  plan_streams();
  for (int s = 0; s < 4; ++s) {
    const std::size_t n = s < 2 ? grid.ny : grid.nx;
    inlet_ux_[s].assign(n, 0.0);
    inlet_uy_[s].assign(n, 0.0);
  }
  for (int s = 0; s < 4; ++s)
    if (sides_.of(static_cast<Side>(s)) == BoundaryKind::pressure_outlet)
      outlet_inner_[s].resize(s < 2 ? grid.ny : grid.nx);
  initialise_uniform(1.0, 0.0, 0.0);
}

Lattice::Lattice(const Lattice& o)
    : grid_(o.grid_),
      tau_(o.tau_),
      collision_(o.collision_),
      omega_(o.omega_),
      omega_minus_(o.omega_minus_),
      sides_(o.sides_),
      cells_(o.cells_),
      kernel_(o.kernel_),
      cur_(allocate(Q * o.cells_)),
      swapped_(o.swapped_),
      fx_(o.fx_),
      fy_(o.fy_),
      forced_lo_(o.forced_lo_),
      forced_hi_(o.forced_hi_),
      stream_plan_(o.stream_plan_),
      gather_plan_(o.gather_plan_),
      body_x_(o.body_x_),
      body_y_(o.body_y_) {
  std::copy(o.cur_.get(), o.cur_.get() + Q * cells_, cur_.get());
  for (int s = 0; s < 4; ++s) {
    inlet_ux_[s] = o.inlet_ux_[s];
    inlet_uy_[s] = o.inlet_uy_[s];
    outlet_rho_[s] = o.outlet_rho_[s];
    outlet_inner_[s] = o.outlet_inner_[s];
  }
}

Lattice& Lattice::operator=(const Lattice& o) {
  if (this != &o) {
    Lattice copy(o);
    *this = std::move(copy);
  }
  return *this;
}

void Lattice::initialise_equilibrium(const std::function<double(int, int)>& rho,
                                     const std::function<Vec2(int, int)>& u) {
  for (int y = 0; y < grid_.ny; ++y)
    for (int x = 0; x < grid_.nx; ++x) {
      const double r = rho(x, y);
      const Vec2 v = u(x, y);
      const double usq = v.squaredNorm();
      const std::size_t c = grid_.index(x, y);
      for (int q = 0; q < Q; ++q) {
        const double eu = ex[q] * v.x() + ey[q] * v.y();
        cur_[pop_index(q, c)] = w[q] * r * (1.0 + 3.0 * eu + 4.5 * eu * eu - 1.5 * usq);  // Eq. 3
      }
    }
  swapped_ = false;  // every slot written in the natural layout
}

void Lattice::initialise_equilibrium(const std::vector<double>& rho, const std::vector<double>& ux,
                                     const std::vector<double>& uy) {
  if (rho.size() != cells_ || ux.size() != cells_ || uy.size() != cells_)
    throw std::invalid_argument("lattice: initial fields must have grid().cells() entries");
  initialise_equilibrium([&](int x, int y) { return rho[grid_.index(x, y)]; },
                         [&](int x, int y) {
                           const std::size_t c = grid_.index(x, y);
                           return Vec2(ux[c], uy[c]);
                         });
}

void Lattice::initialise_uniform(double rho, double ux, double uy) {
  initialise_equilibrium([rho](int, int) { return rho; }, [ux, uy](int, int) { return Vec2(ux, uy); });
}

void Lattice::set_inlet_velocity(Side side, const std::vector<double>& ux,
                                 const std::vector<double>& uy) {
  const int s = static_cast<int>(side);
  if (sides_.of(side) != BoundaryKind::velocity_inlet)
    throw std::invalid_argument(std::string("lattice: side ") + side_name(side) +
                                " is not a velocity inlet");
  if (ux.size() != inlet_ux_[s].size() || uy.size() != inlet_uy_[s].size())
    throw std::invalid_argument(std::string("lattice: inlet profile on ") + side_name(side) +
                                " needs " + std::to_string(inlet_ux_[s].size()) + " values");
  inlet_ux_[s] = ux;
  inlet_uy_[s] = uy;
}

void Lattice::set_inlet_velocity(Side side, const std::function<Vec2(double)>& u_of_s) {
  const std::size_t n = inlet_ux_[static_cast<int>(side)].size();
  std::vector<double> ux(n), uy(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 u = u_of_s(Grid::node_position(static_cast<int>(i)));
    ux[i] = u.x();
    uy[i] = u.y();
  }
  set_inlet_velocity(side, ux, uy);
}

void Lattice::set_outlet_density(Side side, double rho) {
  if (sides_.of(side) != BoundaryKind::pressure_outlet)
    throw std::invalid_argument(std::string("lattice: side ") + side_name(side) +
                                " is not a pressure outlet");
  if (!(rho > 0.0)) throw std::invalid_argument("lattice: outlet density must be > 0");
  outlet_rho_[static_cast<int>(side)] = rho;
}

void Lattice::clear_force_density() {
  for (int y = 0; y < grid_.ny; ++y) {
    if (forced_lo_[y] > forced_hi_[y]) continue;
    const std::size_t a = grid_.index(forced_lo_[y], y);
    const std::size_t b = grid_.index(forced_hi_[y], y) + 1;
    std::fill(fx_.begin() + a, fx_.begin() + b, 0.0);
    std::fill(fy_.begin() + a, fy_.begin() + b, 0.0);
    forced_lo_[y] = grid_.nx;
    forced_hi_[y] = -1;
  }
}

void Lattice::mark_forced(int x, int y) {
  forced_lo_[y] = std::min(forced_lo_[y], x);
  forced_hi_[y] = std::max(forced_hi_[y], x);
}

void Lattice::add_force_density(int x, int y, double fx, double fy) {
  const std::size_t c = grid_.index(x, y);
  fx_[c] += fx;
  fy_[c] += fy;
  mark_forced(x, y);
}

void Lattice::add_force_density_run(int y, int x0, int count, const double* fx, const double* fy) {
  double* field_x = fx_.data() + grid_.index(x0, y);
  double* field_y = fy_.data() + grid_.index(x0, y);
#pragma omp simd
  for (int i = 0; i < count; ++i) {
    field_x[i] += fx[i];
    field_y[i] += fy[i];
  }
  int first = 0, last = count - 1;
  while (first < count && fx[first] == 0.0 && fy[first] == 0.0) ++first;
  while (last > first && fx[last] == 0.0 && fy[last] == 0.0) --last;
  if (first < count) mark_forced(x0 + first, y), mark_forced(x0 + last, y);
}

void Lattice::set_body_force_density(double fx, double fy) {
  body_x_ = fx;
  body_y_ = fy;
}

const char* kernel_name(StepKernel k) {
  switch (k) {
    case StepKernel::fused:
      return "fused";
    case StepKernel::reference:
      return "reference";
    case StepKernel::in_place:
      return "in_place";
  }
  return "unknown";
}

void Lattice::set_kernel(StepKernel k) {
  if (k != StepKernel::in_place && swapped_) normalise();
  kernel_ = k;
}

void Lattice::step() {
  switch (kernel_) {
    case StepKernel::fused:
      step_fused();
      return;
    case StepKernel::reference:
      step_reference();
      return;
    case StepKernel::in_place:
      step_in_place();
      return;
  }
}

double* Lattice::second_buffer() {
  if (swapped_) normalise();
  if (!next_) {
    next_ = allocate(Q * cells_);
    std::fill(next_.get(), next_.get() + Q * cells_, 0.0);
  }
  return next_.get();
}

std::size_t Lattice::edge_slot(int q, int x, int y) const {
  // The node f_q comes from is x - e_q = x + e_q'; a link entering through a side has none.
  if (const auto from = neighbour(opposite[q], x, y)) return pop_index(opposite[q], *from);
  return pop_index(q, grid_.index(x, y));
}

void Lattice::normalise() {
  // In the swapped layout f_q(x) sits in slot q' of z = x - e_q and f_q'(z) in slot q of x, so
  // each such pair of slots trades places; a link entering through a side is in its own slot.
  // One direction of each opposite pair visits every pair once.
  for (int y = 0; y < grid_.ny; ++y)
    for (int x = 0; x < grid_.nx; ++x)
      for (int q : {1, 2, 5, 6})
        if (const auto from = neighbour(opposite[q], x, y))
          std::swap(cur_[pop_index(q, grid_.index(x, y))], cur_[pop_index(opposite[q], *from)]);
  swapped_ = false;
}

std::pair<int, int> Lattice::row_sources(int y, const double* src[Q]) const {
  const std::size_t row = grid_.index(0, y);
  if (!swapped_) {
    for (int q = 0; q < Q; ++q) src[q] = cur_.get() + pop_index(q, row);
    return {0, grid_.nx - 1};
  }
  if (y < 1 || y > grid_.ny - 2) return {1, 0};
  // f_q(x) is in slot q' of x - e_q: the row y - e_qy, shifted by -e_qx (x >= 1 keeps it inside).
  for (int q = 0; q < Q; ++q)
    src[q] = cur_.get() + pop_index(opposite[q], row - static_cast<std::ptrdiff_t>(ey[q]) * grid_.nx) - ex[q];
  return {1, grid_.nx - 2};
}

void Lattice::gather(int x, int y, double f[Q]) const {
  for (int q = 0; q < Q; ++q) f[q] = cur_[slot(q, x, y)];
}

Lattice::Moments Lattice::moments_of(int x, int y) const {
  double f[Q];
  gather(x, y, f);
  return moments_from(f, grid_.index(x, y));
}

Lattice::Moments Lattice::moments_at(const double* f, std::size_t cell) const {
  double n[Q];
  for (int q = 0; q < Q; ++q) n[q] = f[pop_index(q, cell)];
  return moments_from(n, cell);
}

Lattice::Moments Lattice::moments_from(const double f[Q], std::size_t cell) const {
  double rho = 0.0, jx = 0.0, jy = 0.0;
  for (int q = 0; q < Q; ++q) {
    rho += f[q];
    jx += ex[q] * f[q];
    jy += ey[q] * f[q];
  }
  // Eq. 6: rho u = sum e_i f_i + (dt/2) f
  return {rho, (jx + 0.5 * total_fx(cell)) / rho, (jy + 0.5 * total_fy(cell)) / rho};
}

void Lattice::collide_node(const double* fin, double fx, double fy, double* fout,
                           Moments& m) const {
  double rho = 0.0, jx = 0.0, jy = 0.0;
  for (int q = 0; q < Q; ++q) {
    rho += fin[q];
    jx += ex[q] * fin[q];
    jy += ey[q] * fin[q];
  }
  const double ux = (jx + 0.5 * fx) / rho;  // stage 1, Eq. 8
  const double uy = (jy + 0.5 * fy) / rho;
  const double usq = ux * ux + uy * uy;
  m = {rho, ux, uy};
  if (collision_.relaxation == Relaxation::bgk) {
    const double guo = 1.0 - 0.5 * omega_;
    for (int q = 0; q < Q; ++q) {
      const double eu = ex[q] * ux + ey[q] * uy;
      const double feq = w[q] * rho * (1.0 + 3.0 * eu + 4.5 * eu * eu - 1.5 * usq);  // Eq. 3
      const double ef = ex[q] * fx + ey[q] * fy;
      const double force =
          guo * w[q] * (3.0 * ((ex[q] - ux) * fx + (ey[q] - uy) * fy) + 9.0 * eu * ef);  // Eq. 4
      fout[q] = fin[q] - omega_ * (fin[q] - feq) + force;  // stages 2-3, Eqs. 9-10
    }
    return;
  }
  // TRT (lattice.hpp, Collision): each direction with its opposite, symmetric and antisymmetric
  // parts of f, f^eq and the unscaled Guo source S_i relaxed and weighted at their own rates.
  double feq[Q], src[Q];
  for (int q = 0; q < Q; ++q) {
    const double eu = ex[q] * ux + ey[q] * uy;
    const double ef = ex[q] * fx + ey[q] * fy;
    feq[q] = w[q] * rho * (1.0 + 3.0 * eu + 4.5 * eu * eu - 1.5 * usq);  // Eq. 3
    src[q] = w[q] * (3.0 * ((ex[q] - ux) * fx + (ey[q] - uy) * fy) + 9.0 * eu * ef);  // Eq. 4 / (1 - omega/2)
  }
  const double guo_plus = 1.0 - 0.5 * omega_, guo_minus = 1.0 - 0.5 * omega_minus_;
  for (int q = 0; q < Q; ++q) {
    const int o = opposite[q];
    const double f_plus = 0.5 * (fin[q] + fin[o]), f_minus = 0.5 * (fin[q] - fin[o]);
    const double eq_plus = 0.5 * (feq[q] + feq[o]), eq_minus = 0.5 * (feq[q] - feq[o]);
    const double s_plus = 0.5 * (src[q] + src[o]), s_minus = 0.5 * (src[q] - src[o]);
    fout[q] = fin[q] - omega_ * (f_plus - eq_plus) - omega_minus_ * (f_minus - eq_minus) +
              guo_plus * s_plus + guo_minus * s_minus;
  }
}

std::optional<std::size_t> Lattice::neighbour(int q, int x, int y) const {
  int tx = x + ex[q], ty = y + ey[q];
  if (grid_.periodic_x) tx = grid_.wrap_x(tx);
  if (grid_.periodic_y) ty = grid_.wrap_y(ty);
  if (tx < 0 || tx >= grid_.nx || ty < 0 || ty >= grid_.ny) return std::nullopt;
  return grid_.index(tx, ty);
}

std::optional<Side> Lattice::leaving_side(int q, int x, int y) const {
  const int tx = x + ex[q];
  const int ty = y + ey[q];
  const bool out_x = !grid_.periodic_x && (tx < 0 || tx >= grid_.nx);
  const bool out_y = !grid_.periodic_y && (ty < 0 || ty >= grid_.ny);
  if (!out_x && !out_y) return std::nullopt;
  const Side sx = tx < 0 ? Side::left : Side::right;
  const Side sy = ty < 0 ? Side::bottom : Side::top;
  if (out_x && out_y && corner_rank(sides_.of(sy)) < corner_rank(sides_.of(sx))) return sy;
  return out_x ? sx : sy;
}

void Lattice::reflect(const double* in, double* out, int q, double post, int x, int y,
                      const Moments& m) const {
  const Side side = *leaving_side(q, x, y);
  const std::size_t c = grid_.index(x, y);
  double& target = out[pop_index(opposite[q], c)];
  const int s = static_cast<int>(side);
  switch (sides_.of(side)) {
    case BoundaryKind::wall:
      target = post;
      return;
    case BoundaryKind::velocity_inlet: {
      const int along = s < 2 ? y : x;
      const double eu = ex[q] * inlet_ux_[s][along] + ey[q] * inlet_uy_[s][along];
      // Moving-wall bounce-back: -2 w_i rho (e_i . u_w) / c_s^2
      target = post - 6.0 * w[q] * m.rho * eu;
      return;
    }
    case BoundaryKind::pressure_outlet: {
      double uwx = m.ux, uwy = m.uy;
      const int ix = side == Side::left ? x + 1 : (side == Side::right ? x - 1 : x);
      const int iy = side == Side::bottom ? y + 1 : (side == Side::top ? y - 1 : y);
      if (ix >= 0 && ix < grid_.nx && iy >= 0 && iy < grid_.ny) {
        // Linear extrapolation half a spacing beyond the boundary node, onto the edge.
        const Moments inner = in ? moments_at(in, grid_.index(ix, iy)) : outlet_inner_[s][s < 2 ? y : x];
        uwx = 1.5 * m.ux - 0.5 * inner.ux;
        uwy = 1.5 * m.uy - 0.5 * inner.uy;
      }
      const double eu = ex[q] * uwx + ey[q] * uwy;
      const double usq = uwx * uwx + uwy * uwy;
      // Anti-bounce-back: twice the even part of f^eq(rho_w, u_w) (Eq. 3) minus the leaving value.
      target = -post + 2.0 * w[q] * outlet_rho_[s] * (1.0 + 4.5 * eu * eu - 1.5 * usq);
      return;
    }
    case BoundaryKind::periodic:
      return;
  }
}

void Lattice::collide_stream_node(const double* in, double* out, int x, int y) const {
  const std::size_t c = grid_.index(x, y);
  double fin[Q], post[Q];
  for (int q = 0; q < Q; ++q) fin[q] = in[pop_index(q, c)];
  Moments m;
  collide_node(fin, total_fx(c), total_fy(c), post, m);
  for (int q = 0; q < Q; ++q) {
    if (const auto to = neighbour(q, x, y))
      out[pop_index(q, *to)] = post[q];  // stage 4, Eq. 11
    else
      reflect(in, out, q, post[q], x, y, m);
  }
}

void Lattice::in_place_node(double* a, int x, int y) const {
  const std::size_t c = grid_.index(x, y);
  double fin[Q], post[Q];
  for (int q = 0; q < Q; ++q) fin[q] = a[slot(q, x, y)];
  Moments m;
  collide_node(fin, total_fx(c), total_fy(c), post, m);
  for (int q = 0; q < Q; ++q) {
    if (const auto to = neighbour(q, x, y))
      a[swapped_ ? pop_index(q, *to) : pop_index(opposite[q], c)] = post[q];  // stage 4, Eq. 11
    else
      reflect(nullptr, a, q, post[q], x, y, m);  // slot q' of this node in both layouts
  }
}

void Lattice::prepare_outlets() {
  for (int s = 0; s < 4; ++s)
    for (std::size_t i = 0; i < outlet_inner_[s].size(); ++i) {
      const int along = static_cast<int>(i);
      const int x = s == 0 ? 0 : (s == 1 ? grid_.nx - 1 : along);
      const int y = s < 2 ? along : (s == 2 ? 0 : grid_.ny - 1);
      const int ix = x + (s == 0) - (s == 1), iy = y + (s == 2) - (s == 3);
      if (ix >= 0 && ix < grid_.nx && iy >= 0 && iy < grid_.ny) outlet_inner_[s][i] = moments_of(ix, iy);
    }
}

void Lattice::step_reference() {
  double* out = second_buffer();
  const double* in = cur_.get();
  std::vector<double> post(Q * cells_);
  std::vector<Moments> mom(cells_);

  for (std::size_t c = 0; c < cells_; ++c) {
    double fin[Q], fout[Q];
    for (int q = 0; q < Q; ++q) fin[q] = in[pop_index(q, c)];
    collide_node(fin, total_fx(c), total_fy(c), fout, mom[c]);
    for (int q = 0; q < Q; ++q) post[pop_index(q, c)] = fout[q];
  }

  for (int y = 0; y < grid_.ny; ++y)
    for (int x = 0; x < grid_.nx; ++x)
      for (int q = 0; q < Q; ++q)
        if (const auto to = neighbour(q, x, y)) out[pop_index(q, *to)] = post[pop_index(q, grid_.index(x, y))];

  for (int y = 0; y < grid_.ny; ++y)
    for (int x = 0; x < grid_.nx; ++x) {
      const bool edge = x == 0 || y == 0 || x == grid_.nx - 1 || y == grid_.ny - 1;
      if (!edge) continue;
      const std::size_t c = grid_.index(x, y);
      for (int q = 0; q < Q; ++q) {
        const int tx = x + ex[q], ty = y + ey[q];
        const bool leaves = (!grid_.periodic_x && (tx < 0 || tx >= grid_.nx)) ||
                            (!grid_.periodic_y && (ty < 0 || ty >= grid_.ny));
        if (leaves) reflect(in, out, q, post[pop_index(q, c)], x, y, mom[c]);
      }
    }

  std::swap(cur_, next_);
}

double Lattice::density(int x, int y) const { return moments_of(x, y).rho; }

Vec2 Lattice::velocity(int x, int y) const {
  const Moments m = moments_of(x, y);
  return Vec2(m.ux, m.uy);
}

Vec2 Lattice::unforced_velocity(int x, int y) const {
  double rho = 0.0, jx = 0.0, jy = 0.0;
  for (int q = 0; q < Q; ++q) {
    const double v = population(q, x, y);
    rho += v;
    jx += ex[q] * v;
    jy += ey[q] * v;
  }
  return Vec2(jx / rho, jy / rho);
}

void Lattice::density_field(std::vector<double>& rho) const {
  rho.resize(cells_);
  for (int y = 0; y < grid_.ny; ++y)
    for (int x = 0; x < grid_.nx; ++x) rho[grid_.index(x, y)] = moments_of(x, y).rho;
}

void Lattice::velocity_field(std::vector<double>& ux, std::vector<double>& uy) const {
  ux.resize(cells_);
  uy.resize(cells_);
  for (int y = 0; y < grid_.ny; ++y)
    for (int x = 0; x < grid_.nx; ++x) {
      const Moments m = moments_of(x, y);
      ux[grid_.index(x, y)] = m.ux;
      uy[grid_.index(x, y)] = m.uy;
    }
}

double Lattice::total_mass() const {
  // Every slot holds one population in either layout, so the sum is the same.
  double s = 0.0;
  for (std::size_t i = 0; i < Q * cells_; ++i) s += cur_[i];
  return s;
}

Vec2 Lattice::total_momentum() const {
  Vec2 p = total_unforced_momentum();
  double fx = 0.0, fy = 0.0;
  for (std::size_t c = 0; c < cells_; ++c) {
    fx += total_fx(c);
    fy += total_fy(c);
  }
  return p + 0.5 * Vec2(fx, fy);
}

Vec2 Lattice::total_unforced_momentum() const {
  double jx = 0.0, jy = 0.0;
  for (int q = 0; q < Q; ++q) {
    if (ex[q] == 0 && ey[q] == 0) continue;
    double s = 0.0;
    if (!swapped_)
      for (std::size_t c = 0; c < cells_; ++c) s += cur_[pop_index(q, c)];
    else
      for (int y = 0; y < grid_.ny; ++y)
        for (int x = 0; x < grid_.nx; ++x) s += population(q, x, y);
    jx += ex[q] * s;
    jy += ey[q] * s;
  }
  return Vec2(jx, jy);
}

Vec2 Lattice::wall_momentum_transfer() const {
  double jx = 0.0, jy = 0.0;
  auto node = [&](int x, int y) {
    for (int q = 1; q < Q; ++q) {
      const std::optional<Side> side = leaving_side(q, x, y);
      if (!side || sides_.of(*side) != BoundaryKind::wall) continue;
      const double back = population(opposite[q], x, y);
      jx += 2.0 * ex[q] * back;
      jy += 2.0 * ey[q] * back;
    }
  };
  // The perimeter, each node once: the bottom and top rows, then the two columns between them.
  for (int y : {0, grid_.ny - 1}) {
    for (int x = 0; x < grid_.nx; ++x) node(x, y);
    if (grid_.ny == 1) break;
  }
  for (int y = 1; y < grid_.ny - 1; ++y) {
    node(0, y);
    if (grid_.nx > 1) node(grid_.nx - 1, y);
  }
  return Vec2(jx, jy);
}

std::optional<HealthIssue> Lattice::check_health(double rho_min, double rho_max) const {
  for (int y = 0; y < grid_.ny; ++y)
    for (int x = 0; x < grid_.nx; ++x) {
      double rho = 0.0;
      for (int q = 0; q < Q; ++q) rho += population(q, x, y);
      // A NaN population makes the sum NaN, so one comparison catches both failures.
      if (std::isnan(rho)) return HealthIssue{x, y, rho, "NaN"};
      if (!(rho >= rho_min && rho <= rho_max))
        return HealthIssue{x, y, rho, "density out of range"};
    }
  return std::nullopt;
}

namespace {

constexpr const char* lattice_section = "lbm.Lattice";
// Version 2: the collision operator (relaxation, magic parameter) after tau.  Version 3: the
// layout of the populations (swapped or not, kernel in_place) after the kernel.
constexpr int lattice_section_version = 3;

// The step kernel of a checkpoint and the layout of its populations.
std::pair<StepKernel, bool> read_kernel(Reader& in) {
  const int kernel = in.get_int();
  if (kernel != static_cast<int>(StepKernel::fused) && kernel != static_cast<int>(StepKernel::reference) &&
      kernel != static_cast<int>(StepKernel::in_place))
    in.fail("unknown step kernel " + std::to_string(kernel));
  const bool swapped = in.get_bool();
  if (swapped && kernel != static_cast<int>(StepKernel::in_place))
    in.fail("populations in the swapped layout with a two-lattice step kernel");
  return {static_cast<StepKernel>(kernel), swapped};
}

}  // namespace

void Lattice::save(Archive& out) const {
  out.section(lattice_section, lattice_section_version);
  out.put(grid_.nx);
  out.put(grid_.ny);
  out.put(grid_.periodic_x);
  out.put(grid_.periodic_y);
  out.put(tau_);
  out.put(static_cast<int>(collision_.relaxation));
  out.put(collision_.magic);
  for (Side s : {Side::left, Side::right, Side::bottom, Side::top}) out.put(static_cast<int>(sides_.of(s)));
  out.put(static_cast<int>(kernel_));
  out.put(swapped_);
  out.put(cur_.get(), Q * cells_);
  // The field is zero outside the forced ranges (add_force_density marks what it writes,
  // clear_force_density zeroes what was marked), so the ranges and their values are the field.
  std::vector<double> fx, fy;
  for (int y = 0; y < grid_.ny; ++y)
    for (int x = forced_lo_[y]; x <= forced_hi_[y]; ++x) {
      fx.push_back(fx_[grid_.index(x, y)]);
      fy.push_back(fy_[grid_.index(x, y)]);
    }
  out.put(forced_lo_);
  out.put(forced_hi_);
  out.put(fx);
  out.put(fy);
  out.put(body_x_);
  out.put(body_y_);
  for (int s = 0; s < 4; ++s) {
    out.put(inlet_ux_[s]);
    out.put(inlet_uy_[s]);
    out.put(outlet_rho_[s]);
  }
}

void Lattice::load(Reader& in) {
  in.section(lattice_section, lattice_section_version);
  const auto check = [&in](bool same, const std::string& what, const std::string& saved,
                           const std::string& here) {
    if (!same) in.fail("lattice " + what + " " + saved + " in the checkpoint, " + here + " here");
  };
  const int nx = in.get_int(), ny = in.get_int();
  check(nx == grid_.nx && ny == grid_.ny, "grid", std::to_string(nx) + " x " + std::to_string(ny),
        std::to_string(grid_.nx) + " x " + std::to_string(grid_.ny));
  const bool px = in.get_bool(), py = in.get_bool();
  check(px == grid_.periodic_x && py == grid_.periodic_y, "periodicity (x, y)",
        std::to_string(px) + ", " + std::to_string(py),
        std::to_string(grid_.periodic_x) + ", " + std::to_string(grid_.periodic_y));
  const double tau = in.get_double();
  // Bitwise: any other tau gives another trajectory.
  check(tau == tau_, "tau", exact_digits(tau), exact_digits(tau_));
  const int relaxation = in.get_int();
  const double magic = in.get_double();
  const auto relaxation_name = [](int r) {
    return r == static_cast<int>(Relaxation::bgk) ? std::string("bgk")
           : r == static_cast<int>(Relaxation::trt) ? std::string("trt")
                                                     : "unknown (" + std::to_string(r) + ")";
  };
  check(relaxation == static_cast<int>(collision_.relaxation), "relaxation", relaxation_name(relaxation),
        relaxation_name(static_cast<int>(collision_.relaxation)));
  check(collision_.relaxation == Relaxation::bgk || magic == collision_.magic, "TRT magic parameter", exact_digits(magic), exact_digits(collision_.magic));
  for (Side s : {Side::left, Side::right, Side::bottom, Side::top}) {
    const int k = in.get_int();
    check(k == static_cast<int>(sides_.of(s)), std::string("boundary kind on the ") + side_name(s) +
          " side", std::to_string(k), std::to_string(static_cast<int>(sides_.of(s))));
  }
  const auto [kernel, swapped] = read_kernel(in);

  // Everything is read before anything changes, so that a failed load leaves the lattice as it was.
  std::vector<double> f = in.get_doubles(Q * cells_);
  const std::vector<int> lo = in.get_ints(grid_.ny), hi = in.get_ints(grid_.ny);
  std::size_t forced = 0;
  for (int y = 0; y < grid_.ny; ++y) {
    if (lo[y] > hi[y]) continue;
    if (lo[y] < 0 || hi[y] >= grid_.nx) in.fail("forced range of row " + std::to_string(y) + " outside the grid");
    forced += static_cast<std::size_t>(hi[y] - lo[y] + 1);
  }
  const std::vector<double> fx = in.get_doubles(forced), fy = in.get_doubles(forced);
  const double bx = in.get_double(), by = in.get_double();
  std::vector<double> iux[4], iuy[4];
  double orho[4];
  for (int s = 0; s < 4; ++s) {
    iux[s] = in.get_doubles(inlet_ux_[s].size());
    iuy[s] = in.get_doubles(inlet_uy_[s].size());
    orho[s] = in.get_double();
  }

  kernel_ = kernel;
  swapped_ = swapped;
  std::copy(f.begin(), f.end(), cur_.get());
  std::fill(fx_.begin(), fx_.end(), 0.0);
  std::fill(fy_.begin(), fy_.end(), 0.0);
  forced_lo_.assign(grid_.ny, grid_.nx);
  forced_hi_.assign(grid_.ny, -1);
  std::size_t k = 0;
  for (int y = 0; y < grid_.ny; ++y) {
    if (lo[y] > hi[y]) continue;
    forced_lo_[y] = lo[y];
    forced_hi_[y] = hi[y];
    for (int x = lo[y]; x <= hi[y]; ++x, ++k) {
      fx_[grid_.index(x, y)] = fx[k];
      fy_[grid_.index(x, y)] = fy[k];
    }
  }
  body_x_ = bx;
  body_y_ = by;
  for (int s = 0; s < 4; ++s) {
    inlet_ux_[s] = std::move(iux[s]);
    inlet_uy_[s] = std::move(iuy[s]);
    outlet_rho_[s] = orho[s];
  }
}

}  // namespace ibdem::lbm
