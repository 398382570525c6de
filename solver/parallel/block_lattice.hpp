#pragma once
// One process's block of a lattice cut into blocks (decomposition.hpp), stepped so that its own
// nodes take exactly the values the whole lattice would give them, bit for bit.
//
// The block is a lattice of its own: its nodes plus `halo` = 2 layers of each neighbour's nodes
// (the halo) on every side where the cut has a neighbour (on a periodic axis cut into blocks,
// both sides: the last block borders the first).  On those sides the block's lattice has walls,
// which only the outermost halo layer meets; its other sides are the whole lattice's.  An axis
// that is not cut keeps its sides, periodic or not.
//
// Why two layers and an exchange every second step.  A step computes each node from its own
// populations and its neighbours' (a push: node x sends f*_q to x + e_q; the in-place step's
// second half also gathers from x - e_q and scatters to x + e_q).  A node whose state is right
// and whose neighbours' states are right ends the step right; a halo node next to the block's
// fake wall ends it wrong.  So after an exchange (every node of the halo right) the outer layer
// goes wrong in the first step and the inner layer in the second, while the block's own nodes
// stay right through both.  Exchanging every second step, always before an even step (the
// in-place kernel's natural layout, where a node's Q slots are its own populations), therefore
// gives the block's own nodes the whole lattice's values, for every kernel, with one exchange
// per two steps.  Collision is local, so the threads of a step do not change it either.
//
// The exchange sends, axis by axis (x, then y, then z), the two layers next to each side to the
// neighbour there, over the block's whole extent of the other axes, halo included: the corners
// and edges of the halo arrive with the second and third axis from the neighbour across them.
//
// The block's force density is the whole lattice's (the uniform body force); a force field
// (immersed bodies) is not carried across blocks yet.

#include <array>
#include <cstddef>
#include <vector>

#include "solver/core/grid.hpp"
#include "solver/lbm/lattice.hpp"
#include "solver/parallel/communicator.hpp"
#include "solver/parallel/decomposition.hpp"

namespace ibdem::parallel {

template <class L>
class BlockLattice {
 public:
  static constexpr int D = L::D;
  static constexpr int Q = L::Q;

  // The block of `rank` of `d`, with the state of `whole` (a lattice in the natural layout, the
  // same on every rank): populations, body force, kernel, inlet velocities and outlet densities.
  BlockLattice(const L& whole, const Decomposition& d, int rank);

  const L& block() const { return block_; }
  const Decomposition& decomposition() const { return d_; }
  // Layers of halo below and above the block's own nodes along each axis, and the first own node.
  const std::array<int, 3>& halo_below() const { return below_; }
  const std::array<int, 3>& halo_above() const { return above_; }
  const std::array<int, 3>& origin() const { return origin_; }
  int rank() const { return rank_; }
  // The own nodes along `axis`: [origin()[axis], origin()[axis] + extent(axis)).
  int extent(int axis) const { return d_.extent(axis, coords_[axis]); }
  long steps() const { return steps_; }

  // One step of the whole lattice: the halo exchange if it is due (every second step), then the
  // block's step.  Collective: every rank steps together.
  void step();
  // Every block's own nodes into `whole` on rank 0, in the layout of the blocks (collective; the
  // other ranks only send).  `whole`: the lattice the blocks were made from.
  void gather(L& whole) const;
  // The same for the nodes of the box [lo, hi) of the whole lattice only; the rest of `whole` on
  // rank 0 keeps what it held (for observers that read near a body at every step).
  void gather(L& whole, const std::array<int, 3>& lo, const std::array<int, 3>& hi) const;
  // The inlet profiles and outlet densities of the sides the block shares with `whole`, from
  // whole's (the constructor's; again after they change, as in an inflow ramp).
  void copy_boundary_values(const L& whole);
  // The block's force density field (halo included) from `whole`'s, which every rank holds (the
  // immersed boundary's force, solver/coupling), with the whole lattice's forced ranges.
  void copy_force_field(const L& whole);
  // True if node (x, y, z) of the whole lattice is one of this block's own nodes.
  bool owns(int x, int y, int z = 0) const;
  // The block's lattice coordinate of a node of the whole lattice (halo included; wrapped on a
  // periodic axis), or -1 along an axis where the block does not hold it.
  int local_coordinate(int axis, int whole) const;
  // Node (x, y, z) of the block's lattice in the whole lattice (wrapped on periodic axes).
  std::array<int, 3> whole_node(int x, int y, int z) const;

  // Wall time of this rank in each part [s], accumulated since construction: the halo exchange
  // (packing, messages in flight, unpacking), the block's steps, the gathers.
  struct Timings {
    double exchange = 0.0, step = 0.0, gather = 0.0;
    // Of the exchange, the wait for the last cut axis's messages after the rows without its
    // halo were stepped (with overlap; the whole exchange is waited for without).
    double halo_wait = 0.0;
    double step_total = 0.0;  // exchange and step
    long exchanges = 0, gathers = 0;
  };
  // Steps the rows without the last cut axis's halo while its messages are in flight (default);
  // false: every exchange completes before the step (for measuring what the overlap saves).
  void set_overlap(bool on) { overlap_ = on; }
  const Timings& timings() const { return timings_; }

  // Values sent and messages per halo exchange, this rank (both directions of each cut side).
  std::size_t halo_values() const { return halo_values_; }
  int halo_messages() const { return halo_messages_; }

 private:
  // A box of the block's nodes: [lo[a], hi[a]) along each axis.
  struct Box {
    std::array<int, 3> lo{0, 0, 0}, hi{1, 1, 1};
    std::size_t nodes() const;
    Box intersection(const Box& o) const;
  };
  // The halo of the cut axes below `axes`, each complete before the next.
  void exchange(int axes);
  // The halo slabs of axis a: posted (receives, then the packed sends), and unpacked.
  void post_axis(int a, Exchange& ex);
  void unpack_axis(int a);
  // The halo box of side s (0 low, 1 high) of axis a: the layers received into, or sent from.
  Box halo_box(int a, int s, bool into) const;
  void gather_into(L& whole, const Box& region) const;
  void pack(const Box& b, std::vector<double>& out) const;
  void unpack(const Box& b, const std::vector<double>& in);
  // The own nodes of block `r`, in the whole lattice's coordinates.
  Box own_nodes(int r) const;

  Decomposition d_;
  std::array<int, 3> whole_size_{1, 1, 1};
  int rank_;
  std::array<int, 3> coords_{};
  std::array<int, 3> below_{0, 0, 0}, above_{0, 0, 0}, origin_{0, 0, 0};
  std::array<int, 3> low_rank_{-1, -1, -1}, high_rank_{-1, -1, -1};  // neighbours, -1 if none
  L block_;
  long steps_ = 0;
  bool overlap_ = true;
  // Parts of the rows stepped while the halo is in flight, with a test of the messages between
  // them (without it a large message waits for the end of the rows: Open MPI moves it only
  // inside MPI calls).
  static constexpr int progress_chunks = 16;
  mutable Timings timings_;
  std::size_t halo_values_ = 0;
  int halo_messages_ = 0;
  // Buffers of an exchange, per axis and side (low, high): what goes out, what comes in.
  std::array<std::array<std::vector<double>, 2>, 3> out_, in_;
  // Buffers of a gather, kept from one to the next (rank 0: one a rank; the others: theirs in
  // [0]): allocating them anew made each gather fault in its pages.
  mutable std::vector<std::vector<double>> gathered_{1};
};

// The lattice of the block: the whole grid's extent along uncut axes, the own nodes plus halo
// along cut ones, walls on the halo sides (exposed for tests).
Grid block_grid(const Grid& whole, const Decomposition& d, int rank, std::array<int, 3>& below,
                std::array<int, 3>& above);

extern template class BlockLattice<lbm::Lattice>;
extern template class BlockLattice<lbm::Lattice3>;

}  // namespace ibdem::parallel
