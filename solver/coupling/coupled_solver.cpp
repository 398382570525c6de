#include "solver/coupling/coupled_solver.hpp"

#include "solver/parallel/communicator.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "solver/core/archive_vec2.hpp"
#include "solver/core/parallel.hpp"
#include "solver/coupling/contact_watch.hpp"
#include "solver/coupling/internal_momentum.hpp"

namespace ibdem::coupling {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Reach of the patch from a disk's centre to the node centres it must hold: a marker, at
// marker_radius from the centre, reads the nodes closer than half_width(kernel) to it along each
// axis, so closer than sqrt(2) half_width; the internal momentum reads the cells with a corner
// inside the disk, whose nodes are within sqrt(2) / 2 of its radius.  A millionth of a spacing
// more for the rounding of the markers' positions.
double patch_reach(ib::Kernel k, double radius, double marker_radius) {
  return std::max(marker_radius + std::sqrt(2.0) * ib::half_width(k), radius + 0.5 * std::sqrt(2.0)) + 1e-6;
}

}  // namespace

CoupledSolver::CoupledSolver(lbm::Lattice lattice, dem::System dem, const CouplingOptions& options)
    : lattice_(std::move(lattice)),
      dem_(std::move(dem)),
      options_(options),
      forcing_(lattice_.grid(), options.forcing) {
  if (options.steps_per_contact < 1)
    throw std::invalid_argument("steps_per_contact must be >= 1");
  if (dem_.particles().size() != 0)
    throw std::invalid_argument("CoupledSolver: add the bodies through add_body()");
  slot_.assign(lattice_.grid().cells(), 0);
}

int CoupledSolver::add_body(const BodySpec& s) {
  if (!(s.radius > 0.0)) throw std::invalid_argument("body radius must be > 0");
  if (!(s.density > 0.0)) throw std::invalid_argument("body density must be > 0");
  const int count = s.markers > 0
                        ? s.markers
                        : std::max(3, static_cast<int>(std::lround(2.0 * std::numbers::pi * s.radius)));
  if (count < 3) throw std::invalid_argument("a body needs at least 3 markers");
  const double marker_radius = s.radius - options_.marker_retraction;
  if (!(options_.marker_retraction >= 0.0) || !(marker_radius > 0.0))
    throw std::invalid_argument("marker retraction must lie in [0, radius)");
  dem::ParticleSpec p;
  p.position = s.position;
  p.velocity = s.motion == Motion::fixed ? Vec2::Zero() : s.velocity;
  p.angular_velocity = s.motion == Motion::fixed ? 0.0 : s.angular_velocity;
  p.angle = s.angle;
  p.radius = s.radius;
  p.mass = s.density * std::numbers::pi * s.radius * s.radius;  // per unit depth, rho_f = 1
  p.prescribed = s.motion != Motion::free;
  const int k = dem_.add_particle(p);
  const int id = bodies();
  if (k != id) throw std::logic_error("CoupledSolver: DEM and body indices disagree");
  density_.push_back(s.density);
  motion_.push_back(s.motion);
  ib::add_disk_markers(markers_, id, marker_radius, count, rigid_motion(id));
  loads_.emplace_back();
  momentum_.emplace_back(Vec2::Zero());
  momentum_prev_.emplace_back(Vec2::Zero());
  angular_.push_back(0.0);
  angular_prev_.push_back(0.0);
  first_step_ = true;
  substeps_ = dem_.substeps(1.0, options_.steps_per_contact);
  return id;
}

ib::RigidMotion CoupledSolver::rigid_motion(int i) const {
  const dem::Particles& p = dem_.particles();
  ib::RigidMotion m;
  m.position = Vec2(p.x[i], p.y[i]);
  m.angle = p.theta[i];
  m.velocity = Vec2(p.u[i], p.v[i]);
  m.angular_velocity = p.omega[i];
  return m;
}

Vec2 CoupledSolver::buoyant_weight(int i) const {
  const double r = dem_.particles().radius[i];
  return (density_[i] - 1.0) * std::numbers::pi * r * r * options_.gravity;
}

void CoupledSolver::set_prescribed_motion(int i, const Vec2& velocity, double angular_velocity) {
  if (motion_.at(i) == Motion::free)
    throw std::invalid_argument("set_prescribed_motion: body " + std::to_string(i) + " moves freely");
  motion_[i] = Motion::prescribed;
  dem::Particles& p = dem_.particles();
  p.u[i] = velocity.x();
  p.v[i] = velocity.y();
  p.omega[i] = angular_velocity;
  dem_.refresh();
  ib::move_markers(markers_, i, rigid_motion(i));
}

void CoupledSolver::add_patch_rows(int b, std::vector<Span>& spans) const {
  const Grid& g = lattice_.grid();
  const dem::Particles& p = dem_.particles();
  const double reach =
      patch_reach(options_.forcing.transfer.kernel, p.radius[b], p.radius[b] - options_.marker_retraction);
  // Rows y whose node centres y + 1/2 are within reach of the centre.
  int y0 = static_cast<int>(std::ceil(p.y[b] - 0.5 - reach)), y1 = static_cast<int>(std::floor(p.y[b] - 0.5 + reach));
  if (!g.periodic_y) y0 = std::max(y0, 0), y1 = std::min(y1, g.ny - 1);
  if (g.periodic_y) y1 = std::min(y1, y0 + g.ny - 1);
  auto wrap = [](int k, int n) { return k >= 0 && k < n ? k : ((k % n) + n) % n; };
  // Row y: the nodes x + 1/2 within reach of the centre.
  for (int y = y0; y <= y1; ++y) {
    const double dy = y + 0.5 - p.y[b];
    const double half = std::sqrt(std::max(0.0, reach * reach - dy * dy));
    int x0 = static_cast<int>(std::ceil(p.x[b] - 0.5 - half)), x1 = static_cast<int>(std::floor(p.x[b] - 0.5 + half));
    if (x0 > x1) continue;
    const int yw = wrap(y, g.ny);
    if (!g.periodic_x) {
      x0 = std::max(x0, 0), x1 = std::min(x1, g.nx - 1);
      if (x0 <= x1) spans.push_back({yw, x0, x1, 0});
    } else if (x1 - x0 + 1 >= g.nx) {
      spans.push_back({yw, 0, g.nx - 1, 0});
    } else {
      const int a = wrap(x0, g.nx), e = a + (x1 - x0);
      if (e < g.nx) spans.push_back({yw, a, e, 0});
      else spans.push_back({yw, a, g.nx - 1, 0}), spans.push_back({yw, 0, e - g.nx, 0});
    }
  }
}

void CoupledSolver::build_patch() {
  // Rows of nodes near every body, merged where bodies share them and in lattice order, so that
  // the passes over the patch run along memory.
  // On several threads each takes a share of the bodies; the order in which the spans arrive does
  // not matter, the sort and the merge below give the same spans whatever it is.
  spans_.clear();
  const int threads = bodies() >= parallel_min_bodies ? omp_get_max_threads() : 1;
  if (threads > 1) {
    thread_spans_.resize(static_cast<std::size_t>(threads));
    for (std::vector<Span>& part : thread_spans_) part.clear();
#pragma omp parallel num_threads(threads)
    {
      std::vector<Span>& mine = thread_spans_[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(static)
      for (int b = 0; b < bodies(); ++b) add_patch_rows(b, mine);
    }
    for (const std::vector<Span>& part : thread_spans_) spans_.insert(spans_.end(), part.begin(), part.end());
  } else {
    for (int b = 0; b < bodies(); ++b) add_patch_rows(b, spans_);
  }
  // Into lattice order: by row (counting sort), then by x0 within a row (a few spans each).
  const int ny = lattice_.grid().ny;
  row_start_.assign(static_cast<std::size_t>(ny) + 1, 0);
  for (const Span& sp : spans_) ++row_start_[sp.y + 1];
  for (int y = 0; y < ny; ++y) row_start_[y + 1] += row_start_[y];
  sorted_spans_.resize(spans_.size());
  for (const Span& sp : spans_) sorted_spans_[row_start_[sp.y]++] = sp;  // row_start_[y]: end of row y
  for (int y = 0, begin = 0; y < ny; begin = row_start_[y++]) {
    const auto row = sorted_spans_.begin();
    std::sort(row + begin, row + row_start_[y], [](const Span& a, const Span& b) { return a.x0 < b.x0; });
  }
  spans_.swap(sorted_spans_);
  std::size_t kept = 0;
  for (const Span& sp : spans_) {
    if (kept > 0 && spans_[kept - 1].y == sp.y && sp.x0 <= spans_[kept - 1].x1 + 1)
      spans_[kept - 1].x1 = std::max(spans_[kept - 1].x1, sp.x1);
    else
      spans_[kept++] = sp;
  }
  spans_.resize(kept);
  const Grid& g = lattice_.grid();
  std::uint32_t first = 0;
  for (Span& sp : spans_) {
    sp.first = first;
    first += static_cast<std::uint32_t>(sp.x1 - sp.x0 + 1);
  }
  patch_size_ = first;
  // The slots, spans independent.
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(spans_.size());
#pragma omp parallel for schedule(static) if (static_cast<std::ptrdiff_t>(patch_size_) >= parallel_min_nodes)
  for (std::ptrdiff_t k = 0; k < count; ++k) {
    const Span sp = spans_[k];
    std::uint32_t* slot = slot_.data() + g.index(0, sp.y);
    for (int x = sp.x0; x <= sp.x1; ++x) slot[x] = sp.first + static_cast<std::uint32_t>(x - sp.x0);
  }
  // fx_, fy_ are zero between steps, new entries too.
  for (auto* v : {&rho_, &ux_, &uy_, &fx_, &fy_}) v->resize(patch_size_, 0.0);
}

namespace {

// Density and unforced velocity (Eqs. 5-6 without the IB force, with the body force) of the span
// entries [a0, a1), f_q of entry a from population(q, a).
template <class Population>
void span_moments(int a0, int a1, Population population, const Vec2& body, double* rho_row, double* ux_row,
                  double* uy_row) {
#pragma omp simd
  for (int a = a0; a < a1; ++a) {
    double rho = 0.0, jx = 0.0, jy = 0.0;
    for (int q = 0; q < d2q9::Q; ++q) {
      const double fq = population(q, a);
      rho += fq;
      jx += d2q9::ex[q] * fq;
      jy += d2q9::ey[q] * fq;
    }
    rho_row[a] = rho;
    ux_row[a] = (jx + 0.5 * body.x()) / rho;
    uy_row[a] = (jy + 0.5 * body.y()) / rho;
  }
}

}  // namespace

void CoupledSolver::unforced_moments() {
  const Vec2 body = lattice_.body_force_density();
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(spans_.size());
  // One pass over the populations of each node, row by row along memory: the nodes the lattice
  // gives row pointers for in one vectorised loop, the others (edge nodes of the in-place
  // kernel's swapped layout) one by one; nodes are independent, so the threads do not change a bit.
#pragma omp parallel for schedule(static) if (static_cast<std::ptrdiff_t>(patch_size_) >= parallel_min_nodes)
  for (std::ptrdiff_t s = 0; s < count; ++s) {
    const Span sp = spans_[s];
    double* rho_row = rho_.data() + sp.first;
    double* ux_row = ux_.data() + sp.first;
    double* uy_row = uy_.data() + sp.first;
    const int width = sp.x1 - sp.x0 + 1;
    const double* src[d2q9::Q];
    const auto [lo, hi] = lattice_.row_sources(sp.y, src);
    const int a0 = std::clamp(lo - sp.x0, 0, width), a1 = std::clamp(hi + 1 - sp.x0, a0, width);
    const auto by_row = [&src, x0 = sp.x0](int q, int a) { return src[q][x0 + a]; };
    const auto by_node = [this, &sp](int q, int a) { return lattice_.population(q, sp.x0 + a, sp.y); };
    span_moments(0, a0, by_node, body, rho_row, ux_row, uy_row);
    span_moments(a0, a1, by_row, body, rho_row, ux_row, uy_row);
    span_moments(a1, width, by_node, body, rho_row, ux_row, uy_row);
  }
}

void CoupledSolver::block_moments() {
  const lbm::Lattice& block = blocks_->block();
  const Vec2 body = lattice_.body_force_density();
  // rho, ux, uy of this rank's own nodes of each span, by the serial step's arithmetic
  // (unforced_moments on the block's rows), gathered on every rank into the patch arrays.
  const auto extent = [this](std::size_t k) {
    const Span& sp = spans_[k];
    return parallel::RunExtent{sp.y, 0, sp.x0, sp.x1, sp.first};
  };
  const auto compute = [&block, &body](int ly, int, int lx0, int width, double* out) {
    double* rho_row = out;
    double* ux_row = rho_row + width;
    double* uy_row = ux_row + width;
    const double* src[d2q9::Q];
    const auto [lo, hi] = block.row_sources(ly, src);
    const int a0 = std::clamp(lo - lx0, 0, width), a1 = std::clamp(hi + 1 - lx0, a0, width);
    const auto by_row = [&src, lx0](int q, int k) { return src[q][lx0 + k]; };
    const auto by_node = [&block, lx0, ly](int q, int k) { return block.population(q, lx0 + k, ly); };
    span_moments(0, a0, by_node, body, rho_row, ux_row, uy_row);
    span_moments(a0, a1, by_row, body, rho_row, ux_row, uy_row);
    span_moments(a1, width, by_node, body, rho_row, ux_row, uy_row);
  };
  const auto store = [this](std::size_t e, int width, const double* m) {
    std::copy(m, m + width, rho_.begin() + e);
    std::copy(m + width, m + 2 * width, ux_.begin() + e);
    std::copy(m + 2 * width, m + 3 * width, uy_.begin() + e);
  };
  parallel::all_gather_runs(*blocks_, spans_.size(), 3, extent, compute, store, block_buffers_);
}

void CoupledSolver::distribute(const parallel::Decomposition& d, int rank, bool overlap) {
  blocks_ = std::make_unique<parallel::BlockLattice<lbm::Lattice>>(lattice_, d, rank);
  blocks_->set_overlap(overlap);
}

void CoupledSolver::gather_lattice() {
  if (blocks_) blocks_->gather(lattice_);
}

void CoupledSolver::gather_lattice(const std::array<int, 2>& lo, const std::array<int, 2>& hi) {
  if (blocks_) blocks_->gather(lattice_, {lo[0], lo[1], 0}, {hi[0], hi[1], 1});
}

void CoupledSolver::boundary_values_changed() {
  if (blocks_) blocks_->copy_boundary_values(lattice_);
}

void CoupledSolver::mask_markers() {
  const dem::Particles& p = dem_.particles();
  std::vector<ib::Disk> disks(static_cast<std::size_t>(p.size()));
  for (int b = 0; b < p.size(); ++b) disks[b] = {Vec2(p.x[b], p.y[b]), p.radius[b]};
  ib::mask_markers_inside_disks(markers_, disks, lattice_.grid());
  // A marker beyond a wall (a disk pressed into it during a contact) has no fluid to act on.
  const Grid& g = lattice_.grid();
  for (std::size_t b = 0; b < markers_.size(); ++b) {
    const bool out_x = !g.periodic_x && (markers_.x[b] < 0.0 || markers_.x[b] > g.nx);
    const bool out_y = !g.periodic_y && (markers_.y[b] < 0.0 || markers_.y[b] > g.ny);
    if (out_x || out_y) markers_.active[b] = 0;
  }
}

void CoupledSolver::internal_momentum(bool forced, std::vector<Vec2>& mom, std::vector<double>& ang) const {
  const dem::Particles& p = dem_.particles();
  const ForcedVelocity u{ux_, uy_, fx_, fy_, forcing_.half_over_rho()};
  // Bodies are independent: the threads do not change a bit.
#pragma omp parallel for schedule(static) if (p.size() >= parallel_min_bodies)
  for (int b = 0; b < p.size(); ++b) {
    const Vec2 c(p.x[b], p.y[b]);
    const auto m = forced ? fluid_moments_in_disk(lattice_.grid(), c, p.radius[b], slot_, rho_, u)
                          : fluid_moments_in_disk(lattice_.grid(), c, p.radius[b], slot_, rho_, ux_, uy_);
    mom[b] = m.momentum;
    ang[b] = m.angular_momentum;
  }
}

// The force density handed to the lattice, span by span, and the patch's force left zero for the
// next step, in one pass.
void CoupledSolver::hand_force_to_lattice() {
  // Zeros add nothing to the field or the total (and leave the lattice's forced ranges as they
  // are), so each span goes over whole.  The threads take whole rows (a row's forced range is
  // the lattice's per-row state), each a run of spans; the total, a diagnostic, is summed per
  // span (vectorised) and over the spans in their order, whatever the number of threads.
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(spans_.size());
  span_totals_.resize(spans_.size());
#pragma omp parallel if (static_cast<std::ptrdiff_t>(patch_size_) >= parallel_min_nodes)
  {
    const auto [k0, k1] = thread_share_of_groups(count, [this](std::ptrdiff_t k) { return spans_[k].y == spans_[k - 1].y; });
    for (std::ptrdiff_t k = k0; k < k1; ++k) {
      const Span& sp = spans_[k];
      const int width = sp.x1 - sp.x0 + 1;
      double* fx = fx_.data() + sp.first;
      double* fy = fy_.data() + sp.first;
      lattice_.add_force_density_run(sp.y, sp.x0, width, fx, fy);
      double sx = 0.0, sy = 0.0;
#pragma omp simd reduction(+ : sx, sy)
      for (int a = 0; a < width; ++a) sx += fx[a], sy += fy[a];
      span_totals_[k] = Vec2(sx, sy);
      std::fill(fx, fx + width, 0.0);
      std::fill(fy, fy + width, 0.0);
    }
  }
  Vec2 total = Vec2::Zero();
  for (const Vec2& v : span_totals_) total += v;
  diag_.spread_force_total = total;
}

// Hydrodynamic load of every body (step 3) from the marker forces of this step and the internal
// momentum P^n against P^{n-1}.
void CoupledSolver::update_loads(const ib::ForcingResult& r) {
  // u with the IB force, u^nof + f / (2 rho): what the split forcing will give.
  internal_momentum(true, momentum_, angular_);
  diag_.marker_force_total = Vec2::Zero();
  for (int b = 0; b < bodies(); ++b) {
    HydroLoad& h = loads_[b];
    const Vec2 on_fluid = b < static_cast<int>(r.force_on_fluid.size()) ? r.force_on_fluid[b] : Vec2::Zero();
    const double t_on_fluid = b < static_cast<int>(r.torque_on_fluid.size()) ? r.torque_on_fluid[b] : 0.0;
    diag_.marker_force_total += on_fluid;
    h.marker_force = -on_fluid;
    h.marker_torque = -t_on_fluid;
    h.internal_rate = momentum_[b] - momentum_prev_[b];
    h.internal_torque_rate = angular_[b] - angular_prev_[b];
    h.force = h.marker_force + h.internal_rate;
    h.torque = h.marker_torque + h.internal_torque_rate;
  }
  std::swap(momentum_, momentum_prev_);
  std::swap(angular_, angular_prev_);
}

void CoupledSolver::step() {
  if (bodies() == 0) throw std::logic_error("CoupledSolver::step: no bodies");
  auto t0 = Clock::now();

  Timings::IbParts& part = timings_.ib_parts;
  auto lap = [t = t0](double& into) mutable {
    const auto now = Clock::now();
    into += std::chrono::duration<double>(now - t).count();
    t = now;
  };

  // 1. Moments near the bodies.
  lattice_.clear_force_density();
  build_patch();
  lap(part.patch);
  if (blocks_) block_moments();
  else unforced_moments();
  if (first_step_) {
    // P^{-1}: the fluid inside each body before it is forced.
    internal_momentum(false, momentum_prev_, angular_prev_);
    first_step_ = false;
  }
  lap(part.moments);

  // 2. Direct forcing.
  mask_markers();
  const ib::ForcingResult r = forcing_.apply_into_zero(markers_, slot_, rho_, ux_, uy_, fx_, fy_);
  diag_.max_slip = r.max_slip;
  diag_.rms_slip = r.rms_slip;
  diag_.active_markers = r.active_markers;
  lap(part.forcing);

  // 3. Hydrodynamic load, then the force to the lattice.
  update_loads(r);
  lap(part.loads);
  hand_force_to_lattice();
  lap(part.hand_over);
  ++part.steps;
  auto t1 = Clock::now();
  timings_.ib += std::chrono::duration<double>(t1 - t0).count();

  // 4. Fluid.
  if (blocks_) {
    blocks_->copy_force_field(lattice_);
    blocks_->step();
  } else {
    lattice_.step();
  }
  auto t2 = Clock::now();
  timings_.lattice += std::chrono::duration<double>(t2 - t1).count();

  // 5. Bodies, with the hydrodynamic load held over the fluid step.
  for (int b = 0; b < bodies(); ++b)
    dem_.set_external_load(b, loads_[b].force + buoyant_weight(b), loads_[b].torque);
  const int n_sub = contact_possible() ? substeps_ : 1;
  last_substeps_ = n_sub;
  const double dt_sub = 1.0 / n_sub;
  for (int k = 0; k < n_sub; ++k) dem_.step(dt_sub);

  // 6. Markers follow.
  std::vector<ib::RigidMotion> motion(static_cast<std::size_t>(bodies()));
  for (int b = 0; b < bodies(); ++b) motion[b] = rigid_motion(b);
  ib::move_markers(markers_, motion);
  timings_.dem += seconds_since(t2);
  ++timings_.steps;
}

bool CoupledSolver::contact_possible() const {
  return dem_.active_contacts() > 0 || surfaces_may_meet(dem_.particles(), dem_.box(), dem_.lubrication_reach());
}

std::optional<std::string> CoupledSolver::check_bodies() const {
  const dem::Particles& p = dem_.particles();
  const Grid& g = lattice_.grid();
  for (int b = 0; b < p.size(); ++b) {
    if (!std::isfinite(p.x[b]) || !std::isfinite(p.y[b]) || !std::isfinite(p.u[b]) ||
        !std::isfinite(p.v[b]) || !std::isfinite(p.omega[b]))
      return "particle " + std::to_string(b) + " has a non-finite position or velocity";
    const bool out_x = !g.periodic_x && (p.x[b] < 0.0 || p.x[b] > g.nx);
    const bool out_y = !g.periodic_y && (p.y[b] < 0.0 || p.y[b] > g.ny);
    if (out_x || out_y)
      return "particle " + std::to_string(b) + " left the domain (centre at lattice (" +
             std::to_string(p.x[b]) + ", " + std::to_string(p.y[b]) + "))";
  }
  return std::nullopt;
}

namespace {

constexpr const char* coupling_section = "coupling::CoupledSolver";
constexpr int coupling_section_version = 1;


}  // namespace

void CoupledSolver::save(Archive& out) const {
  out.section(coupling_section, coupling_section_version);
  // Configuration, checked by load().
  out.put(static_cast<int>(options_.forcing.transfer.kernel));
  out.put(static_cast<int>(options_.forcing.transfer.walls));
  out.put(options_.forcing.iterations);
  put_vec2(out, options_.gravity);
  out.put(options_.steps_per_contact);
  out.put(bodies());
  out.put(density_);
  out.put(substeps_);
  // State.
  std::vector<int> motion(motion_.size());
  for (std::size_t b = 0; b < motion_.size(); ++b) motion[b] = static_cast<int>(motion_[b]);
  out.put(motion);
  out.put(static_cast<std::uint64_t>(markers_.size()));
  for (const auto* a : {&markers_.x, &markers_.y, &markers_.ds, &markers_.u_target, &markers_.v_target,
                        &markers_.arm_x, &markers_.arm_y, &markers_.body_x, &markers_.body_y})
    out.put(*a);
  out.put(markers_.owner);
  out.put(markers_.active);
  put_vec2s(out, momentum_prev_);
  out.put(angular_prev_);
  put_vec2s(out, momentum_);
  out.put(angular_);
  out.put(first_step_);
  for (const HydroLoad& h : loads_) {
    put_vec2(out, h.marker_force);
    out.put(h.marker_torque);
    put_vec2(out, h.internal_rate);
    out.put(h.internal_torque_rate);
    put_vec2(out, h.force);
    out.put(h.torque);
  }
  out.put(diag_.max_slip);
  out.put(diag_.rms_slip);
  out.put(static_cast<std::uint64_t>(diag_.active_markers));
  put_vec2(out, diag_.marker_force_total);
  put_vec2(out, diag_.spread_force_total);
  out.put(timings_.lattice);
  out.put(timings_.ib);
  out.put(timings_.dem);
  out.put(static_cast<std::int64_t>(timings_.steps));
  out.put(last_substeps_);
  lattice_.save(out);
  dem_.save(out);
}

namespace {

// The motion kinds of the nb bodies; free must stay free and the others not free.
std::vector<Motion> get_motion(Reader& in, const std::vector<Motion>& here, std::size_t nb) {
  const std::vector<int> motion_ids = in.get_ints(nb);
  std::vector<Motion> motion(nb);
  for (std::size_t b = 0; b < nb; ++b) {
    if (motion_ids[b] < 0 || motion_ids[b] > static_cast<int>(Motion::prescribed))
      in.fail("motion kind " + std::to_string(motion_ids[b]) + " of body " + std::to_string(b));
    motion[b] = static_cast<Motion>(motion_ids[b]);
    if ((motion[b] == Motion::free) != (here[b] == Motion::free))
      in.fail("body " + std::to_string(b) + " moves freely in one of the checkpoint and this solver only");
  }
  return motion;
}

// The markers, as many as `here` has and with the same owners.
ib::Markers get_markers(Reader& in, const ib::Markers& here) {
  const std::uint64_t nm = in.get_uint64();
  if (nm != here.size())
    in.fail(std::to_string(nm) + " markers in the checkpoint, " + std::to_string(here.size()) + " here");
  ib::Markers mk;
  for (auto* a : {&mk.x, &mk.y, &mk.ds, &mk.u_target, &mk.v_target, &mk.arm_x, &mk.arm_y, &mk.body_x, &mk.body_y})
    *a = in.get_doubles(here.size());
  mk.owner = in.get_ints(here.size());
  if (mk.owner != here.owner) in.fail("marker owners differ from the checkpoint");
  mk.active = in.get_bytes(here.size());
  return mk;
}

std::vector<HydroLoad> get_loads(Reader& in, std::size_t nb) {
  std::vector<HydroLoad> loads(nb);
  for (HydroLoad& h : loads) {
    h.marker_force = get_vec2(in);
    h.marker_torque = in.get_double();
    h.internal_rate = get_vec2(in);
    h.internal_torque_rate = in.get_double();
    h.force = get_vec2(in);
    h.torque = in.get_double();
  }
  return loads;
}

StepDiagnostics get_diagnostics(Reader& in) {
  StepDiagnostics diag;
  diag.max_slip = in.get_double();
  diag.rms_slip = in.get_double();
  diag.active_markers = static_cast<std::size_t>(in.get_uint64());
  diag.marker_force_total = get_vec2(in);
  diag.spread_force_total = get_vec2(in);
  return diag;
}

Timings get_timings(Reader& in) {
  Timings timings;
  timings.lattice = in.get_double();
  timings.ib = in.get_double();
  timings.dem = in.get_double();
  timings.steps = static_cast<long>(in.get_int64());
  return timings;
}

}  // namespace

// Configuration: equal to this solver's, or the checkpoint is of another run.
void CoupledSolver::check_configuration(Reader& in) const {
  in.expect_equal(in.get_int(), static_cast<int>(options_.forcing.transfer.kernel), "IB kernel");
  in.expect_equal(in.get_int(), static_cast<int>(options_.forcing.transfer.walls), "IB wall treatment");
  in.expect_equal(in.get_int(), options_.forcing.iterations, "IB iterations");
  const Vec2 gravity = get_vec2(in);
  in.expect_equal(gravity.x(), options_.gravity.x(), "gravity x");
  in.expect_equal(gravity.y(), options_.gravity.y(), "gravity y");
  in.expect_equal(in.get_int(), options_.steps_per_contact, "steps per contact");
  const int n = in.get_int();
  in.expect_equal(n, bodies(), "body count");
  const std::vector<double> density = in.get_doubles(static_cast<std::size_t>(n));
  for (int b = 0; b < n; ++b) in.expect_equal(density[b], density_[b], "density of body " + std::to_string(b));
  in.expect_equal(in.get_int(), substeps_, "DEM sub-steps per fluid step");
}

void CoupledSolver::load(Reader& in) {
  in.section(coupling_section, coupling_section_version);
  check_configuration(in);

  // Everything into new values first.
  const std::size_t nb = static_cast<std::size_t>(bodies());
  std::vector<Motion> motion = get_motion(in, motion_, nb);
  ib::Markers mk = get_markers(in, markers_);
  std::vector<Vec2> momentum_prev = get_vec2s(in, nb);
  std::vector<double> angular_prev = in.get_doubles(nb);
  std::vector<Vec2> momentum = get_vec2s(in, nb);
  std::vector<double> angular = in.get_doubles(nb);
  const bool first_step = in.get_bool();
  std::vector<HydroLoad> loads = get_loads(in, nb);
  const StepDiagnostics diag = get_diagnostics(in);
  const Timings timings = get_timings(in);
  const int last_substeps = in.get_int();
  if (last_substeps < 1) in.fail("last sub-step count " + std::to_string(last_substeps));

  lattice_.load(in);
  dem_.load(in);

  motion_ = std::move(motion);
  markers_ = std::move(mk);
  momentum_prev_ = std::move(momentum_prev);
  angular_prev_ = std::move(angular_prev);
  momentum_ = std::move(momentum);
  angular_ = std::move(angular);
  first_step_ = first_step;
  loads_ = std::move(loads);
  diag_ = diag;
  timings_ = timings;
  last_substeps_ = last_substeps;
}

}  // namespace ibdem::coupling
