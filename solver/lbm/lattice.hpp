#pragma once
// D2Q9 lattice with Guo forcing in the paper's split form (METHOD.md §1, Eqs. 2-11), with the
// paper's single relaxation time (BGK) or two relaxation times (TRT, see Collision below).
//
// State between steps: the pre-collision populations f_i(x, t), from which the moments the
// immersed boundary needs (rho, u^nof, METHOD.md §5 step 1) are read.  Two ways to step them:
//   two lattices (kernels fused, reference): a step collides every node and pushes the
//     post-collision values to the neighbours in a second buffer, then swaps the buffers;
//   in place (kernel in_place, the AA pattern of Bailey et al. 2009): one buffer.  Steps alternate
//     between two layouts of it.  From the natural layout (f_q(x) in slot q of node x) a step
//     collides each node and writes f*_q into slot q' (the opposite direction) of the same node,
//     which leaves the swapped layout: f_q(x) is in slot q' of the node x - e_q it comes from.
//     The next step reads each node from there and writes f*_q into slot q of x + e_q, which is
//     the natural layout again.  Either step reads and writes the same nine slots per node, so
//     the nodes are independent and the sweep needs no second buffer.  A link through a side
//     reads and writes slot q' of its own node in both layouts: the boundary rules are unchanged.
//   Every accessor below gives the current state whatever the layout.
//
// Boundaries are link-wise, so that every condition sits on the domain edge, half a spacing
// beyond the last node (nodes are at cell centres, solver/core/grid.hpp):
//   wall            halfway bounce-back (METHOD.md §1).
//   velocity_inlet  bounce-back with the moving-wall momentum term (Ladd 1994; Bouzidi et al.
//                   2001 at q = 1/2): f_ib = f*_i - 2 w_i rho_b (e_i . u_w) / c_s^2.  Zou-He
//                   was not used because it prescribes the velocity at a node, which here lies
//                   half a spacing inside the domain: the inflow plane would move by dx/2 and
//                   the channel length with it.  This scheme needs no unknown-population
//                   algebra, so corners with walls need no special case either.
//   pressure_outlet anti-bounce-back (Ginzburg 2008; Izquierdo & Fueyo 2008): f_ib = -f*_i +
//                   2 w_i rho_w [1 + 9/2 (e_i . u_w)^2 - 3/2 u_w^2], with u_w extrapolated to
//                   the edge from the boundary node and its inward neighbour: it imposes the
//                   density rho_w (pressure c_s^2 rho_w) on the edge itself.
// A population leaving through a corner crosses two sides; the side whose kind ranks first in
// velocity_inlet > wall > pressure_outlet decides (x-side on a tie).  The inlet ranks first so
// that every node of a tangentially moving wall (a lid) has both diagonal links on it and their
// momentum terms cancel: no mass enters through a wall moving along itself.  An inflow profile
// that vanishes at the walls is unaffected; walls stay closed against outlets.

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "solver/core/archive.hpp"
#include "solver/core/grid.hpp"
#include "solver/core/vec2.hpp"
#include "solver/lbm/d2q9.hpp"

namespace ibdem::lbm {

enum class Side { left = 0, right = 1, bottom = 2, top = 3 };
enum class BoundaryKind { periodic, wall, velocity_inlet, pressure_outlet };

struct BoundarySpec {
  BoundaryKind left = BoundaryKind::wall;
  BoundaryKind right = BoundaryKind::wall;
  BoundaryKind bottom = BoundaryKind::wall;
  BoundaryKind top = BoundaryKind::wall;

  // Periodic where the grid wraps, no-slip walls elsewhere.
  static BoundarySpec from_grid(const Grid& g);
  BoundaryKind of(Side s) const;
};

// Collision operator.  BGK relaxes every population at 1/tau (the paper's Eq. 9).  TRT
// (Ginzburg, Verhaeghe & d'Humieres 2008) splits each pair of opposite directions i, i' into its
// symmetric and antisymmetric parts, f_i^+- = (f_i +- f_i')/2 (likewise f^eq and the Guo source
// S_i), and relaxes them at omega+ = 1/tau (which sets the viscosity) and omega- = 1/tau-, with
//   Lambda = (tau - 1/2)(tau- - 1/2)       (the "magic" parameter, fixed, so tau- follows tau):
//   f_i* = f_i - omega+ (f_i^+ - f_i^eq+) - omega- (f_i^- - f_i^eq-)
//              + (1 - omega+/2) S_i^+ + (1 - omega-/2) S_i^-,
//   S_i^+ = w_i [9 (e_i.u)(e_i.f) - 3 u.f],   S_i^- = 3 w_i e_i.f      (S_i of Eq. 4 = S^+ + S^-).
// Why the two prefactors: the first moment of the collision is sum e_i f_i* = j - omega- (j -
// rho u) + (1 - omega-/2) f = j + f with rho u = j + f/2 (Eq. 6), so a step adds exactly f of
// momentum for every omega-; the second moment sees (1 - omega+/2)(u f + f u), Guo's correction
// of the stress, which belongs to the even part.  BGK is the case omega- = omega+, i.e.
// Lambda = (tau - 1/2)^2.  Steady solutions of TRT depend on tau only through Lambda: with
// Lambda = 3/16 a halfway bounce-back wall sits exactly half way for every tau and a parabolic
// profile is reproduced exactly; Lambda = 1/4 is the stability optimum.
enum class Relaxation { bgk, trt };

struct Collision {
  Relaxation relaxation = Relaxation::bgk;
  double magic = 3.0 / 16.0;  // Lambda, used by trt only; must be > 0

  // tau- for a given tau (BGK: tau itself).
  double tau_minus(double tau) const {
    return relaxation == Relaxation::bgk ? tau : 0.5 + magic / (tau - 0.5);
  }
  // The product (tau - 1/2)(tau- - 1/2) that sets the wall slip: Lambda for TRT, (tau - 1/2)^2
  // for BGK.
  double effective_magic(double tau) const {
    return relaxation == Relaxation::trt ? magic : (tau - 0.5) * (tau - 0.5);
  }
};

enum class StepKernel {
  fused,      // hand-unrolled collide-and-stream sweep, OpenMP over rows
  reference,  // generic q-loop: moments, collide, stream, boundaries as separate passes
  in_place    // the fused sweep on one buffer (AA pattern, see above): half the memory
};
// "fused", "reference", "in_place": the names of fluid.collision.
const char* kernel_name(StepKernel k);

// First node that failed the health check, in row-major order.
struct HealthIssue {
  int x = 0;
  int y = 0;
  double value = 0.0;  // the density found there (NaN if any population was NaN)
  std::string what;    // "NaN" or "density out of range"
};

class Lattice {
 public:
  // Throws std::invalid_argument if tau <= 1/2, the grid is empty, the periodic sides do not
  // match the grid's periodic flags on both sides of an axis, or a TRT magic parameter is not > 0.
  Lattice(const Grid& grid, double tau, const BoundarySpec& sides, const Collision& collision = {});
  // Copies are deep (populations, force field, boundary data).
  Lattice(const Lattice& other);
  Lattice& operator=(const Lattice& other);
  Lattice(Lattice&&) noexcept = default;
  Lattice& operator=(Lattice&&) noexcept = default;

  const Grid& grid() const { return grid_; }
  double tau() const { return tau_; }
  const Collision& collision() const { return collision_; }
  double tau_minus() const { return 1.0 / omega_minus_; }
  std::size_t cells() const { return cells_; }
  const BoundarySpec& sides() const { return sides_; }

  // The one indexing function of the population arrays: structure of arrays, f[q * cells + cell].
  std::size_t pop_index(int q, std::size_t cell) const {
    return static_cast<std::size_t>(q) * cells_ + cell;
  }
  // f_q at node (x, y) of the current state, in either layout of the in-place kernel.
  double population(int q, int x, int y) const { return cur_[slot(q, x, y)]; }
  void set_population(int q, int x, int y, double v) { cur_[slot(q, x, y)] = v; }
  // True between the two steps of an in-place pair (the swapped layout, see above).
  bool swapped() const { return swapped_; }
  // Row pointers for sweeps along row y: f_q(x, y) = src[q][x] for x in the returned [lo, hi]
  // (the whole row in the natural layout; the inside 1 .. nx-2 of an inside row in the swapped
  // one, empty on its edge rows); population() gives the nodes outside that range.
  std::pair<int, int> row_sources(int y, const double* src[d2q9::Q]) const;

  // Equilibrium (Eq. 3) everywhere from rho(x, y) and u(x, y), evaluated at node (x, y).
  // No half-force shift is applied: the state is exactly f^eq(rho, u).
  void initialise_equilibrium(const std::function<double(int, int)>& rho,
                              const std::function<Vec2(int, int)>& u);
  // Same from row-major arrays of grid().cells() entries.
  void initialise_equilibrium(const std::vector<double>& rho, const std::vector<double>& ux,
                              const std::vector<double>& uy);
  void initialise_uniform(double rho, double ux, double uy);

  // Velocity prescribed on a velocity_inlet side, one value per boundary node along the side
  // (ny values on left/right, indexed by y; nx on bottom/top, indexed by x), in lattice units.
  // Defaults to zero, which makes the side a wall.
  void set_inlet_velocity(Side side, const std::vector<double>& ux, const std::vector<double>& uy);
  // Same from a function of the node's lattice coordinate along the side (y + 1/2 or x + 1/2).
  void set_inlet_velocity(Side side, const std::function<Vec2(double)>& u_of_s);
  // Density prescribed on a pressure_outlet side (default 1).
  void set_outlet_density(Side side, double rho);

  // Eulerian force density (lattice units), the f of METHOD.md §1, Eqs. 4-6.
  //
  // The field is zero after construction and after clear_force_density().  Callers (the immersed
  // boundary) add into it each step with add_force_density() and clear it after the step.  The
  // lattice tracks, per row, the x-range that has been written, so the step applies the forcing
  // terms only there and clearing costs only the touched ranges.  The uniform body force density
  // is added on top of the field at every node; while it is non-zero the whole lattice is forced.
  //
  // What a step does with the total force density f at a node (METHOD.md §1 stages 1-4):
  //   u = (sum_i e_i f_i + f/2) / rho; f_i+ = f_i - (f_i - f_i^eq(rho, u)) / tau;
  //   f_i++ = f_i+ + (1 - 1/(2 tau)) w_i [3 (e_i - u) + 9 (e_i . u) e_i] . f; stream f_i++
  // (BGK; TRT relaxes and forces the two parts of each pair at their own rates, see Collision).
  // The momentum sum_i e_i f_i therefore grows by exactly f per step (one delta_t).
  void clear_force_density();
  void add_force_density(int x, int y, double fx, double fy);
  // The same for the count nodes (x0 + i, y), i < count, of one row, from fx[i] and fy[i]: the
  // marked range grows to the first and last node whose force is not zero, as if only those had
  // been added (x0 >= 0, x0 + count <= nx).
  void add_force_density_run(int y, int x0, int count, const double* fx, const double* fy);
  double force_density_x(int x, int y) const { return fx_[grid_.index(x, y)]; }
  double force_density_y(int x, int y) const { return fy_[grid_.index(x, y)]; }
  void set_body_force_density(double fx, double fy);
  Vec2 body_force_density() const { return Vec2(body_x_, body_y_); }

  // Leaving in_place in the swapped layout first puts the populations back in the natural one.
  void set_kernel(StepKernel k);
  StepKernel kernel() const { return kernel_; }
  // One time step with the selected kernel.  Threads: the caller's omp_set_num_threads().
  void step();
  void step_fused();
  void step_reference();
  void step_in_place();

  // Moments of the current (pre-collision) state.
  double density(int x, int y) const;
  // Physical velocity u = (sum_i e_i f_i + f/2) / rho (Eq. 6), f = field + body force density.
  Vec2 velocity(int x, int y) const;
  // Unforced velocity u^nof = sum_i e_i f_i / rho (METHOD.md §2 step 1).
  Vec2 unforced_velocity(int x, int y) const;
  // Row-major fields of grid().cells() entries; velocity is the physical one.
  void density_field(std::vector<double>& rho) const;
  void velocity_field(std::vector<double>& ux, std::vector<double>& uy) const;
  double total_mass() const;
  // Sum over nodes of rho u with the half-force shift (physical momentum).
  Vec2 total_momentum() const;
  // Sum over nodes of sum_i e_i f_i (no force term).
  Vec2 total_unforced_momentum() const;
  // Momentum the fluid gave the sides of kind wall in the last step: a link leaving node x through
  // a wall at rest carries e_i f*_i out and brings -e_i f*_i back (halfway bounce-back puts f*_i
  // into f_i'(x)), so each such link counts 2 e_i f_i'(x) of the current state.  Inlets and
  // outlets exchange momentum too; they are not counted.  With F the force density applied in
  // the step, total_unforced_momentum() grows by sum F minus this (tests/lbm/boundary_test.cpp).
  Vec2 wall_momentum_transfer() const;

  // First node, row-major, whose density is NaN or outside [rho_min, rho_max]; nullopt if none.
  std::optional<HealthIssue> check_health(double rho_min, double rho_max) const;

  // Checkpoint (solver/core/archive.hpp): the current populations as stored, with their layout,
  // the force density field within its per-row forced ranges, the body force, inlet velocities,
  // outlet densities and the step kernel.  The second buffer of the two-lattice kernels is not
  // state: a step writes every entry of it.  load()
  // throws ArchiveError, leaving the lattice unchanged, unless grid, tau, collision and sides match.
  void save(Archive& out) const;
  void load(Reader& in);

 private:
  struct FreeDeleter {
    void operator()(double* p) const;
  };
  using Buffer = std::unique_ptr<double[], FreeDeleter>;

  struct Moments {
    double rho, ux, uy;
  };

  static Buffer allocate(std::size_t n);
  // Index in cur_ of f_q at (x, y): slot q of the node in the natural layout; in the swapped one,
  // slot q' of the node x - e_q it comes from, or slot q of its own node where that link enters
  // through a side.
  std::size_t slot(int q, int x, int y) const {
    const std::size_t c = grid_.index(x, y);
    if (!swapped_) return pop_index(q, c);
    if (x > 0 && y > 0 && x < grid_.nx - 1 && y < grid_.ny - 1)
      return pop_index(d2q9::opposite[q], static_cast<std::size_t>(static_cast<std::ptrdiff_t>(c) - d2q9::ex[q] -
                                                                   std::ptrdiff_t{d2q9::ey[q]} * grid_.nx));
    return edge_slot(q, x, y);
  }
  std::size_t edge_slot(int q, int x, int y) const;
  // The second buffer, allocated by the first two-lattice step.
  double* second_buffer();
  // Puts the populations back in the natural layout (pairs of slots swapped in place).
  void normalise();
  // The nine populations of node (x, y) of the current state.
  void gather(int x, int y, double f[d2q9::Q]) const;
  Moments moments_of(int x, int y) const;
  // Moments of `cell` from the natural layout f, or from its nine populations n.
  Moments moments_at(const double* f, std::size_t cell) const;
  Moments moments_from(const double n[d2q9::Q], std::size_t cell) const;
  void collide_node(const double* fin, double fx, double fy, double* fout, Moments& m) const;
  double total_fx(std::size_t cell) const { return fx_[cell] + body_x_; }
  double total_fy(std::size_t cell) const { return fy_[cell] + body_y_; }
  void mark_forced(int x, int y);
  // Post-collision value `post` of direction q at boundary node (x, y) leaves the domain: write
  // what comes back into the node's opposite direction in `out` (the link rules in the header).
  // `in`: the pre-step populations in the natural layout, from which a pressure outlet takes the
  // moments of the node's inward neighbour; nullptr in an in-place step, which has them in
  // outlet_inner_.
  void reflect(const double* in, double* out, int q, double post, int x, int y,
               const Moments& m) const;
  // The cell that direction q of node (x, y) streams to, after periodic wrapping; nullopt if the
  // link leaves the domain.
  std::optional<std::size_t> neighbour(int q, int x, int y) const;
  // The side through which direction q of node (x, y) leaves the domain (a corner link: the
  // side of higher rank, see above); nullopt if it stays inside after periodic wrapping.
  std::optional<Side> leaving_side(int q, int x, int y) const;
  void collide_stream_node(const double* in, double* out, int x, int y) const;
  // The in-place step of one node with a link through an inlet or an outlet: reads in the layout
  // swapped_ says, writes in the other; an outlet's inner moments come from outlet_inner_.
  void in_place_node(double* a, int x, int y) const;
  // Before an in-place sweep: the inner moments of every node with a link through an outlet.
  void prepare_outlets();
  // Destinations of the fused sweep (plan_streams(), at construction): for each row and each of
  // its node classes (x = 0, the inside x = 1 .. nx-2, x = nx-1), the offsets o_q such that
  // f_q of node x lands at out[o_q + x]; a link through a wall lands in the opposite direction
  // of its own node.  no_plan in o_0: a link of that class leaves through an inlet or outlet
  // and the node takes collide_stream_node(), which applies those rules.
  static constexpr std::size_t no_plan = ~std::size_t{0};
  void plan_streams();
  enum class Sweep { two_lattice, in_place_natural, in_place_swapped };
  void fused_row(const double* in, double* out, int y, Sweep how) const;

  Grid grid_;
  double tau_;
  Collision collision_;
  double omega_;        // 1/tau: every population (BGK), the symmetric parts (TRT)
  double omega_minus_;  // 1/tau-: the antisymmetric parts (TRT); omega_ for BGK
  BoundarySpec sides_;
  std::size_t cells_;
  StepKernel kernel_ = StepKernel::in_place;

  Buffer cur_;
  Buffer next_;          // two-lattice kernels only; null until their first step
  bool swapped_ = false;  // in_place: the populations are in the swapped layout
  // Per pressure-outlet side and boundary node along it (as inlet_ux_): the pre-step moments of
  // the node's inward neighbour, which an in-place sweep may overwrite before the node reads them.
  std::vector<Moments> outlet_inner_[4];

  std::vector<double> fx_;
  std::vector<double> fy_;
  // Per-row x-range [lo, hi] that add_force_density() has touched; lo > hi when none.
  std::vector<int> forced_lo_;
  std::vector<int> forced_hi_;
  std::vector<std::size_t> stream_plan_;  // 3 ny Q offsets, see plan_streams()
  // Sources of the in-place step from the swapped layout, by the same row and class as
  // stream_plan_: f_q of node x is read at a[entry + x].
  std::vector<std::size_t> gather_plan_;
  double body_x_ = 0.0;
  double body_y_ = 0.0;

  // Inlet velocity per side and boundary node; outlet density per side.
  std::vector<double> inlet_ux_[4];
  std::vector<double> inlet_uy_[4];
  double outlet_rho_[4] = {1.0, 1.0, 1.0, 1.0};
};

}  // namespace ibdem::lbm
