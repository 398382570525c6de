#pragma once
// Richardson extrapolation and the grid convergence index of three solutions (Roache 1994;
// Celik et al. 2008, "Procedure for estimation and reporting of uncertainty due to
// discretization in CFD applications", J. Fluids Eng. 130, 078001; ASME V&V 20-2009).

#include <cmath>
#include <vector>

namespace ibdem {

struct GciResult {
  bool monotone = false;   // eps32 / eps21 > 0: the three values converge monotonically
  double order = NAN;      // observed order p
  double extrapolated = NAN;  // f_ext = (r21^p f1 - f2) / (r21^p - 1)
  double gci_fine = NAN;   // Fs |(f1 - f2) / f1| / (r21^p - 1): relative uncertainty of f1
  double gci_medium = NAN; // Fs |(f1 - f2) / f2| r21^p / (r21^p - 1): of f2 (coarse-grid GCI)
  double r21 = NAN, r32 = NAN;
};

// h: grid spacings, f: the solution functional on each grid, any order, at least three; the
// three finest are used.  The order solves p ln r21 = |ln|eps32/eps21| + q(p)|,
// q(p) = ln((r21^p - s)/(r32^p - s)), s = sign(eps32/eps21) (Celik et al. 2008, Eqs. 5),
// in closed form when r21 = r32 and by GSL's Brent solver otherwise.  NaN where undefined
// (non-monotone values with equal ratios, a zero difference, no root in (0, 16]).
GciResult grid_convergence_index(const std::vector<double>& h, const std::vector<double>& f,
                                 double safety_factor = 1.25);

}  // namespace ibdem
