#pragma once
// The lattice Boltzmann fluid with Guo forcing in the paper's split form (METHOD.md §1, Eqs. 2-11),
// with the paper's single relaxation time (BGK) or two relaxation times (TRT, see Collision below),
// written once for a velocity set S (velocity_set.hpp): BasicLattice<D2Q9> is the plane fluid
// (Lattice), BasicLattice<D3Q19> the three-dimensional one (Lattice3).  Everything below holds for
// both; a plane lattice has z = 0 and no z sides.  Nodes are numbered x fastest, then y, then z,
// and a row is the line of nodes along x at one (y, z), numbered y + ny z (solver/core/grid.hpp).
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
//     the natural layout again.  Either step reads and writes the same Q slots per node, so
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
// A population leaving through an edge or a corner crosses two sides; the side whose kind ranks
// first in velocity_inlet > wall > pressure_outlet decides (on a tie the first axis: x, then y).  The inlet ranks first so
// that every node of a tangentially moving wall (a lid) has both diagonal links on it and their
// momentum terms cancel: no mass enters through a wall moving along itself.  An inflow profile
// that vanishes at the walls is unaffected; walls stay closed against outlets.

#include <array>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "solver/core/archive.hpp"
#include "solver/core/grid.hpp"
#include "solver/core/vec2.hpp"
#include "solver/lbm/d2q9.hpp"
#include "solver/lbm/velocity_set.hpp"

namespace ibdem::lbm {

// The sides of the box: 2a is the low side of axis a, 2a + 1 the high one (z: back, front).
enum class Side { left = 0, right = 1, bottom = 2, top = 3, back = 4, front = 5 };
enum class BoundaryKind { periodic, wall, velocity_inlet, pressure_outlet };

struct BoundarySpec {
  BoundaryKind left = BoundaryKind::wall;
  BoundaryKind right = BoundaryKind::wall;
  BoundaryKind bottom = BoundaryKind::wall;
  BoundaryKind top = BoundaryKind::wall;
  BoundaryKind back = BoundaryKind::wall;   // z = 0, three-dimensional lattices only
  BoundaryKind front = BoundaryKind::wall;  // z = nz

  // Periodic where the grid wraps, no-slip walls elsewhere.
  static BoundarySpec from_grid(const Grid& g);
  BoundaryKind of(Side s) const;
};

// "left", "right", "bottom", "top", "back", "front".
const char* side_name(Side s);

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
  fused,      // collide-and-stream sweep, OpenMP over rows (hand-unrolled for D2Q9)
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
  int z = 0;
};

// Component a of every velocity of S, zero for an axis S does not have.
template <class S>
constexpr std::array<int, S::Q> velocity_component(int a) {
  std::array<int, S::Q> c{};
  if (a < S::D)
    for (int q = 0; q < S::Q; ++q) c[q] = S::e[q][a];
  return c;
}

template <class S>
class BasicLattice {
 public:
  using Set = S;
  static constexpr int D = S::D;
  static constexpr int Q = S::Q;
  static_assert(valid_velocity_set<S>() && (D == 2 || D == 3));
  using Vec = Eigen::Matrix<double, D, 1>;

  // Throws std::invalid_argument if tau <= 1/2, the grid is empty (or, in a plane lattice, has
  // nz != 1), the periodic sides do not match the grid's periodic flags on both sides of an
  // axis, or a TRT magic parameter is not > 0.
  BasicLattice(const Grid& grid, double tau, const BoundarySpec& sides, const Collision& collision = {});
  // Copies are deep (populations, force field, boundary data).
  BasicLattice(const BasicLattice& other);
  BasicLattice& operator=(const BasicLattice& other);
  BasicLattice(BasicLattice&&) noexcept = default;
  BasicLattice& operator=(BasicLattice&&) noexcept = default;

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
  // f_q at node (x, y, z) of the current state, in either layout of the in-place kernel.
  double population(int q, int x, int y, int z = 0) const { return cur_[slot(q, x, y, z)]; }
  void set_population(int q, int x, int y, double v) { cur_[slot(q, x, y, 0)] = v; }
  void set_population(int q, int x, int y, int z, double v) { cur_[slot(q, x, y, z)] = v; }
  // True between the two steps of an in-place pair (the swapped layout, see above).
  bool swapped() const { return swapped_; }
  // The populations as stored, Q cells() entries at pop_index(q, cell), in the layout swapped()
  // says: for copying a lattice's state node by node into another lattice of the same sides
  // (the blocks of a distributed run, solver/parallel/block_lattice.hpp).  In either layout the
  // Q slots of a node are written by that node's own step (in place) or hold its own
  // populations (natural), so a node's slots copy as they are.
  const double* stored_populations() const { return cur_.get(); }
  double* stored_populations() { return cur_.get(); }
  // Declares the stored populations to be in the swapped layout (or the natural one), after
  // writing into stored_populations() the state of a lattice in that layout.  Throws
  // std::logic_error for the swapped layout unless the kernel is in_place.
  void set_stored_layout(bool swapped);
  // Row pointers for sweeps along row r (= y + ny z): f_q(x, y, z) = src[q][x] for x in the
  // returned [lo, hi] (the whole row in the natural layout; the inside 1 .. nx-2 of an inside row
  // in the swapped one, empty on rows at a y or z side); population() gives the nodes outside it.
  std::pair<int, int> row_sources(int row, const double* src[Q]) const;

  // Equilibrium (Eq. 3) everywhere from rho and u, evaluated at each node.  No half-force shift
  // is applied: the state is exactly f^eq(rho, u).
  void initialise_equilibrium(const std::function<double(int, int, int)>& rho,
                              const std::function<Vec(int, int, int)>& u);
  // The same for a plane lattice, from functions of (x, y).
  void initialise_equilibrium(const std::function<double(int, int)>& rho, const std::function<Vec2(int, int)>& u)
    requires(D == 2);
  // Same from row-major arrays of grid().cells() entries.
  void initialise_equilibrium(const std::vector<double>& rho, const std::vector<double>& ux,
                              const std::vector<double>& uy)
    requires(D == 2);
  void initialise_uniform(double rho, const Vec& u);
  void initialise_uniform(double rho, double ux, double uy)
    requires(D == 2)
  {
    initialise_uniform(rho, Vec2(ux, uy));
  }

  // Velocity prescribed on a velocity_inlet side, one value per boundary node of the side, in
  // lattice units: on a plane lattice ny values on left/right (indexed by y), nx on bottom/top
  // (by x); in three dimensions the face's nodes with the lower of the two other axes fastest
  // (left/right: y + ny z; bottom/top: x + nx z; back/front: x + nx y).  Defaults to zero, which
  // makes the side a wall.
  void set_inlet_velocity(Side side, const std::array<std::vector<double>, D>& u);
  void set_inlet_velocity(Side side, const std::vector<double>& ux, const std::vector<double>& uy)
    requires(D == 2)
  {
    set_inlet_velocity(side, std::array<std::vector<double>, 2>{ux, uy});
  }
  // Same from a function of the node's lattice coordinate along the side (y + 1/2 or x + 1/2).
  void set_inlet_velocity(Side side, const std::function<Vec2(double)>& u_of_s)
    requires(D == 2);
  // Same from a function of the node's two lattice coordinates across the face (the lower axis
  // first, as in the indexing above).
  void set_inlet_velocity(Side side, const std::function<Vec(double, double)>& u_of_st)
    requires(D == 3);
  // Density prescribed on a pressure_outlet side (default 1).
  void set_outlet_density(Side side, double rho);
  // What set_inlet_velocity() and set_outlet_density() set, in the same order (zeros and 1 on
  // the sides where nothing was set).
  const std::array<std::vector<double>, D>& inlet_velocity(Side side) const {
    return inlet_u_[static_cast<int>(side)];
  }
  double outlet_density(Side side) const { return outlet_rho_[static_cast<int>(side)]; }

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
  void add_force_density(int x, int y, int z, const Vec& f);
  void add_force_density(int x, int y, double fx, double fy)
    requires(D == 2)
  {
    add_force_density(x, y, 0, Vec2(fx, fy));
  }
  // The same for the count nodes (x0 + i) of row r, i < count, from f[a][i]: the marked range
  // grows to the first and last node whose force is not zero, as if only those had been added
  // (x0 >= 0, x0 + count <= nx).
  void add_force_density_run(int row, int x0, int count, const std::array<const double*, D>& f);
  void add_force_density_run(int y, int x0, int count, const double* fx, const double* fy)
    requires(D == 2)
  {
    add_force_density_run(y, x0, count, std::array<const double*, 2>{fx, fy});
  }
  // The x-range [lo, hi] of row r that the force field covers (lo > hi: none); add_force_density()
  // puts its node into it, zero or not (a block of a distributed run copies the whole lattice's
  // field and ranges, so that its nodes take the same forced or unforced path of the step).
  std::pair<int, int> forced_range(int row) const { return {forced_lo_[row], forced_hi_[row]}; }
  // Component a of the force density field, grid().cells() entries in node order.
  const double* force_density_data(int a) const { return force_[a].data(); }
  // Adds f[a][i] to the count nodes (x0 + i) of row r and marks all of them forced, zeros too.
  void add_force_density_span(int row, int x0, int count, const std::array<const double*, D>& f);
  // Component a of the force density field at a node.
  double force_density(int a, int x, int y, int z = 0) const { return force_[a][grid_.index(x, y, z)]; }
  double force_density_x(int x, int y) const { return force_[0][grid_.index(x, y)]; }
  double force_density_y(int x, int y) const { return force_[1][grid_.index(x, y)]; }
  void set_body_force_density(const Vec& f) { body_ = f; }
  void set_body_force_density(double fx, double fy)
    requires(D == 2)
  {
    body_ = Vec2(fx, fy);
  }
  Vec body_force_density() const { return body_; }

  // Leaving in_place in the swapped layout first puts the populations back in the natural one.
  void set_kernel(StepKernel k);
  StepKernel kernel() const { return kernel_; }
  // One time step with the selected kernel.  Threads: the caller's omp_set_num_threads().
  void step();
  void step_fused();
  void step_reference();
  void step_in_place();
  // One step in two parts: first the rows at y in [y0, y1) and z in [z0, z1), then between(),
  // then every other row, then what ends a step (the buffer swap, the layout).  The rows of a
  // step are independent (in place a node reads and writes its own Q slots; on two lattices each
  // destination slot is written by one node), so the order changes no bit, and between() may
  // write the state of the other rows (a distributed run's halo arriving while the first rows
  // are stepped, solver/parallel/block_lattice.hpp).  The reference kernel, and a lattice with a
  // pressure outlet (whose inner moments are taken before the first rows), run between() first
  // and then the whole step.  progress(), if set, runs between `chunks` equal parts of the first
  // rows (MPI moves a large message only inside its calls: a test of the messages in flight).
  void step_split(int y0, int y1, int z0, int z1, const std::function<void()>& between,
                  const std::function<void()>& progress = {}, int chunks = 1);

  // Moments of the current (pre-collision) state.
  double density(int x, int y, int z = 0) const;
  // Physical velocity u = (sum_i e_i f_i + f/2) / rho (Eq. 6), f = field + body force density.
  Vec velocity(int x, int y, int z = 0) const;
  // Unforced velocity u^nof = sum_i e_i f_i / rho (METHOD.md §2 step 1).
  Vec unforced_velocity(int x, int y, int z = 0) const;
  // Row-major fields of grid().cells() entries; velocity is the physical one.
  void density_field(std::vector<double>& rho) const;
  void velocity_field(std::array<std::vector<double>, D>& u) const;
  void velocity_field(std::vector<double>& ux, std::vector<double>& uy) const
    requires(D == 2);
  double total_mass() const;
  // Sum over nodes of rho u with the half-force shift (physical momentum).
  Vec total_momentum() const;
  // Sum over nodes of sum_i e_i f_i (no force term).
  Vec total_unforced_momentum() const;
  // Momentum the fluid gave the sides of kind wall in the last step: a link leaving node x through
  // a wall at rest carries e_i f*_i out and brings -e_i f*_i back (halfway bounce-back puts f*_i
  // into f_i'(x)), so each such link counts 2 e_i f_i'(x) of the current state.  Inlets and
  // outlets exchange momentum too; they are not counted.  With F the force density applied in
  // the step, total_unforced_momentum() grows by sum F minus this (tests/lbm/boundary_test.cpp).
  Vec wall_momentum_transfer() const;

  // First node, row-major, whose density is NaN or outside [rho_min, rho_max]; nullopt if none.
  std::optional<HealthIssue> check_health(double rho_min, double rho_max) const;

  // Checkpoint (solver/core/archive.hpp): the current populations as stored, with their layout,
  // the force density field within its per-row forced ranges, the body force, inlet velocities,
  // outlet densities and the step kernel.  The second buffer of the two-lattice kernels is not
  // state: a step writes every entry of it.  A plane lattice writes section "lbm.Lattice", a
  // three-dimensional one "lbm.Lattice3", so that neither loads the other's.  load()
  // throws ArchiveError, leaving the lattice unchanged, unless grid, tau, collision and sides match.
  void save(Archive& out) const;
  void load(Reader& in);

 private:
  // The grid, tau, collision and sides of a checkpoint against this lattice's (load()).
  void check_saved_setup(Reader& in) const;
  struct FreeDeleter {
    void operator()(double* p) const;
  };
  using Buffer = std::unique_ptr<double[], FreeDeleter>;

  struct Moments {
    double rho;
    std::array<double, D> u;
  };
  using Node = std::array<int, 3>;  // (x, y, z); z = 0 on a plane lattice

  // e_q's components as arrays, z zero on a plane lattice.
  static constexpr std::array<int, Q> ex = velocity_component<S>(0), ey = velocity_component<S>(1),
                                      ez = velocity_component<S>(2);
  static constexpr std::array<double, Q> w = S::w;
  static constexpr std::array<int, Q> opposite = S::opposite;
  // e_q . v for a vector of D components.
  static double dot_e(int q, const double* v) {
    if constexpr (D == 2) return ex[q] * v[0] + ey[q] * v[1];
    else return ex[q] * v[0] + ey[q] * v[1] + ez[q] * v[2];
  }

  static Buffer allocate(std::size_t n);
  int nsides() const { return 2 * D; }
  // Index in cur_ of f_q at (x, y, z): slot q of the node in the natural layout; in the swapped
  // one, slot q' of the node x - e_q it comes from, or slot q of its own node where that link
  // enters through a side.
  std::size_t slot(int q, int x, int y, int z) const {
    const std::size_t c = grid_.index(x, y, z);
    if (!swapped_) return pop_index(q, c);
    bool inside = x > 0 && y > 0 && x < grid_.nx - 1 && y < grid_.ny - 1;
    if constexpr (D == 3) inside = inside && z > 0 && z < grid_.nz - 1;
    if (inside) {
      std::ptrdiff_t shift = ex[q] + std::ptrdiff_t{ey[q]} * grid_.nx;
      if constexpr (D == 3) shift += std::ptrdiff_t{ez[q]} * grid_.nx * grid_.ny;
      return pop_index(opposite[q], static_cast<std::size_t>(static_cast<std::ptrdiff_t>(c) - shift));
    }
    return edge_slot(q, x, y, z);
  }
  std::size_t edge_slot(int q, int x, int y, int z) const;
  // The face index of a boundary node on a side.
  std::size_t face_index(int side, int x, int y, int z) const;
  std::size_t face_size(int side) const;
  // Boundary node i of a side, in the face order of face_index().
  Node face_node(int side, std::size_t i) const;
  // The second buffer, allocated by the first two-lattice step.
  double* second_buffer();
  // Puts the populations back in the natural layout (pairs of slots swapped in place).
  void normalise();
  // The Q populations of node (x, y, z) of the current state.
  void gather(int x, int y, int z, double f[Q]) const;
  Moments moments_of(int x, int y, int z) const;
  // Moments of `cell` from the natural layout f, or from its Q populations n.
  Moments moments_at(const double* f, std::size_t cell) const;
  Moments moments_from(const double n[Q], std::size_t cell) const;
  void collide_node(const double* fin, const double* force, double* fout, Moments& m) const;
  double total_force(int a, std::size_t cell) const { return force_[a][cell] + body_[a]; }
  void total_force(std::size_t cell, double* f) const {
    for (int a = 0; a < D; ++a) f[a] = total_force(a, cell);
  }
  void mark_forced(int x, int row);
  // f[a][i] added to the field at the count nodes (x0 + i) of row r; no range marked.
  void add_to_force_field(int row, int x0, int count, const std::array<const double*, D>& f);
  // Post-collision value `post` of direction q at boundary node (x, y, z) leaves the domain:
  // write what comes back into the node's opposite direction in `out` (the link rules in the
  // header).  `in`: the pre-step populations in the natural layout, from which a pressure outlet
  // takes the moments of the node's inward neighbour; nullptr in an in-place step, which has
  // them in outlet_inner_.
  void reflect(const double* in, double* out, int q, double post, int x, int y, int z,
               const Moments& m) const;
  // The cell that direction q of node (x, y, z) streams to, after periodic wrapping; nullopt if
  // the link leaves the domain.
  std::optional<std::size_t> neighbour(int q, int x, int y, int z) const;
  // The side through which direction q of node (x, y, z) leaves the domain (an edge or corner
  // link: the side of higher rank, see above); nullopt if it stays inside after periodic wrapping.
  std::optional<Side> leaving_side(int q, int x, int y, int z) const;
  void collide_stream_node(const double* in, double* out, int x, int y, int z) const;
  // The in-place step of one node with a link through an inlet or an outlet: reads in the layout
  // swapped_ says, writes in the other; an outlet's inner moments come from outlet_inner_.
  void in_place_node(double* a, int x, int y, int z) const;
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
  void fused_row(const double* in, double* out, int row, Sweep how) const;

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
  // Per pressure-outlet side and boundary node of it (as inlet_u_): the pre-step moments of
  // the node's inward neighbour, which an in-place sweep may overwrite before the node reads them.
  std::vector<Moments> outlet_inner_[2 * D];

  std::array<std::vector<double>, D> force_;
  // Per-row x-range [lo, hi] that add_force_density() has touched; lo > hi when none.
  std::vector<int> forced_lo_;
  std::vector<int> forced_hi_;
  std::vector<std::size_t> stream_plan_;  // 3 rows Q offsets, see plan_streams()
  // Sources of the in-place step from the swapped layout, by the same row and class as
  // stream_plan_: f_q of node x is read at a[entry + x].
  std::vector<std::size_t> gather_plan_;
  Vec body_ = Vec::Zero();

  // Inlet velocity per side, component and boundary node; outlet density per side.
  std::array<std::vector<double>, D> inlet_u_[2 * D];
  double outlet_rho_[2 * D];
};

extern template class BasicLattice<D2Q9>;
extern template class BasicLattice<D3Q19>;

using Lattice = BasicLattice<D2Q9>;
using Lattice3 = BasicLattice<D3Q19>;

}  // namespace ibdem::lbm
