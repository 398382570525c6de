#pragma once
// a * b + c as GCC's default -ffp-contract=fast computes it on the building machine: fused (one
// rounding, std::fma) where the target has FMA instructions, rounded twice where it has none.
// Written out in the loops whose results must equal those of another loop bit for bit (the IB's
// compact and grid paths, one- and two-component spreading), so that they do not depend on
// where the compiler chooses to contract, and cost no library call on a target without FMA.

#include <cmath>

namespace ibdem {

inline double mul_add(double a, double b, double c) {
#ifdef __FMA__
  return std::fma(a, b, c);
#else
  return a * b + c;
#endif
}

// a * b rounded on its own, and a * b + c rounded twice, never fused: the product is hidden from
// the compiler's contraction (an empty asm statement that may change it) at no cost.  For sums whose bits were those of an
// unfused loop (GCC does not contract a tight accumulation chain on some targets' tuning, e.g.
// interpolate() on AMD Zen), so that they do not hang on the compiler's choice either.
inline double rounded_product(double a, double b) {
  double p = a * b;
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
  asm("" : "+x"(p));
#elif defined(__GNUC__)
  asm("" : "+w"(p));
#endif
  return p;
}

inline double mul_then_add(double a, double b, double c) { return rounded_product(a, b) + c; }

}  // namespace ibdem
