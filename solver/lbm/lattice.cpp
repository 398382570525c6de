#include "solver/lbm/lattice.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <utility>

namespace ibdem::lbm {

BoundarySpec BoundarySpec::from_grid(const Grid& g) {
  BoundarySpec s;
  const auto kind = [](bool periodic) { return periodic ? BoundaryKind::periodic : BoundaryKind::wall; };
  s.left = s.right = kind(g.periodic_x);
  s.bottom = s.top = kind(g.periodic_y);
  s.back = s.front = kind(g.periodic_z);
  return s;
}

BoundaryKind BoundarySpec::of(Side s) const {
  switch (s) {
    case Side::left: return left;
    case Side::right: return right;
    case Side::bottom: return bottom;
    case Side::top: return top;
    case Side::back: return back;
    case Side::front: return front;
  }
  return BoundaryKind::wall;
}

const char* side_name(Side s) {
  switch (s) {
    case Side::left: return "left";
    case Side::right: return "right";
    case Side::bottom: return "bottom";
    case Side::top: return "top";
    case Side::back: return "back";
    case Side::front: return "front";
  }
  return "?";
}

namespace {

// Which side decides a population leaving through an edge or a corner (see lattice.hpp).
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

template <class S>
void BasicLattice<S>::FreeDeleter::operator()(double* p) const {
  std::free(p);
}

template <class S>
typename BasicLattice<S>::Buffer BasicLattice<S>::allocate(std::size_t n) {
  // 64-byte alignment: the start of every direction's array on a cache line when cells is a
  // multiple of 8, and never a split line at the base.
  const std::size_t bytes = ((n * sizeof(double) + 63) / 64) * 64;
  void* p = std::aligned_alloc(64, bytes == 0 ? 64 : bytes);
  if (p == nullptr) throw std::bad_alloc();
  return Buffer(static_cast<double*>(p));
}

template <class S>
BasicLattice<S>::BasicLattice(const Grid& grid, double tau, const BoundarySpec& sides, const Collision& collision)
    : grid_(grid),
      tau_(tau),
      collision_(collision),
      omega_(1.0 / tau),
      omega_minus_(1.0 / collision.tau_minus(tau)),
      sides_(sides),
      cells_(grid.cells()) {
  if (grid.nx < 1 || grid.ny < 1 || grid.nz < 1)
    throw std::invalid_argument(D == 2 ? "lattice: grid must be at least 1 x 1"
                                       : "lattice: grid must be at least 1 x 1 x 1");
  if (D == 2 && (grid.nz != 1 || grid.periodic_z))
    throw std::invalid_argument("lattice: a plane (D2Q9) lattice needs nz = 1 and no periodic z");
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
  if constexpr (D == 3) check_axis(sides.back, sides.front, grid.periodic_z, "z");

  cur_ = allocate(Q * cells_);
  for (auto& f : force_) f.assign(cells_, 0.0);
  forced_lo_.assign(grid.rows(), grid.nx);
  forced_hi_.assign(grid.rows(), -1);
  plan_streams();
  for (int s = 0; s < nsides(); ++s) {
    for (auto& u : inlet_u_[s]) u.assign(face_size(s), 0.0);
    outlet_rho_[s] = 1.0;
    if (sides_.of(static_cast<Side>(s)) == BoundaryKind::pressure_outlet) outlet_inner_[s].resize(face_size(s));
  }
  initialise_uniform(1.0, Vec::Zero());
}

template <class S>
BasicLattice<S>::BasicLattice(const BasicLattice& o)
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
      force_(o.force_),
      forced_lo_(o.forced_lo_),
      forced_hi_(o.forced_hi_),
      stream_plan_(o.stream_plan_),
      gather_plan_(o.gather_plan_),
      body_(o.body_) {
  std::copy(o.cur_.get(), o.cur_.get() + Q * cells_, cur_.get());
  for (int s = 0; s < 2 * D; ++s) {
    inlet_u_[s] = o.inlet_u_[s];
    outlet_rho_[s] = o.outlet_rho_[s];
    outlet_inner_[s] = o.outlet_inner_[s];
  }
}

template <class S>
BasicLattice<S>& BasicLattice<S>::operator=(const BasicLattice& o) {
  if (this != &o) {
    BasicLattice copy(o);
    *this = std::move(copy);
  }
  return *this;
}

template <class S>
std::size_t BasicLattice<S>::face_size(int side) const {
  const std::size_t n[3] = {static_cast<std::size_t>(grid_.nx), static_cast<std::size_t>(grid_.ny),
                            static_cast<std::size_t>(grid_.nz)};
  const int axis = side / 2;
  if constexpr (D == 2) return n[1 - axis];
  else return n[axis == 0 ? 1 : 0] * n[axis == 2 ? 1 : 2];
}

template <class S>
std::size_t BasicLattice<S>::face_index(int side, int x, int y, int z) const {
  const int axis = side / 2;
  if constexpr (D == 2) return static_cast<std::size_t>(axis == 0 ? y : x);
  else {
    if (axis == 0) return static_cast<std::size_t>(y) + static_cast<std::size_t>(grid_.ny) * z;
    if (axis == 1) return static_cast<std::size_t>(x) + static_cast<std::size_t>(grid_.nx) * z;
    return static_cast<std::size_t>(x) + static_cast<std::size_t>(grid_.nx) * y;
  }
}

template <class S>
void BasicLattice<S>::initialise_equilibrium(const std::function<double(int, int, int)>& rho,
                                             const std::function<Vec(int, int, int)>& u) {
  for (int z = 0; z < grid_.nz; ++z)
    for (int y = 0; y < grid_.ny; ++y)
      for (int x = 0; x < grid_.nx; ++x) {
        const double r = rho(x, y, z);
        const Vec v = u(x, y, z);
        const double usq = v.squaredNorm();
        const std::size_t c = grid_.index(x, y, z);
        for (int q = 0; q < Q; ++q) {
          const double eu = dot_e(q, v.data());
          cur_[pop_index(q, c)] = w[q] * r * (1.0 + 3.0 * eu + 4.5 * eu * eu - 1.5 * usq);  // Eq. 3
        }
      }
  swapped_ = false;  // every slot written in the natural layout
}

template <class S>
void BasicLattice<S>::initialise_equilibrium(const std::function<double(int, int)>& rho,
                                             const std::function<Vec2(int, int)>& u)
  requires(D == 2)
{
  initialise_equilibrium([&](int x, int y, int) { return rho(x, y); }, [&](int x, int y, int) { return u(x, y); });
}

template <class S>
void BasicLattice<S>::initialise_equilibrium(const std::vector<double>& rho, const std::vector<double>& ux,
                                             const std::vector<double>& uy)
  requires(D == 2)
{
  if (rho.size() != cells_ || ux.size() != cells_ || uy.size() != cells_)
    throw std::invalid_argument("lattice: initial fields must have grid().cells() entries");
  initialise_equilibrium([&](int x, int y) { return rho[grid_.index(x, y)]; },
                         [&](int x, int y) {
                           const std::size_t c = grid_.index(x, y);
                           return Vec2(ux[c], uy[c]);
                         });
}

template <class S>
void BasicLattice<S>::initialise_uniform(double rho, const Vec& u) {
  // Eq. 3 once per direction (the expression of initialise_equilibrium, so the same bits), then
  // each direction's array filled with it.
  const double usq = u.squaredNorm();
  for (int q = 0; q < Q; ++q) {
    const double eu = dot_e(q, u.data());
    const double f = w[q] * rho * (1.0 + 3.0 * eu + 4.5 * eu * eu - 1.5 * usq);
    double* a = cur_.get() + pop_index(q, 0);
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(cells_);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t c = 0; c < n; ++c) a[c] = f;
  }
  swapped_ = false;
}

template <class S>
void BasicLattice<S>::set_inlet_velocity(Side side, const std::array<std::vector<double>, D>& u) {
  const int s = static_cast<int>(side);
  if (s >= nsides()) throw std::invalid_argument(std::string("lattice: a plane lattice has no ") + side_name(side) + " side");
  if (sides_.of(side) != BoundaryKind::velocity_inlet)
    throw std::invalid_argument(std::string("lattice: side ") + side_name(side) +
                                " is not a velocity inlet");
  for (int a = 0; a < D; ++a)
    if (u[a].size() != inlet_u_[s][a].size())
      throw std::invalid_argument(std::string("lattice: inlet profile on ") + side_name(side) +
                                  " needs " + std::to_string(inlet_u_[s][a].size()) + " values");
  inlet_u_[s] = u;
}

template <class S>
void BasicLattice<S>::set_inlet_velocity(Side side, const std::function<Vec2(double)>& u_of_s)
  requires(D == 2)
{
  const int s = static_cast<int>(side);
  if (s >= nsides()) throw std::invalid_argument(std::string("lattice: a plane lattice has no ") + side_name(side) + " side");
  const std::size_t n = inlet_u_[s][0].size();
  std::vector<double> ux(n), uy(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 u = u_of_s(Grid::node_position(static_cast<int>(i)));
    ux[i] = u.x();
    uy[i] = u.y();
  }
  set_inlet_velocity(side, ux, uy);
}

template <class S>
void BasicLattice<S>::set_inlet_velocity(Side side, const std::function<Vec(double, double)>& u_of_st)
  requires(D == 3)
{
  const int s = static_cast<int>(side), axis = s / 2;
  const int n_s = axis == 0 ? grid_.ny : grid_.nx;  // the lower of the two other axes
  const std::size_t n = face_size(s);
  std::array<std::vector<double>, D> u;
  for (auto& c : u) c.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int a = static_cast<int>(i % n_s), b = static_cast<int>(i / n_s);
    const Vec v = u_of_st(Grid::node_position(a), Grid::node_position(b));
    for (int k = 0; k < D; ++k) u[k][i] = v[k];
  }
  set_inlet_velocity(side, u);
}

template <class S>
void BasicLattice<S>::set_outlet_density(Side side, double rho) {
  if (static_cast<int>(side) >= nsides() || sides_.of(side) != BoundaryKind::pressure_outlet)
    throw std::invalid_argument(std::string("lattice: side ") + side_name(side) +
                                " is not a pressure outlet");
  if (!(rho > 0.0)) throw std::invalid_argument("lattice: outlet density must be > 0");
  outlet_rho_[static_cast<int>(side)] = rho;
}

template <class S>
void BasicLattice<S>::clear_force_density() {
  const std::size_t nx = static_cast<std::size_t>(grid_.nx);
  const std::ptrdiff_t rows = static_cast<std::ptrdiff_t>(forced_lo_.size());
  // Rows independent (a row's range and its nodes are its own).
#pragma omp parallel for schedule(static) if (grid_.cells() >= 65536)
  for (std::ptrdiff_t r = 0; r < rows; ++r) {
    if (forced_lo_[r] > forced_hi_[r]) continue;
    const std::size_t a = r * nx + static_cast<std::size_t>(forced_lo_[r]);
    const std::size_t b = r * nx + static_cast<std::size_t>(forced_hi_[r]) + 1;
    for (auto& f : force_) std::fill(f.begin() + a, f.begin() + b, 0.0);
    forced_lo_[r] = grid_.nx;
    forced_hi_[r] = -1;
  }
}

template <class S>
void BasicLattice<S>::mark_forced(int x, int row) {
  forced_lo_[row] = std::min(forced_lo_[row], x);
  forced_hi_[row] = std::max(forced_hi_[row], x);
}

template <class S>
void BasicLattice<S>::add_force_density(int x, int y, int z, const Vec& f) {
  const std::size_t c = grid_.index(x, y, z);
  for (int a = 0; a < D; ++a) force_[a][c] += f[a];
  mark_forced(x, y + grid_.ny * z);
}

template <class S>
void BasicLattice<S>::add_to_force_field(int row, int x0, int count, const std::array<const double*, D>& f) {
  const std::size_t start = static_cast<std::size_t>(row) * static_cast<std::size_t>(grid_.nx) + static_cast<std::size_t>(x0);
  for (int a = 0; a < D; ++a) {
    double* field = force_[a].data() + start;
    const double* add = f[a];
#pragma omp simd
    for (int i = 0; i < count; ++i) field[i] += add[i];
  }
}

template <class S>
void BasicLattice<S>::add_force_density_run(int row, int x0, int count, const std::array<const double*, D>& f) {
  add_to_force_field(row, x0, count, f);
  const auto zero = [&f](int i) {
    for (int a = 0; a < D; ++a)
      if (f[a][i] != 0.0) return false;
    return true;
  };
  int first = 0, last = count - 1;
  while (first < count && zero(first)) ++first;
  while (last > first && zero(last)) --last;
  if (first < count) mark_forced(x0 + first, row), mark_forced(x0 + last, row);
}

template <class S>
void BasicLattice<S>::add_force_density_span(int row, int x0, int count, const std::array<const double*, D>& f) {
  if (count <= 0) return;
  add_to_force_field(row, x0, count, f);
  mark_forced(x0, row);
  mark_forced(x0 + count - 1, row);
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

template <class S>
void BasicLattice<S>::set_kernel(StepKernel k) {
  if (k != StepKernel::in_place && swapped_) normalise();
  kernel_ = k;
}

template <class S>
void BasicLattice<S>::set_stored_layout(bool swapped) {
  if (swapped && kernel_ != StepKernel::in_place)
    throw std::logic_error("lattice: only the in_place kernel has a swapped layout");
  swapped_ = swapped;
}

template <class S>
void BasicLattice<S>::step() {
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

template <class S>
double* BasicLattice<S>::second_buffer() {
  if (swapped_) normalise();
  if (!next_) {
    next_ = allocate(Q * cells_);
    std::fill(next_.get(), next_.get() + Q * cells_, 0.0);
  }
  return next_.get();
}

template <class S>
std::size_t BasicLattice<S>::edge_slot(int q, int x, int y, int z) const {
  // The node f_q comes from is x - e_q = x + e_q'; a link entering through a side has none.
  if (const auto from = neighbour(opposite[q], x, y, z)) return pop_index(opposite[q], *from);
  return pop_index(q, grid_.index(x, y, z));
}

template <class S>
void BasicLattice<S>::normalise() {
  // In the swapped layout f_q(x) sits in slot q' of z = x - e_q and f_q'(z) in slot q of x, so
  // each such pair of slots trades places; a link entering through a side is in its own slot.
  // One direction of each opposite pair visits every pair once.
  for (int z = 0; z < grid_.nz; ++z)
    for (int y = 0; y < grid_.ny; ++y)
      for (int x = 0; x < grid_.nx; ++x)
        for (int q = 1; q < Q; ++q)
          if (q < opposite[q])
            if (const auto from = neighbour(opposite[q], x, y, z))
              std::swap(cur_[pop_index(q, grid_.index(x, y, z))], cur_[pop_index(opposite[q], *from)]);
  swapped_ = false;
}

template <class S>
std::pair<int, int> BasicLattice<S>::row_sources(int row, const double* src[Q]) const {
  const std::size_t start = static_cast<std::size_t>(row) * static_cast<std::size_t>(grid_.nx);
  if (!swapped_) {
    for (int q = 0; q < Q; ++q) src[q] = cur_.get() + pop_index(q, start);
    return {0, grid_.nx - 1};
  }
  const int y = row % grid_.ny, z = row / grid_.ny;
  if (y < 1 || y > grid_.ny - 2) return {1, 0};
  if (D == 3 && (z < 1 || z > grid_.nz - 2)) return {1, 0};
  // f_q(x) is in slot q' of x - e_q: the row shifted by -(e_qy + ny e_qz), and by -e_qx along it
  // (x >= 1 keeps it inside).
  for (int q = 0; q < Q; ++q) {
    const std::ptrdiff_t shift = (std::ptrdiff_t{ey[q]} + std::ptrdiff_t{ez[q]} * grid_.ny) * grid_.nx;
    src[q] = cur_.get() + pop_index(opposite[q], start - shift) - ex[q];
  }
  return {1, grid_.nx - 2};
}

template <class S>
void BasicLattice<S>::gather(int x, int y, int z, double f[Q]) const {
  for (int q = 0; q < Q; ++q) f[q] = cur_[slot(q, x, y, z)];
}

template <class S>
typename BasicLattice<S>::Moments BasicLattice<S>::moments_of(int x, int y, int z) const {
  double f[Q];
  gather(x, y, z, f);
  return moments_from(f, grid_.index(x, y, z));
}

template <class S>
typename BasicLattice<S>::Moments BasicLattice<S>::moments_at(const double* f, std::size_t cell) const {
  double n[Q];
  for (int q = 0; q < Q; ++q) n[q] = f[pop_index(q, cell)];
  return moments_from(n, cell);
}

template <class S>
typename BasicLattice<S>::Moments BasicLattice<S>::moments_from(const double f[Q], std::size_t cell) const {
  double rho = 0.0, j[D] = {};
  for (int q = 0; q < Q; ++q) {
    rho += f[q];
    j[0] += ex[q] * f[q];
    j[1] += ey[q] * f[q];
    if constexpr (D == 3) j[2] += ez[q] * f[q];
  }
  // Eq. 6: rho u = sum e_i f_i + (dt/2) f
  Moments m{rho, {}};
  for (int a = 0; a < D; ++a) m.u[a] = (j[a] + 0.5 * total_force(a, cell)) / rho;
  return m;
}

template <class S>
void BasicLattice<S>::collide_node(const double* fin, const double* force, double* fout, Moments& m) const {
  double rho = 0.0, j[D] = {};
  for (int q = 0; q < Q; ++q) {
    rho += fin[q];
    j[0] += ex[q] * fin[q];
    j[1] += ey[q] * fin[q];
    if constexpr (D == 3) j[2] += ez[q] * fin[q];
  }
  double u[D];
  for (int a = 0; a < D; ++a) u[a] = (j[a] + 0.5 * force[a]) / rho;  // stage 1, Eq. 8
  double usq = u[0] * u[0] + u[1] * u[1];
  if constexpr (D == 3) usq += u[2] * u[2];
  m.rho = rho;
  for (int a = 0; a < D; ++a) m.u[a] = u[a];
  // 3 (e_i - u) . f + 9 (e_i . u)(e_i . f): Eq. 4 without its (1 - omega/2) w_i
  const auto source = [&](int q, double eu) {
    double emf = (ex[q] - u[0]) * force[0] + (ey[q] - u[1]) * force[1];
    if constexpr (D == 3) emf += (ez[q] - u[2]) * force[2];
    return 3.0 * emf + 9.0 * eu * dot_e(q, force);
  };
  if (collision_.relaxation == Relaxation::bgk) {
    const double guo = 1.0 - 0.5 * omega_;
    for (int q = 0; q < Q; ++q) {
      const double eu = dot_e(q, u);
      const double feq = w[q] * rho * (1.0 + 3.0 * eu + 4.5 * eu * eu - 1.5 * usq);  // Eq. 3
      const double force_term = guo * w[q] * source(q, eu);                          // Eq. 4
      fout[q] = fin[q] - omega_ * (fin[q] - feq) + force_term;  // stages 2-3, Eqs. 9-10
    }
    return;
  }
  // TRT (lattice.hpp, Collision): each direction with its opposite, symmetric and antisymmetric
  // parts of f, f^eq and the unscaled Guo source S_i relaxed and weighted at their own rates.
  double feq[Q], src[Q];
  for (int q = 0; q < Q; ++q) {
    const double eu = dot_e(q, u);
    feq[q] = w[q] * rho * (1.0 + 3.0 * eu + 4.5 * eu * eu - 1.5 * usq);  // Eq. 3
    src[q] = w[q] * source(q, eu);                                      // Eq. 4 / (1 - omega/2)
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

template <class S>
std::optional<std::size_t> BasicLattice<S>::neighbour(int q, int x, int y, int z) const {
  int tx = x + ex[q], ty = y + ey[q], tz = z + ez[q];
  if (grid_.periodic_x) tx = grid_.wrap_x(tx);
  if (grid_.periodic_y) ty = grid_.wrap_y(ty);
  if (grid_.periodic_z) tz = grid_.wrap_z(tz);
  if (tx < 0 || tx >= grid_.nx || ty < 0 || ty >= grid_.ny) return std::nullopt;
  if constexpr (D == 3)
    if (tz < 0 || tz >= grid_.nz) return std::nullopt;
  return grid_.index(tx, ty, tz);
}

template <class S>
std::optional<Side> BasicLattice<S>::leaving_side(int q, int x, int y, int z) const {
  const int to[3] = {x + ex[q], y + ey[q], z + ez[q]};
  const int n[3] = {grid_.nx, grid_.ny, grid_.nz};
  const bool periodic[3] = {grid_.periodic_x, grid_.periodic_y, grid_.periodic_z};
  // The crossed side of the highest rank; the first axis on a tie.
  std::optional<Side> best;
  for (int a = 0; a < D; ++a) {
    if (periodic[a] || (to[a] >= 0 && to[a] < n[a])) continue;
    const Side s = static_cast<Side>(2 * a + (to[a] < 0 ? 0 : 1));
    if (!best || corner_rank(sides_.of(s)) < corner_rank(sides_.of(*best))) best = s;
  }
  return best;
}

template <class S>
void BasicLattice<S>::reflect(const double* in, double* out, int q, double post, int x, int y, int z,
                              const Moments& m) const {
  const Side side = *leaving_side(q, x, y, z);
  const std::size_t c = grid_.index(x, y, z);
  double& target = out[pop_index(opposite[q], c)];
  const int s = static_cast<int>(side);
  const std::size_t along = face_index(s, x, y, z);
  switch (sides_.of(side)) {
    case BoundaryKind::wall:
      target = post;
      return;
    case BoundaryKind::velocity_inlet: {
      double uw[D];
      for (int a = 0; a < D; ++a) uw[a] = inlet_u_[s][a][along];
      const double eu = dot_e(q, uw);
      // Moving-wall bounce-back: -2 w_i rho (e_i . u_w) / c_s^2
      target = post - 6.0 * w[q] * m.rho * eu;
      return;
    }
    case BoundaryKind::pressure_outlet: {
      double uw[D];
      for (int a = 0; a < D; ++a) uw[a] = m.u[a];
      // The inward neighbour: one step back along the side's axis.
      int inner[3] = {x, y, z};
      inner[s / 2] += (s % 2 == 0) ? 1 : -1;
      const int n[3] = {grid_.nx, grid_.ny, grid_.nz};
      if (inner[s / 2] >= 0 && inner[s / 2] < n[s / 2]) {
        // Linear extrapolation half a spacing beyond the boundary node, onto the edge.
        const Moments in_m = in ? moments_at(in, grid_.index(inner[0], inner[1], inner[2])) : outlet_inner_[s][along];
        for (int a = 0; a < D; ++a) uw[a] = 1.5 * m.u[a] - 0.5 * in_m.u[a];
      }
      const double eu = dot_e(q, uw);
      double usq = uw[0] * uw[0] + uw[1] * uw[1];
      if constexpr (D == 3) usq += uw[2] * uw[2];
      // Anti-bounce-back: twice the even part of f^eq(rho_w, u_w) (Eq. 3) minus the leaving value.
      target = -post + 2.0 * w[q] * outlet_rho_[s] * (1.0 + 4.5 * eu * eu - 1.5 * usq);
      return;
    }
    case BoundaryKind::periodic:
      return;
  }
}

template <class S>
void BasicLattice<S>::collide_stream_node(const double* in, double* out, int x, int y, int z) const {
  const std::size_t c = grid_.index(x, y, z);
  double fin[Q], post[Q], force[D];
  for (int q = 0; q < Q; ++q) fin[q] = in[pop_index(q, c)];
  total_force(c, force);
  Moments m;
  collide_node(fin, force, post, m);
  for (int q = 0; q < Q; ++q) {
    if (const auto to = neighbour(q, x, y, z))
      out[pop_index(q, *to)] = post[q];  // stage 4, Eq. 11
    else
      reflect(in, out, q, post[q], x, y, z, m);
  }
}

template <class S>
void BasicLattice<S>::in_place_node(double* a, int x, int y, int z) const {
  const std::size_t c = grid_.index(x, y, z);
  double fin[Q], post[Q], force[D];
  for (int q = 0; q < Q; ++q) fin[q] = a[slot(q, x, y, z)];
  total_force(c, force);
  Moments m;
  collide_node(fin, force, post, m);
  for (int q = 0; q < Q; ++q) {
    if (const auto to = neighbour(q, x, y, z))
      a[swapped_ ? pop_index(q, *to) : pop_index(opposite[q], c)] = post[q];  // stage 4, Eq. 11
    else
      reflect(nullptr, a, q, post[q], x, y, z, m);  // slot q' of this node in both layouts
  }
}

template <class S>
typename BasicLattice<S>::Node BasicLattice<S>::face_node(int side, std::size_t i) const {
  const int axis = side / 2, k = static_cast<int>(i);
  const int n[3] = {grid_.nx, grid_.ny, grid_.nz};
  const int at = side % 2 == 0 ? 0 : n[axis] - 1;
  if constexpr (D == 2) return axis == 0 ? Node{at, k, 0} : Node{k, at, 0};
  else {
    if (axis == 0) return {at, k % grid_.ny, k / grid_.ny};
    if (axis == 1) return {k % grid_.nx, at, k / grid_.nx};
    return {k % grid_.nx, k / grid_.nx, at};
  }
}

template <class S>
void BasicLattice<S>::prepare_outlets() {
  const int n[3] = {grid_.nx, grid_.ny, grid_.nz};
  for (int s = 0; s < nsides(); ++s)
    for (std::size_t i = 0; i < outlet_inner_[s].size(); ++i) {
      Node p = face_node(s, i);
      p[s / 2] += s % 2 == 0 ? 1 : -1;
      if (p[s / 2] >= 0 && p[s / 2] < n[s / 2]) outlet_inner_[s][i] = moments_of(p[0], p[1], p[2]);
    }
}

template <class S>
void BasicLattice<S>::step_reference() {
  double* out = second_buffer();
  const double* in = cur_.get();
  std::vector<double> post(Q * cells_);
  std::vector<Moments> mom(cells_);

  for (std::size_t c = 0; c < cells_; ++c) {
    double fin[Q], fout[Q], force[D];
    for (int q = 0; q < Q; ++q) fin[q] = in[pop_index(q, c)];
    total_force(c, force);
    collide_node(fin, force, fout, mom[c]);
    for (int q = 0; q < Q; ++q) post[pop_index(q, c)] = fout[q];
  }

  for (int z = 0; z < grid_.nz; ++z)
    for (int y = 0; y < grid_.ny; ++y)
      for (int x = 0; x < grid_.nx; ++x)
        for (int q = 0; q < Q; ++q)
          if (const auto to = neighbour(q, x, y, z))
            out[pop_index(q, *to)] = post[pop_index(q, grid_.index(x, y, z))];

  for (int z = 0; z < grid_.nz; ++z)
    for (int y = 0; y < grid_.ny; ++y)
      for (int x = 0; x < grid_.nx; ++x) {
        bool edge = x == 0 || y == 0 || x == grid_.nx - 1 || y == grid_.ny - 1;
        if constexpr (D == 3) edge = edge || z == 0 || z == grid_.nz - 1;
        if (!edge) continue;
        const std::size_t c = grid_.index(x, y, z);
        for (int q = 0; q < Q; ++q)
          if (leaving_side(q, x, y, z)) reflect(in, out, q, post[pop_index(q, c)], x, y, z, mom[c]);
      }

  std::swap(cur_, next_);
}

template <class S>
double BasicLattice<S>::density(int x, int y, int z) const {
  return moments_of(x, y, z).rho;
}

template <class S>
typename BasicLattice<S>::Vec BasicLattice<S>::velocity(int x, int y, int z) const {
  const Moments m = moments_of(x, y, z);
  return Eigen::Map<const Vec>(m.u.data());
}

template <class S>
typename BasicLattice<S>::Vec BasicLattice<S>::unforced_velocity(int x, int y, int z) const {
  double rho = 0.0, j[D] = {};
  for (int q = 0; q < Q; ++q) {
    const double v = population(q, x, y, z);
    rho += v;
    j[0] += ex[q] * v;
    j[1] += ey[q] * v;
    if constexpr (D == 3) j[2] += ez[q] * v;
  }
  Vec u;
  for (int a = 0; a < D; ++a) u[a] = j[a] / rho;
  return u;
}

template <class S>
void BasicLattice<S>::density_field(std::vector<double>& rho) const {
  rho.resize(cells_);
  const int rows = static_cast<int>(grid_.rows());
#pragma omp parallel for schedule(static)
  for (int r = 0; r < rows; ++r) {
    const int y = r % grid_.ny, z = r / grid_.ny;
    std::size_t c = static_cast<std::size_t>(r) * static_cast<std::size_t>(grid_.nx);
    for (int x = 0; x < grid_.nx; ++x, ++c) rho[c] = moments_of(x, y, z).rho;
  }
}

template <class S>
void BasicLattice<S>::velocity_field(std::array<std::vector<double>, D>& u) const {
  for (auto& component : u) component.resize(cells_);
  const int rows = static_cast<int>(grid_.rows());
#pragma omp parallel for schedule(static)
  for (int r = 0; r < rows; ++r) {
    const int y = r % grid_.ny, z = r / grid_.ny;
    std::size_t c = static_cast<std::size_t>(r) * static_cast<std::size_t>(grid_.nx);
    for (int x = 0; x < grid_.nx; ++x, ++c) {
      const Moments m = moments_of(x, y, z);
      for (int a = 0; a < D; ++a) u[a][c] = m.u[a];
    }
  }
}

template <class S>
void BasicLattice<S>::velocity_field(std::vector<double>& ux, std::vector<double>& uy) const
  requires(D == 2)
{
  std::array<std::vector<double>, 2> u{std::move(ux), std::move(uy)};
  velocity_field(u);
  ux = std::move(u[0]);
  uy = std::move(u[1]);
}

template <class S>
double BasicLattice<S>::total_mass() const {
  // Every slot holds one population in either layout, so the sum is the same.
  double s = 0.0;
  for (std::size_t i = 0; i < Q * cells_; ++i) s += cur_[i];
  return s;
}

template <class S>
typename BasicLattice<S>::Vec BasicLattice<S>::total_momentum() const {
  Vec p = total_unforced_momentum();
  Vec f = Vec::Zero();
  for (std::size_t c = 0; c < cells_; ++c)
    for (int a = 0; a < D; ++a) f[a] += total_force(a, c);
  return p + 0.5 * f;
}

template <class S>
typename BasicLattice<S>::Vec BasicLattice<S>::total_unforced_momentum() const {
  Vec j = Vec::Zero();
  for (int q = 0; q < Q; ++q) {
    if (q == 0) continue;  // the rest direction (valid_velocity_set: e_0 = 0)
    double s = 0.0;
    if (!swapped_)
      for (std::size_t c = 0; c < cells_; ++c) s += cur_[pop_index(q, c)];
    else
      for (int z = 0; z < grid_.nz; ++z)
        for (int y = 0; y < grid_.ny; ++y)
          for (int x = 0; x < grid_.nx; ++x) s += population(q, x, y, z);
    j[0] += ex[q] * s;
    j[1] += ey[q] * s;
    if constexpr (D == 3) j[2] += ez[q] * s;
  }
  return j;
}

template <class S>
typename BasicLattice<S>::Vec BasicLattice<S>::wall_momentum_transfer() const {
  Vec j = Vec::Zero();
  auto node = [&](int x, int y, int z) {
    for (int q = 1; q < Q; ++q) {
      const std::optional<Side> side = leaving_side(q, x, y, z);
      if (!side || sides_.of(*side) != BoundaryKind::wall) continue;
      const double back = population(opposite[q], x, y, z);
      j[0] += 2.0 * ex[q] * back;
      j[1] += 2.0 * ey[q] * back;
      if constexpr (D == 3) j[2] += 2.0 * ez[q] * back;
    }
  };
  // The boundary nodes, each once, slab by slab in z: a slab on a z side whole, any other (and
  // the one slab of a plane lattice) its first and last rows, then the two columns between them.
  for (int z = 0; z < grid_.nz; ++z) {
    if (D == 3 && (z == 0 || z == grid_.nz - 1)) {
      for (int y = 0; y < grid_.ny; ++y)
        for (int x = 0; x < grid_.nx; ++x) node(x, y, z);
      continue;
    }
    for (int y : {0, grid_.ny - 1}) {
      for (int x = 0; x < grid_.nx; ++x) node(x, y, z);
      if (grid_.ny == 1) break;
    }
    for (int y = 1; y < grid_.ny - 1; ++y) {
      node(0, y, z);
      if (grid_.nx > 1) node(grid_.nx - 1, y, z);
    }
  }
  return j;
}

template <class S>
std::optional<HealthIssue> BasicLattice<S>::check_health(double rho_min, double rho_max) const {
  // The rows in parallel, each its first failing node (or -1); then the first row that has one.
  const auto density_at = [&](int x, int y, int z) {
    double rho = 0.0;
    for (int q = 0; q < Q; ++q) rho += population(q, x, y, z);
    return rho;
  };
  // A NaN population makes the sum NaN, so one comparison catches both failures.
  const auto fails = [&](double rho) { return !(rho >= rho_min && rho <= rho_max); };
  const int rows = static_cast<int>(grid_.rows());
  std::vector<int> first(static_cast<std::size_t>(rows), -1);
#pragma omp parallel for schedule(static)
  for (int r = 0; r < rows; ++r)
    for (int x = 0; x < grid_.nx; ++x)
      if (fails(density_at(x, r % grid_.ny, r / grid_.ny))) {
        first[r] = x;
        break;
      }
  for (int r = 0; r < rows; ++r) {
    if (first[r] < 0) continue;
    const int x = first[r], y = r % grid_.ny, z = r / grid_.ny;
    const double rho = density_at(x, y, z);
    return HealthIssue{x, y, rho, std::isnan(rho) ? "NaN" : "density out of range", z};
  }
  return std::nullopt;
}

namespace {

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

template <int D>
constexpr const char* lattice_section() {
  return D == 2 ? "lbm.Lattice" : "lbm.Lattice3";
}

}  // namespace

template <class S>
void BasicLattice<S>::save(Archive& out) const {
  out.section(lattice_section<D>(), lattice_section_version);
  out.put(grid_.nx);
  out.put(grid_.ny);
  if constexpr (D == 3) out.put(grid_.nz);
  out.put(grid_.periodic_x);
  out.put(grid_.periodic_y);
  if constexpr (D == 3) out.put(grid_.periodic_z);
  out.put(tau_);
  out.put(static_cast<int>(collision_.relaxation));
  out.put(collision_.magic);
  for (int s = 0; s < nsides(); ++s) out.put(static_cast<int>(sides_.of(static_cast<Side>(s))));
  out.put(static_cast<int>(kernel_));
  out.put(swapped_);
  out.put(cur_.get(), Q * cells_);
  // The field is zero outside the forced ranges (add_force_density marks what it writes,
  // clear_force_density zeroes what was marked), so the ranges and their values are the field.
  std::array<std::vector<double>, D> f;
  const std::size_t nx = static_cast<std::size_t>(grid_.nx);
  for (std::size_t r = 0; r < forced_lo_.size(); ++r)
    for (int x = forced_lo_[r]; x <= forced_hi_[r]; ++x)
      for (int a = 0; a < D; ++a) f[a].push_back(force_[a][r * nx + static_cast<std::size_t>(x)]);
  out.put(forced_lo_);
  out.put(forced_hi_);
  for (int a = 0; a < D; ++a) out.put(f[a]);
  for (int a = 0; a < D; ++a) out.put(body_[a]);
  for (int s = 0; s < nsides(); ++s) {
    for (int a = 0; a < D; ++a) out.put(inlet_u_[s][a]);
    out.put(outlet_rho_[s]);
  }
}

template <class S>
void BasicLattice<S>::check_saved_setup(Reader& in) const {
  const auto check = [&in](bool same, const std::string& what, const std::string& saved,
                           const std::string& here) {
    if (!same) in.fail("lattice " + what + " " + saved + " in the checkpoint, " + here + " here");
  };
  const auto dims = [](int nx, int ny, int nz) {
    return std::to_string(nx) + " x " + std::to_string(ny) + (D == 3 ? " x " + std::to_string(nz) : "");
  };
  const int nx = in.get_int(), ny = in.get_int();
  const int nz = D == 3 ? in.get_int() : 1;
  check(nx == grid_.nx && ny == grid_.ny && nz == grid_.nz, "grid", dims(nx, ny, nz),
        dims(grid_.nx, grid_.ny, grid_.nz));
  const bool px = in.get_bool(), py = in.get_bool();
  const bool pz = D == 3 ? in.get_bool() : false;
  const auto flags = [](bool x, bool y, bool z) {
    return std::to_string(x) + ", " + std::to_string(y) + (D == 3 ? ", " + std::to_string(z) : "");
  };
  check(px == grid_.periodic_x && py == grid_.periodic_y && pz == grid_.periodic_z,
        D == 2 ? "periodicity (x, y)" : "periodicity (x, y, z)", flags(px, py, pz),
        flags(grid_.periodic_x, grid_.periodic_y, grid_.periodic_z));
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
  for (int si = 0; si < nsides(); ++si) {
    const Side s = static_cast<Side>(si);
    const int k = in.get_int();
    check(k == static_cast<int>(sides_.of(s)), std::string("boundary kind on the ") + side_name(s) +
          " side", std::to_string(k), std::to_string(static_cast<int>(sides_.of(s))));
  }
}

template <class S>
void BasicLattice<S>::load(Reader& in) {
  in.section(lattice_section<D>(), lattice_section_version);
  check_saved_setup(in);
  const auto [kernel, swapped] = read_kernel(in);

  // Everything is read before anything changes, so that a failed load leaves the lattice as it was.
  std::vector<double> f = in.get_doubles(Q * cells_);
  const std::size_t rows = grid_.rows();
  const std::vector<int> lo = in.get_ints(rows), hi = in.get_ints(rows);
  std::size_t forced = 0;
  for (std::size_t r = 0; r < rows; ++r) {
    if (lo[r] > hi[r]) continue;
    if (lo[r] < 0 || hi[r] >= grid_.nx) in.fail("forced range of row " + std::to_string(r) + " outside the grid");
    forced += static_cast<std::size_t>(hi[r] - lo[r] + 1);
  }
  std::array<std::vector<double>, D> force;
  for (int a = 0; a < D; ++a) force[a] = in.get_doubles(forced);
  Vec body;
  for (int a = 0; a < D; ++a) body[a] = in.get_double();
  std::array<std::vector<double>, D> inlet[2 * D];
  double orho[2 * D];
  for (int s = 0; s < nsides(); ++s) {
    for (int a = 0; a < D; ++a) inlet[s][a] = in.get_doubles(inlet_u_[s][a].size());
    orho[s] = in.get_double();
  }

  kernel_ = kernel;
  swapped_ = swapped;
  std::copy(f.begin(), f.end(), cur_.get());
  for (auto& c : force_) std::fill(c.begin(), c.end(), 0.0);
  forced_lo_.assign(rows, grid_.nx);
  forced_hi_.assign(rows, -1);
  std::size_t k = 0;
  const std::size_t nxs = static_cast<std::size_t>(grid_.nx);
  for (std::size_t r = 0; r < rows; ++r) {
    if (lo[r] > hi[r]) continue;
    forced_lo_[r] = lo[r];
    forced_hi_[r] = hi[r];
    for (int x = lo[r]; x <= hi[r]; ++x, ++k)
      for (int a = 0; a < D; ++a) force_[a][r * nxs + static_cast<std::size_t>(x)] = force[a][k];
  }
  body_ = body;
  for (int s = 0; s < nsides(); ++s) {
    inlet_u_[s] = std::move(inlet[s]);
    outlet_rho_[s] = orho[s];
  }
}

template class BasicLattice<D2Q9>;
template class BasicLattice<D3Q19>;

}  // namespace ibdem::lbm
