// Fused collide-and-stream sweep (METHOD.md §1 stages 2-4 in one pass), the run-time hot spot.
//
// Push scheme on the structure-of-arrays layout: a node's nine pre-collision populations are
// read from nine contiguous arrays and its post-collision values written to the neighbours,
// which along a row are again nine contiguous arrays shifted by e_x.  Rows whose neighbours all
// exist (after periodic wrapping in y) run a branch-free vectorised loop over x = 1 .. nx-2;
// the two end nodes of those rows and every node of a closed first or last row take the generic
// per-node path (collide_stream_node), which also applies the boundary rules.

#include <algorithm>
#include <utility>

#include "solver/lbm/lattice.hpp"

namespace ibdem::lbm {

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

void Lattice::fused_row(const double* in, double* out, int y) const {
  const int nx = grid_.nx, ny = grid_.ny;
  const int up = y + 1 < ny ? y + 1 : (grid_.periodic_y ? 0 : -1);
  const int down = y > 0 ? y - 1 : (grid_.periodic_y ? ny - 1 : -1);
  if (up < 0 || down < 0 || nx < 3) {
    for (int x = 0; x < nx; ++x) collide_stream_node(in, out, x, y);
    return;
  }

  collide_stream_node(in, out, 0, y);

  RowStreams p;
  for (int q = 0; q < d2q9::Q; ++q) {
    const int dest_row = d2q9::ey[q] > 0 ? up : (d2q9::ey[q] < 0 ? down : y);
    p.s[q] = in + pop_index(q, grid_.index(0, y));
    p.d[q] = out + pop_index(q, grid_.index(0, dest_row)) + d2q9::ex[q];
  }
  const Relaxation r = relaxation(omega_);
  const double* fxr = fx_.data() + grid_.index(0, y);
  const double* fyr = fy_.data() + grid_.index(0, y);
  const int first = 1, end = nx - 1;
  if (body_x_ != 0.0 || body_y_ != 0.0) {
    run_forced(p, r, fxr, fyr, body_x_, body_y_, first, end);
  } else {
    const int lo = std::max(first, forced_lo_[y]);
    const int hi = std::min(end - 1, forced_hi_[y]);
    if (lo > hi) {
      run_unforced(p, r, first, end);
    } else {
      run_unforced(p, r, first, lo);
      run_forced(p, r, fxr, fyr, 0.0, 0.0, lo, hi + 1);
      run_unforced(p, r, hi + 1, end);
    }
  }

  collide_stream_node(in, out, nx - 1, y);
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
