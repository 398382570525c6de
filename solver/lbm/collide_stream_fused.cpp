// Fused collide-and-stream sweep (METHOD.md §1 stages 2-4 in one pass), the run-time hot spot.
//
// Push scheme on the structure-of-arrays layout: a node's nine pre-collision populations are
// read from nine contiguous arrays and its post-collision values written to the neighbours,
// which along a row are again nine contiguous arrays shifted by e_x.  Every node runs the same
// branch-free vectorised loop; only the destination pointers differ.  Along the inside of a row
// (x = 1 .. nx-2) they are one shifted set for the whole row; the two end nodes get their own.
// A link that leaves through a wall lands in the opposite direction of its own node (halfway
// bounce-back), which is again just a destination.  Nodes with a link through an inlet or an
// outlet take the generic per-node path (collide_stream_node), which applies those rules.

#include <algorithm>
#include <utility>

#include "solver/lbm/lattice.hpp"

namespace ibdem::lbm {

using d2q9::opposite;
using d2q9::Q;

namespace {

// Source and destination row pointers of the nine directions, in the d2q9.hpp ordering:
// s[q][x] is f_q at (x, y); d[q][x] is where f_q of (x, y) lands, (x + e_qx, y + e_qy).
struct RowStreams {
  const double* s[d2q9::Q];
  double* d[d2q9::Q];
};

struct Relaxation {
  double omega;
  double keep;           // 1 - omega
  double ow0, ow1, ow5;  // omega w_i for rest, axis and diagonal directions
  double gw0, gw1, gw5;  // 3 (1 - omega/2) w_i: the Guo prefactor of Eq. 4 times the 3 of 3 (e_i - u)
};

Relaxation relaxation(double omega) {
  const double g = 3.0 * (1.0 - 0.5 * omega);
  return {omega,
          1.0 - omega,
          omega * d2q9::w[0],
          omega * d2q9::w[1],
          omega * d2q9::w[5],
          g * d2q9::w[0],
          g * d2q9::w[1],
          g * d2q9::w[5]};
}

// BGK collision without force (Eqs. 3, 9), nodes [x0, x1) of one row.
void run_unforced(const RowStreams& p, const Relaxation& r, int x0, int x1) {
  const double* __restrict s0 = p.s[0];
  const double* __restrict s1 = p.s[1];
  const double* __restrict s2 = p.s[2];
  const double* __restrict s3 = p.s[3];
  const double* __restrict s4 = p.s[4];
  const double* __restrict s5 = p.s[5];
  const double* __restrict s6 = p.s[6];
  const double* __restrict s7 = p.s[7];
  const double* __restrict s8 = p.s[8];
  double* __restrict d0 = p.d[0];
  double* __restrict d1 = p.d[1];
  double* __restrict d2 = p.d[2];
  double* __restrict d3 = p.d[3];
  double* __restrict d4 = p.d[4];
  double* __restrict d5 = p.d[5];
  double* __restrict d6 = p.d[6];
  double* __restrict d7 = p.d[7];
  double* __restrict d8 = p.d[8];
  const double keep = r.keep, ow0 = r.ow0, ow1 = r.ow1, ow5 = r.ow5;
#pragma omp simd
  for (int x = x0; x < x1; ++x) {
    const double f0 = s0[x], f1 = s1[x], f2 = s2[x], f3 = s3[x], f4 = s4[x];
    const double f5 = s5[x], f6 = s6[x], f7 = s7[x], f8 = s8[x];
    const double rho = f0 + f1 + f2 + f3 + f4 + f5 + f6 + f7 + f8;
    const double inv_rho = 1.0 / rho;
    const double ux = (f1 - f3 + f5 - f6 - f7 + f8) * inv_rho;
    const double uy = (f2 - f4 + f5 + f6 - f7 - f8) * inv_rho;
    const double ud = ux + uy;  // e_5 . u = -e_7 . u
    const double ua = uy - ux;  // e_6 . u = -e_8 . u
    // f_i^eq / (w_i rho) = base + 4.5 (e_i.u)^2 +- 3 |e_i.u|, Eq. 3
    const double base = 1.0 - 1.5 * (ux * ux + uy * uy);
    const double bx = base + 4.5 * ux * ux;
    const double by = base + 4.5 * uy * uy;
    const double bd = base + 4.5 * ud * ud;
    const double ba = base + 4.5 * ua * ua;
    const double r0 = ow0 * rho, r1 = ow1 * rho, r5 = ow5 * rho;
    d0[x] = keep * f0 + r0 * base;
    d1[x] = keep * f1 + r1 * (bx + 3.0 * ux);
    d2[x] = keep * f2 + r1 * (by + 3.0 * uy);
    d3[x] = keep * f3 + r1 * (bx - 3.0 * ux);
    d4[x] = keep * f4 + r1 * (by - 3.0 * uy);
    d5[x] = keep * f5 + r5 * (bd + 3.0 * ud);
    d6[x] = keep * f6 + r5 * (ba + 3.0 * ua);
    d7[x] = keep * f7 + r5 * (bd - 3.0 * ud);
    d8[x] = keep * f8 + r5 * (ba - 3.0 * ua);
  }
}

// BGK collision with the split Guo force (Eqs. 4, 8-10), nodes [x0, x1) of one row.
// fxr, fyr: the row of the force density field; body_x, body_y: the uniform body force density.
void run_forced(const RowStreams& p, const Relaxation& r, const double* fxr, const double* fyr,
                double body_x, double body_y, int x0, int x1) {
  const double* __restrict s0 = p.s[0];
  const double* __restrict s1 = p.s[1];
  const double* __restrict s2 = p.s[2];
  const double* __restrict s3 = p.s[3];
  const double* __restrict s4 = p.s[4];
  const double* __restrict s5 = p.s[5];
  const double* __restrict s6 = p.s[6];
  const double* __restrict s7 = p.s[7];
  const double* __restrict s8 = p.s[8];
  const double* __restrict gx_row = fxr;
  const double* __restrict gy_row = fyr;
  double* __restrict d0 = p.d[0];
  double* __restrict d1 = p.d[1];
  double* __restrict d2 = p.d[2];
  double* __restrict d3 = p.d[3];
  double* __restrict d4 = p.d[4];
  double* __restrict d5 = p.d[5];
  double* __restrict d6 = p.d[6];
  double* __restrict d7 = p.d[7];
  double* __restrict d8 = p.d[8];
  const double keep = r.keep, ow0 = r.ow0, ow1 = r.ow1, ow5 = r.ow5;
  const double gw0 = r.gw0, gw1 = r.gw1, gw5 = r.gw5;
#pragma omp simd
  for (int x = x0; x < x1; ++x) {
    const double f0 = s0[x], f1 = s1[x], f2 = s2[x], f3 = s3[x], f4 = s4[x];
    const double f5 = s5[x], f6 = s6[x], f7 = s7[x], f8 = s8[x];
    const double Fx = gx_row[x] + body_x;
    const double Fy = gy_row[x] + body_y;
    const double rho = f0 + f1 + f2 + f3 + f4 + f5 + f6 + f7 + f8;
    const double inv_rho = 1.0 / rho;
    // Stage 1 (Eq. 8): rho u = sum e_i f_i + f/2
    const double ux = (f1 - f3 + f5 - f6 - f7 + f8 + 0.5 * Fx) * inv_rho;
    const double uy = (f2 - f4 + f5 + f6 - f7 - f8 + 0.5 * Fy) * inv_rho;
    const double ud = ux + uy;  // e_5 . u
    const double ua = uy - ux;  // e_6 . u
    const double Fd = Fx + Fy;  // e_5 . f
    const double Fa = Fy - Fx;  // e_6 . f
    const double base = 1.0 - 1.5 * (ux * ux + uy * uy);
    const double bx = base + 4.5 * ux * ux;
    const double by = base + 4.5 * uy * uy;
    const double bd = base + 4.5 * ud * ud;
    const double ba = base + 4.5 * ua * ua;
    const double r0 = ow0 * rho, r1 = ow1 * rho, r5 = ow5 * rho;
    // Eq. 4 / (3 (1 - omega/2) w_i) = e_i.f - u.f + 3 (e_i.u)(e_i.f); the e_i-even part is g*
    const double uF = ux * Fx + uy * Fy;
    const double gx = 3.0 * ux * Fx - uF;
    const double gy = 3.0 * uy * Fy - uF;
    const double gd = 3.0 * ud * Fd - uF;
    const double ga = 3.0 * ua * Fa - uF;
    d0[x] = keep * f0 + r0 * base - gw0 * uF;
    d1[x] = keep * f1 + r1 * (bx + 3.0 * ux) + gw1 * (gx + Fx);
    d2[x] = keep * f2 + r1 * (by + 3.0 * uy) + gw1 * (gy + Fy);
    d3[x] = keep * f3 + r1 * (bx - 3.0 * ux) + gw1 * (gx - Fx);
    d4[x] = keep * f4 + r1 * (by - 3.0 * uy) + gw1 * (gy - Fy);
    d5[x] = keep * f5 + r5 * (bd + 3.0 * ud) + gw5 * (gd + Fd);
    d6[x] = keep * f6 + r5 * (ba + 3.0 * ua) + gw5 * (ga + Fa);
    d7[x] = keep * f7 + r5 * (bd - 3.0 * ud) + gw5 * (gd - Fd);
    d8[x] = keep * f8 + r5 * (ba - 3.0 * ua) + gw5 * (ga - Fa);
  }
}

}  // namespace

void Lattice::plan_streams() {
  const int ny = grid_.ny, nx = grid_.nx;
  stream_plan_.assign(std::size_t{3} * ny * Q, 0);
  const int xs[3] = {0, std::min(1, nx - 1), nx - 1};
  for (int y = 0; y < ny; ++y)
    for (int k = 0; k < 3; ++k) {
      const int x = xs[k];
      std::size_t* plan = &stream_plan_[(std::size_t{3} * y + k) * Q];
      const std::size_t here = grid_.index(x, y);
      for (int q = 0; q < Q; ++q) {
        std::size_t target;
        if (const auto to = neighbour(q, x, y)) {
          target = pop_index(q, *to);
        } else if (sides_.of(*leaving_side(q, x, y)) == BoundaryKind::wall) {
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

void Lattice::fused_row(const double* in, double* out, int y) const {
  const int nx = grid_.nx;
  const Relaxation r = relaxation(omega_);
  const double* fxr = fx_.data() + grid_.index(0, y);
  const double* fyr = fy_.data() + grid_.index(0, y);
  const bool body = body_x_ != 0.0 || body_y_ != 0.0;
  // Nodes [x0, x1) of this row with one set of row pointers, forced only where needed.
  auto sweep = [&](const RowStreams& p, int x0, int x1) {
    if (body) {
      run_forced(p, r, fxr, fyr, body_x_, body_y_, x0, x1);
      return;
    }
    const int lo = std::max(x0, forced_lo_[y]);
    const int hi = std::min(x1 - 1, forced_hi_[y]);
    if (lo > hi) {
      run_unforced(p, r, x0, x1);
    } else {
      run_unforced(p, r, x0, lo);
      run_forced(p, r, fxr, fyr, 0.0, 0.0, lo, hi + 1);
      run_unforced(p, r, hi + 1, x1);
    }
  };
  RowStreams p;
  for (int q = 0; q < Q; ++q) p.s[q] = in + pop_index(q, grid_.index(0, y));
  // Destinations of node class k (0: x = 0, 1: the inside of the row, 2: x = nx-1); false if
  // that class has a link through an inlet or an outlet.
  auto destinations = [&](int k) {
    const std::size_t* plan = &stream_plan_[(std::size_t{3} * y + k) * Q];
    if (plan[0] == no_plan) return false;
    for (int q = 0; q < Q; ++q) p.d[q] = out + plan[q];
    return true;
  };
  auto node = [&](int x, int k) {
    if (destinations(k)) sweep(p, x, x + 1);
    else collide_stream_node(in, out, x, y);
  };

  node(0, 0);
  if (nx > 2) {
    // The plan of x = 1 holds for the whole inside of the row: no link of those nodes crosses
    // an x side, and a y side is crossed the same way by all of them.
    if (destinations(1)) sweep(p, 1, nx - 1);
    else
      for (int x = 1; x < nx - 1; ++x) collide_stream_node(in, out, x, y);
  }
  if (nx > 1) node(nx - 1, 2);
}

void Lattice::step_fused() {
  const double* in = cur_.get();
  double* out = next_.get();
  const int ny = grid_.ny;
#pragma omp parallel for schedule(static)
  for (int y = 0; y < ny; ++y) fused_row(in, out, y);
  std::swap(cur_, next_);
}

}  // namespace ibdem::lbm
