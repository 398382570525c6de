// Fused collide-and-stream sweep (METHOD.md §1 stages 2-4 in one pass), the run-time hot spot,
// for both collision operators (BGK, TRT: lattice.hpp, Collision) and every velocity set.
//
// Push scheme on the structure-of-arrays layout: a node's Q pre-collision populations are
// read from Q contiguous arrays and its post-collision values written to the neighbours,
// which along a row are again Q contiguous arrays shifted by e_x.  Every node runs the same
// branch-free vectorised loop; only the destination pointers differ.  Along the inside of a row
// (x = 1 .. nx-2) they are one shifted set for the whole row; the two end nodes get their own.
// A link that leaves through a wall lands in the opposite direction of its own node (halfway
// bounce-back), which is again just a destination.  Nodes with a link through an inlet or an
// outlet take the generic per-node path (collide_stream_node), which applies those rules.
//
// The collision of a run of nodes is written once for any velocity set (collide_run below, its
// direction loops unrolled at compile time); D2Q9 has a hand-unrolled specialisation of it
// (collide_nodes), which groups the nine directions by their projections and is faster.

#include <algorithm>
#include <type_traits>
#include <utility>

#include "solver/lbm/lattice.hpp"

namespace ibdem::lbm {

namespace {

// Source and destination row pointers of the Q directions of a velocity set: s[q][x] is f_q at
// node x of the row; d[q][x] is where f_q of that node lands, x + e_q.
template <int Q>
struct RowStreams {
  const double* s[Q];
  double* d[Q];
};

// Rates of one collision (lattice.hpp, Collision).  BGK uses omega for every population; TRT
// uses the same numbers for the symmetric parts and the *_minus ones for the antisymmetric parts.
struct Rates {
  double omega;
  double keep;           // 1 - omega
  double ow0, ow1, ow5;  // omega w_i for rest, axis and diagonal directions
  double gw0, gw1, gw5;  // 3 (1 - omega/2) w_i: the Guo prefactor of Eq. 4 times the 3 of 3 (e_i - u)
  double half;           // omega/2: relaxation of the pair sum f_i + f_i' (TRT)
  double half_minus;     // omega-/2: relaxation of the pair difference f_i - f_i' (TRT)
  double sw1, sw5;       // 3 omega- w_i: the antisymmetric equilibrium 3 w_i rho (e_i.u) relaxed
  double mw1, mw5;       // 3 (1 - omega-/2) w_i: the antisymmetric Guo source 3 w_i e_i.f weighted
};

Rates rates(double omega, double omega_minus) {
  const double g = 3.0 * (1.0 - 0.5 * omega);
  const double gm = 3.0 * (1.0 - 0.5 * omega_minus);
  return {omega,
          1.0 - omega,
          omega * d2q9::w[0],
          omega * d2q9::w[1],
          omega * d2q9::w[5],
          g * d2q9::w[0],
          g * d2q9::w[1],
          g * d2q9::w[5],
          0.5 * omega,
          0.5 * omega_minus,
          3.0 * omega_minus * d2q9::w[1],
          3.0 * omega_minus * d2q9::w[5],
          gm * d2q9::w[1],
          gm * d2q9::w[5]};
}

// The nine populations of one node, in the d2q9.hpp ordering.
struct Populations {
  double f0, f1, f2, f3, f4, f5, f6, f7, f8;
};

// What the collisions of one node share: density, velocity and force (with their projections on
// the diagonals, d = e_5, a = e_6), the even equilibrium f_i^eq / (w_i rho) = b_i +- 3 e_i.u
// (Eq. 3), omega w_i rho, and the even Guo term g_i = 3 (e_i.u)(e_i.f) - u.f (Eq. 4).
struct NodeMoments {
  double rho, ux, uy, ud, ua;
  double Fx, Fy, Fd, Fa;
  double base, bx, by, bd, ba;
  double r0, r1, r5;
  double uF, gx, gy, gd, ga;
};

// Moments of a node with the force density (Fx, Fy) (zero and unused unless Forced).
template <bool Forced>
[[gnu::always_inline]] inline NodeMoments node_moments(const Populations& f, double Fx, double Fy,
                                                       const Rates& k) {
  const auto [f0, f1, f2, f3, f4, f5, f6, f7, f8] = f;
  NodeMoments m;
  m.rho = f0 + f1 + f2 + f3 + f4 + f5 + f6 + f7 + f8;
  const double inv_rho = 1.0 / m.rho;
  double jx = f1 - f3 + f5 - f6 - f7 + f8;
  double jy = f2 - f4 + f5 + f6 - f7 - f8;
  if constexpr (Forced) {
    jx += 0.5 * Fx;  // Stage 1 (Eq. 8): rho u = sum e_i f_i + f/2
    jy += 0.5 * Fy;
  }
  m.Fx = Fx, m.Fy = Fy;
  m.ux = jx * inv_rho;
  m.uy = jy * inv_rho;
  m.ud = m.ux + m.uy;  // e_5 . u = -e_7 . u
  m.ua = m.uy - m.ux;  // e_6 . u = -e_8 . u
  m.Fd = Fx + Fy;      // e_5 . f
  m.Fa = Fy - Fx;      // e_6 . f
  // f_i^eq / (w_i rho) = base + 4.5 (e_i.u)^2 +- 3 |e_i.u|, Eq. 3
  m.base = 1.0 - 1.5 * (m.ux * m.ux + m.uy * m.uy);
  m.bx = m.base + 4.5 * m.ux * m.ux;
  m.by = m.base + 4.5 * m.uy * m.uy;
  m.bd = m.base + 4.5 * m.ud * m.ud;
  m.ba = m.base + 4.5 * m.ua * m.ua;
  m.r0 = k.ow0 * m.rho, m.r1 = k.ow1 * m.rho, m.r5 = k.ow5 * m.rho;
  // Eq. 4 / (3 (1 - omega/2) w_i) = e_i.f - u.f + 3 (e_i.u)(e_i.f); the e_i-even part is g*
  m.uF = m.ux * Fx + m.uy * Fy;
  m.gx = 3.0 * m.ux * Fx - m.uF;
  m.gy = 3.0 * m.uy * Fy - m.uF;
  m.gd = 3.0 * m.ud * m.Fd - m.uF;
  m.ga = 3.0 * m.ua * m.Fa - m.uF;
  return m;
}

// Pointer types of a sweep: restrict-qualified between two lattices, where sources and
// destinations never overlap; plain in place, where a node reads and writes the same slots (the
// loops are vectorised by their omp simd either way: no iteration touches another's slots).
template <bool InPlace>
struct Pointers {
  using In = const double* __restrict;
  using Out = double* __restrict;
};
template <>
struct Pointers<true> {
  using In = const double*;
  using Out = double*;
};

// BGK without a force: d_i = (1 - omega) f_i + omega w_i rho (b_i +- 3 e_i.u).
[[gnu::always_inline]] inline void bgk(const Populations& f, const NodeMoments& m, const Rates& k,
                                       auto& d, int x) {
  const double keep = k.keep;
  d[0][x] = keep * f.f0 + m.r0 * m.base;
  d[1][x] = keep * f.f1 + m.r1 * (m.bx + 3.0 * m.ux);
  d[2][x] = keep * f.f2 + m.r1 * (m.by + 3.0 * m.uy);
  d[3][x] = keep * f.f3 + m.r1 * (m.bx - 3.0 * m.ux);
  d[4][x] = keep * f.f4 + m.r1 * (m.by - 3.0 * m.uy);
  d[5][x] = keep * f.f5 + m.r5 * (m.bd + 3.0 * m.ud);
  d[6][x] = keep * f.f6 + m.r5 * (m.ba + 3.0 * m.ua);
  d[7][x] = keep * f.f7 + m.r5 * (m.bd - 3.0 * m.ud);
  d[8][x] = keep * f.f8 + m.r5 * (m.ba - 3.0 * m.ua);
}

// BGK with the Guo force: the unforced line plus 3 (1 - omega/2) w_i (g_i +- e_i.f).
[[gnu::always_inline]] inline void bgk_forced(const Populations& f, const NodeMoments& m, const Rates& k,
                                              auto& d, int x) {
  const double keep = k.keep, gw0 = k.gw0, gw1 = k.gw1, gw5 = k.gw5;
  d[0][x] = keep * f.f0 + m.r0 * m.base - gw0 * m.uF;
  d[1][x] = keep * f.f1 + m.r1 * (m.bx + 3.0 * m.ux) + gw1 * (m.gx + m.Fx);
  d[2][x] = keep * f.f2 + m.r1 * (m.by + 3.0 * m.uy) + gw1 * (m.gy + m.Fy);
  d[3][x] = keep * f.f3 + m.r1 * (m.bx - 3.0 * m.ux) + gw1 * (m.gx - m.Fx);
  d[4][x] = keep * f.f4 + m.r1 * (m.by - 3.0 * m.uy) + gw1 * (m.gy - m.Fy);
  d[5][x] = keep * f.f5 + m.r5 * (m.bd + 3.0 * m.ud) + gw5 * (m.gd + m.Fd);
  d[6][x] = keep * f.f6 + m.r5 * (m.ba + 3.0 * m.ua) + gw5 * (m.ga + m.Fa);
  d[7][x] = keep * f.f7 + m.r5 * (m.bd - 3.0 * m.ud) + gw5 * (m.gd - m.Fd);
  d[8][x] = keep * f.f8 + m.r5 * (m.ba - 3.0 * m.ua) + gw5 * (m.ga - m.Fa);
}

// TRT, with the Guo force or without it (Forced): the even and odd parts of the pairs (1, 3),
// (2, 4), (5, 7), (6, 8), d_a = f_a + even + odd and d_b = f_b + even - odd.
template <bool Forced>
[[gnu::always_inline]] inline void trt(const Populations& f, const NodeMoments& m, const Rates& k,
                                       auto& d, int x) {
  const auto [f0, f1, f2, f3, f4, f5, f6, f7, f8] = f;
  const double hp = k.half, hm = k.half_minus;
  const double m1 = k.sw1 * m.rho, m5 = k.sw5 * m.rho;
  double e13 = m.r1 * m.bx - hp * (f1 + f3), o13 = m1 * m.ux - hm * (f1 - f3);
  double e24 = m.r1 * m.by - hp * (f2 + f4), o24 = m1 * m.uy - hm * (f2 - f4);
  double e57 = m.r5 * m.bd - hp * (f5 + f7), o57 = m5 * m.ud - hm * (f5 - f7);
  double e68 = m.r5 * m.ba - hp * (f6 + f8), o68 = m5 * m.ua - hm * (f6 - f8);
  double e0 = k.keep * f0 + m.r0 * m.base;
  if constexpr (Forced) {
    e0 -= k.gw0 * m.uF;
    e13 += k.gw1 * m.gx, o13 += k.mw1 * m.Fx;
    e24 += k.gw1 * m.gy, o24 += k.mw1 * m.Fy;
    e57 += k.gw5 * m.gd, o57 += k.mw5 * m.Fd;
    e68 += k.gw5 * m.ga, o68 += k.mw5 * m.Fa;
  }
  d[0][x] = e0;
  d[1][x] = f1 + e13 + o13;
  d[3][x] = f3 + e13 - o13;
  d[2][x] = f2 + e24 + o24;
  d[4][x] = f4 + e24 - o24;
  d[5][x] = f5 + e57 + o57;
  d[7][x] = f7 + e57 - o57;
  d[6][x] = f6 + e68 + o68;
  d[8][x] = f8 + e68 - o68;
}

// The collision of one node into its destinations: BGK or TRT (Trt), forced or not (Forced).
template <bool Forced, bool Trt>
[[gnu::always_inline]] inline void collide(const Populations& f, const NodeMoments& m, const Rates& k,
                                           auto& d, int x) {
  if constexpr (Trt) trt<Forced>(f, m, k, d, x);
  else if constexpr (Forced) bgk_forced(f, m, k, d, x);
  else bgk(f, m, k, d, x);
}

// One collision of nodes [x0, x1) of one row: BGK or TRT (Trt), with the split Guo force (Eqs. 4,
// 8-10) or without it (Forced).  fxr, fyr: the row of the force density field; body_x, body_y: the
// uniform body force density (unused unless Forced).
//
// Per pair of opposite directions (a, b) with e_a.u = c and e_a.f = F, BGK writes
//   d_a = (1 - omega) f_a + omega w rho (b_eq + 3 c) + 3 (1 - omega/2) w (g + F),  d_b likewise with
// -c and -F, where b_eq is the even equilibrium and g the even Guo term; TRT writes
//   even = omega w rho b_eq - omega/2 (f_a + f_b) + 3 (1 - omega/2) w g,
//   odd  = 3 omega- w rho c - omega-/2 (f_a - f_b) + 3 (1 - omega-/2) w F,
//   d_a = f_a + even + odd,  d_b = f_b + even - odd,
// which is the BGK line when omega- = omega.
template <bool Forced, bool Trt, bool InPlace>
void collide_nodes(const RowStreams<9>& p, const Rates& r, const double* fxr, const double* fyr,
                   double body_x, double body_y, int x0, int x1) {
  using In = typename Pointers<InPlace>::In;
  using Out = typename Pointers<InPlace>::Out;
  const In s0 = p.s[0];
  const In s1 = p.s[1];
  const In s2 = p.s[2];
  const In s3 = p.s[3];
  const In s4 = p.s[4];
  const In s5 = p.s[5];
  const In s6 = p.s[6];
  const In s7 = p.s[7];
  const In s8 = p.s[8];
  const double* __restrict gx_row = fxr;
  const double* __restrict gy_row = fyr;
  const Out d[d2q9::Q] = {p.d[0], p.d[1], p.d[2], p.d[3], p.d[4], p.d[5], p.d[6], p.d[7], p.d[8]};
  const Rates k = r;  // held in registers over the row
#pragma omp simd
  for (int x = x0; x < x1; ++x) {
    const Populations f = {s0[x], s1[x], s2[x], s3[x], s4[x], s5[x], s6[x], s7[x], s8[x]};
    double Fx = 0.0, Fy = 0.0;
    if constexpr (Forced) {
      Fx = gx_row[x] + body_x;
      Fy = gy_row[x] + body_y;
    }
    collide<Forced, Trt>(f, node_moments<Forced>(f, Fx, Fy, k), k, d, x);
  }
}

// collide_nodes with the operator and the sweep chosen at run time.
template <bool Forced>
void collide_segment(bool trt, bool in_place, const RowStreams<9>& p, const Rates& r, const double* fxr,
                     const double* fyr, double body_x, double body_y, int x0, int x1) {
  if (in_place) {
    if (trt) collide_nodes<Forced, true, true>(p, r, fxr, fyr, body_x, body_y, x0, x1);
    else collide_nodes<Forced, false, true>(p, r, fxr, fyr, body_x, body_y, x0, x1);
  } else {
    if (trt) collide_nodes<Forced, true, false>(p, r, fxr, fyr, body_x, body_y, x0, x1);
    else collide_nodes<Forced, false, false>(p, r, fxr, fyr, body_x, body_y, x0, x1);
  }
}

// ---- The collision of a run of nodes for any velocity set S ----

// f(integral_constant<int, i>) for i = 0 .. N-1, unrolled at compile time.
template <int N, class F>
[[gnu::always_inline]] inline void unrolled(F&& f) {
  [&]<int... i>(std::integer_sequence<int, i...>) {
    (f(std::integral_constant<int, i>{}), ...);
  }(std::make_integer_sequence<int, N>{});
}

// e_q . v with e_q known at compile time: the non-zero components added or subtracted, no
// multiplications (0 for the rest direction).
template <class S, int q>
[[gnu::always_inline]] inline double project(const double* v) {
  double sum = 0.0;
  bool first = true;
  unrolled<S::D>([&](auto a) [[gnu::always_inline]] {
    constexpr int c = S::e[q][a];
    if constexpr (c != 0) {
      const double term = c > 0 ? v[a] : -v[a];
      sum = first ? term : sum + term;
      first = false;
    }
  });
  return sum;
}

// Rates of one collision for the generic run (lattice.hpp, Collision).
struct GenericRates {
  double omega, keep, omega_minus, guo, guo_minus;  // keep = 1 - omega, guo = 1 - omega/2
};

GenericRates generic_rates(double omega, double omega_minus) {
  return {omega, 1.0 - omega, omega_minus, 1.0 - 0.5 * omega, 1.0 - 0.5 * omega_minus};
}

// The post-collision value of direction q of one node for the velocity set S: BGK or TRT (Trt),
// with the split Guo force (Eqs. 4, 8-10) or without it (Forced).  f: the node's populations,
// u and F its velocity and force density, base = 1 - 3/2 u.u, uF = u.F.  BGK:
//   d_i = (1 - omega) f_i + omega f_i^eq + (1 - omega/2) S_i;
// TRT, per pair (i, i') with i < i', e_i.u = c, e_i.f = F:
//   even = omega (w rho (1 - 3/2 u.u + 9/2 c^2) - (f_i + f_i')/2) + (1 - omega/2) w (9 c F - 3 u.f),
//   odd  = omega- (3 w rho c - (f_i - f_i')/2) + (1 - omega-/2) 3 w F,
//   d_i = f_i + even + odd,  d_i' = f_i' + even - odd
// (both members of a pair evaluate the same even and odd parts, which the compiler shares).
template <class S, bool Forced, bool Trt, int q>
[[gnu::always_inline]] inline double collided(const double* f, double rho, const double* u, const double* F,
                                              double base, double uF, const GenericRates& k) {
  if constexpr (q == 0) {
    double d = k.keep * f[0] + k.omega * (S::w[0] * rho * base);
    if constexpr (Forced) d -= k.guo * S::w[0] * 3.0 * uF;
    return d;
  } else if constexpr (!Trt) {
    const double c = project<S, q>(u);
    double d = k.keep * f[q] + k.omega * S::w[q] * rho * (base + 3.0 * c + 4.5 * c * c);
    if constexpr (Forced) {
      const double ef = project<S, q>(F);
      d += k.guo * S::w[q] * (3.0 * (ef - uF) + 9.0 * c * ef);
    }
    return d;
  } else {
    constexpr int o = S::opposite[q], i = q < o ? q : o, j = q < o ? o : q;
    const double c = project<S, i>(u);
    double even = k.omega * (S::w[i] * rho * (base + 4.5 * c * c) - 0.5 * (f[i] + f[j]));
    double odd = k.omega_minus * (3.0 * S::w[i] * rho * c - 0.5 * (f[i] - f[j]));
    if constexpr (Forced) {
      const double ef = project<S, i>(F);
      even += k.guo * S::w[i] * (9.0 * c * ef - 3.0 * uF);
      odd += k.guo_minus * 3.0 * S::w[i] * ef;
    }
    return q == i ? f[i] + even + odd : f[j] + even - odd;
  }
}

// Source and destination of one direction along a row segment: d[x] = collided(s[x], ...).
struct Lane {
  const double* s;
  double* d;
};

// One collision of nodes [x0, x1) of one row, one Lane per direction (a parameter each, so that
// every pointer is a scalar of the vectorised loop); fa, fb, fc: the rows of the force density's
// components (fc unused in a plane set), b: the uniform body force density.
template <class S, bool Forced, bool Trt, int... q, class... L>
void collide_lanes(std::integer_sequence<int, q...>, const GenericRates& r, const double* fa, const double* fb,
                   const double* fc, const std::array<double, 3>& b, int x0, int x1, L... lane) {
  constexpr int D = S::D;
  const GenericRates k = r;
  const double b0 = b[0], b1 = b[1], b2 = b[2];
  // No iteration touches another's slots (as for the plane kernel's omp simd); ivdep rather than
  // omp simd, which would keep the node's local arrays in memory instead of registers.
#pragma GCC ivdep
  for (int x = x0; x < x1; ++x) {
    const double f[] = {lane.s[x]...};
    const double rho = (f[q] + ...);
    double u[D], F[D];
    unrolled<D>([&](auto a) [[gnu::always_inline]] {
      double j = 0.0;
      unrolled<S::Q>([&](auto p) [[gnu::always_inline]] {
        constexpr int c = S::e[p][a];
        if constexpr (c > 0) j += f[p];
        else if constexpr (c < 0) j -= f[p];
      });
      F[a] = 0.0;
      if constexpr (Forced) {
        F[a] = a == 0 ? fa[x] + b0 : (a == 1 ? fb[x] + b1 : fc[x] + b2);
        j += 0.5 * F[a];  // Stage 1 (Eq. 8): rho u = sum e_i f_i + f/2
      }
      u[a] = j / rho;
    });
    double usq = 0.0, uF = 0.0;
    unrolled<D>([&](auto a) [[gnu::always_inline]] {
      usq += u[a] * u[a];
      if constexpr (Forced) uF += u[a] * F[a];
    });
    const double base = 1.0 - 1.5 * usq;
    ((lane.d[x] = collided<S, Forced, Trt, q>(f, rho, u, F, base, uF, k)), ...);
  }
}

// collide_lanes with the operator chosen at run time, the Lanes taken from the row streams.
template <class S, bool Forced>
void collide_run_as(bool trt, const RowStreams<S::Q>& p, const GenericRates& r,
                    const std::array<const double*, S::D>& force, const std::array<double, S::D>& body, int x0,
                    int x1) {
  const double* fa = force[0];
  const double* fb = force[1];
  const double* fc = S::D == 3 ? force[S::D - 1] : nullptr;
  std::array<double, 3> b = {0.0, 0.0, 0.0};
  for (int a = 0; a < S::D; ++a) b[a] = body[a];
  [&]<int... q>(std::integer_sequence<int, q...> seq) {
    if (trt) collide_lanes<S, Forced, true>(seq, r, fa, fb, fc, b, x0, x1, Lane{p.s[q], p.d[q]}...);
    else collide_lanes<S, Forced, false>(seq, r, fa, fb, fc, b, x0, x1, Lane{p.s[q], p.d[q]}...);
  }(std::make_integer_sequence<int, S::Q>{});
}

}  // namespace

template <class S>
void BasicLattice<S>::plan_streams() {
  const int nx = grid_.nx;
  const std::size_t rows = grid_.rows();
  stream_plan_.assign(std::size_t{3} * rows * Q, 0);
  gather_plan_.assign(std::size_t{3} * rows * Q, 0);
  const int xs[3] = {0, std::min(1, nx - 1), nx - 1};
  for (std::size_t r = 0; r < rows; ++r)
    for (int k = 0; k < 3; ++k) {
      const int x = xs[k], y = static_cast<int>(r % grid_.ny), z = static_cast<int>(r / grid_.ny);
      std::size_t* plan = &stream_plan_[(std::size_t{3} * r + k) * Q];
      const std::size_t here = grid_.index(x, y, z);
      // Where f_q of (x, y, z) is in the swapped layout (edge_slot); >= x as the targets below.
      std::size_t* from = &gather_plan_[(std::size_t{3} * r + k) * Q];
      for (int q = 0; q < Q; ++q) from[q] = edge_slot(q, x, y, z) - static_cast<std::size_t>(x);
      for (int q = 0; q < Q; ++q) {
        std::size_t target;
        if (const auto to = neighbour(q, x, y, z)) {
          target = pop_index(q, *to);
        } else if (sides_.of(*leaving_side(q, x, y, z)) == BoundaryKind::wall) {
          target = pop_index(opposite[q], here);
        } else {
          plan[0] = no_plan;
          break;
        }
        // target >= x: every direction but the rest one lies a whole array (cells >= nx)
        // further on, and the rest population stays on its node.
        plan[q] = target - static_cast<std::size_t>(x);
      }
    }
}

template <class S>
void BasicLattice<S>::fused_row(const double* in, double* out, int row, Sweep how) const {
  const int nx = grid_.nx;
  const bool trt = collision_.relaxation == Relaxation::trt;
  const std::size_t start = static_cast<std::size_t>(row) * static_cast<std::size_t>(nx);
  const bool body = (body_.array() != 0.0).any();
  const bool in_place = how != Sweep::two_lattice;
  // Nodes [x0, x1) of this row with one set of row pointers, forced (by the field and the body
  // force given) or not.
  // The rates of the row's collisions (the plane kernel's or the generic one's).
  const auto r = [&] {
    if constexpr (std::is_same_v<S, D2Q9>) return rates(omega_, omega_minus_);
    else return generic_rates(omega_, omega_minus_);
  }();
  auto collide = [&](const RowStreams<Q>& p, bool forced, const Vec& body_force, int x0, int x1) {
    if constexpr (std::is_same_v<S, D2Q9>) {
      const double* fxr = force_[0].data() + start;
      const double* fyr = force_[1].data() + start;
      if (forced) collide_segment<true>(trt, in_place, p, r, fxr, fyr, body_force[0], body_force[1], x0, x1);
      else collide_segment<false>(trt, in_place, p, r, nullptr, nullptr, 0.0, 0.0, x0, x1);
    } else {
      std::array<const double*, D> f;
      std::array<double, D> b;
      for (int a = 0; a < D; ++a) f[a] = force_[a].data() + start, b[a] = body_force[a];
      if (forced) collide_run_as<S, true>(trt, p, r, f, b, x0, x1);
      else collide_run_as<S, false>(trt, p, r, f, b, x0, x1);
    }
  };
  auto sweep = [&](const RowStreams<Q>& p, int x0, int x1) {
    if (body) {
      collide(p, true, body_, x0, x1);
      return;
    }
    const int lo = std::max(x0, forced_lo_[row]);
    const int hi = std::min(x1 - 1, forced_hi_[row]);
    if (lo > hi) {
      collide(p, false, Vec::Zero(), x0, x1);
    } else {
      collide(p, false, Vec::Zero(), x0, lo);
      collide(p, true, Vec::Zero(), lo, hi + 1);
      collide(p, false, Vec::Zero(), hi + 1, x1);
    }
  };
  // Sources and destinations of node class k (0: x = 0, 1: the inside of the row, 2: x = nx-1);
  // false if that class has a link through an inlet or an outlet.  Two lattices: read the row,
  // write along the stream plan.  In place from the natural layout: read the row, write each
  // population into the opposite slot of its own node.  In place from the swapped layout: read
  // along the gather plan, write along the stream plan (lattice.hpp).
  RowStreams<Q> p;
  auto destinations = [&](int k) {
    const std::size_t* plan = &stream_plan_[(std::size_t{3} * row + k) * Q];
    if (plan[0] == no_plan) return false;
    const std::size_t* from = &gather_plan_[(std::size_t{3} * row + k) * Q];
    for (int q = 0; q < Q; ++q) {
      p.s[q] = how == Sweep::in_place_swapped ? in + from[q] : in + pop_index(q, start);
      p.d[q] = how == Sweep::in_place_natural ? out + pop_index(opposite[q], start) : out + plan[q];
    }
    return true;
  };
  const int y = row % grid_.ny, z = row / grid_.ny;
  auto generic = [&](int x) {
    if (how == Sweep::two_lattice) collide_stream_node(in, out, x, y, z);
    else in_place_node(out, x, y, z);
  };
  auto node = [&](int x, int k) {
    if (destinations(k)) sweep(p, x, x + 1);
    else generic(x);
  };

  node(0, 0);
  if (nx > 2) {
    // The plan of x = 1 holds for the whole inside of the row: no link of those nodes crosses
    // an x side, and a y or z side is crossed the same way by all of them.
    if (destinations(1)) sweep(p, 1, nx - 1);
    else
      for (int x = 1; x < nx - 1; ++x) generic(x);
  }
  if (nx > 1) node(nx - 1, 2);
}

template <class S>
void BasicLattice<S>::step_fused() {
  double* out = second_buffer();
  const double* in = cur_.get();
  const int rows = static_cast<int>(grid_.rows());
#pragma omp parallel for schedule(static)
  for (int r = 0; r < rows; ++r) fused_row(in, out, r, Sweep::two_lattice);
  std::swap(cur_, next_);
}

template <class S>
void BasicLattice<S>::step_in_place() {
  prepare_outlets();
  double* a = cur_.get();
  const Sweep how = swapped_ ? Sweep::in_place_swapped : Sweep::in_place_natural;
  const int rows = static_cast<int>(grid_.rows());
  // Each node reads and writes only its own Q slots (lattice.hpp), so rows are independent.
#pragma omp parallel for schedule(static)
  for (int r = 0; r < rows; ++r) fused_row(a, a, r, how);
  swapped_ = !swapped_;
}

template <class S>
void BasicLattice<S>::step_split(int y0, int y1, int z0, int z1, const std::function<void()>& between,
                                 const std::function<void()>& progress, int chunks) {
  bool outlet = false;
  for (int s = 0; s < nsides(); ++s) outlet = outlet || sides_.of(static_cast<Side>(s)) == BoundaryKind::pressure_outlet;
  if (kernel_ == StepKernel::reference || outlet) {
    between();
    step();
    return;
  }
  const int rows = static_cast<int>(grid_.rows()), ny = grid_.ny;
  const auto first = [&](int r) {
    const int y = r % ny, z = r / ny;
    return y >= y0 && y < y1 && z >= z0 && z < z1;
  };
  const bool in_place = kernel_ == StepKernel::in_place;
  double* out = in_place ? cur_.get() : second_buffer();
  const double* in = cur_.get();
  const Sweep how = !in_place ? Sweep::two_lattice : swapped_ ? Sweep::in_place_swapped : Sweep::in_place_natural;
  std::vector<int> firsts;
  for (int r = 0; r < rows; ++r)
    if (first(r)) firsts.push_back(r);
  const int n = static_cast<int>(firsts.size()), parts = std::max(1, std::min(chunks, n));
  for (int k = 0; k < parts; ++k) {
    const int a = n * k / parts, b = n * (k + 1) / parts;
#pragma omp parallel for schedule(static)
    for (int i = a; i < b; ++i) fused_row(in, out, firsts[i], how);
    if (progress && k + 1 < parts) progress();
  }
  between();
#pragma omp parallel for schedule(static)
  for (int r = 0; r < rows; ++r)
    if (!first(r)) fused_row(in, out, r, how);
  if (in_place) swapped_ = !swapped_;
  else std::swap(cur_, next_);
}

#define IBDEM_FUSED_MEMBERS(S)                                                        \
  template void BasicLattice<S>::plan_streams();                                      \
  template void BasicLattice<S>::fused_row(const double*, double*, int, Sweep) const; \
  template void BasicLattice<S>::step_fused();                                        \
  template void BasicLattice<S>::step_in_place();                                     \
  template void BasicLattice<S>::step_split(int, int, int, int, const std::function<void()>&, \
                                            const std::function<void()>&, int);
IBDEM_FUSED_MEMBERS(D2Q9)
IBDEM_FUSED_MEMBERS(D3Q19)
#undef IBDEM_FUSED_MEMBERS

}  // namespace ibdem::lbm
