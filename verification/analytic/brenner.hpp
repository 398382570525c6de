#pragma once
// A sphere moving slowly along the normal of a plane wall (BENCHMARKS.md S3): the drag correction
// lambda = F / (6 pi mu a U) of Brenner (1961), Chem. Eng. Sci. 16, 242-251, Eq. 2.19, exact in
// Stokes flow.  In bipolar coordinates with cosh(alpha) = h / a (h the distance from the centre to
// the wall, a the radius)
//   lambda = (4/3) sinh(alpha) sum_{n>=1} n (n + 1) / ((2n - 1)(2n + 3))
//            [ (2 sinh((2n + 1) alpha) + (2n + 1) sinh(2 alpha))
//              / (4 sinh^2((n + 1/2) alpha) - (2n + 1)^2 sinh^2(alpha)) - 1 ].
// The terms fall as exp(-2 n alpha) (about 1/alpha terms are needed near contact; the sum stops
// when a term is below 1e-16 of the sum).  Limits: lambda -> 1 + (9/8)(a/h) far from the wall
// (Lorentz's reflection), lambda -> a/delta + (1/5) ln(a/delta) + 0.9713 as the gap delta = h - a
// closes (Cox & Brenner 1967), whose first term is the lubrication resistance 6 pi mu a^2/delta.

//
// Two equal spheres translating with one velocity along their line of centres (two spheres
// settling one above the other in Stokes flow, BENCHMARKS.md S7): the drag on each is
// 6 pi mu a U lambda, with the series of Stimson & Jeffery (1926), Proc. R. Soc. Lond. A 111,
// 110-116, in the same coordinates with cosh(alpha) = l / (2a) (l the distance of the centres) and
// the bracket above, B, made 1 - 1 / (B + 1): the wall is the mirror sphere moving the other way.
// Limits: lambda -> 1 - (3/2)(a/l) + (9/4)(a/l)^2 far apart (each sphere in the other's Stokeslet),
// 0.645 as the spheres touch.

namespace ibdem::analytic {

// lambda(h/a) for h/a > 1; throws std::invalid_argument otherwise.
double brenner_wall_correction(double h_over_a);

// lambda(l/a) for l/a > 2; throws std::invalid_argument otherwise.
double stimson_jeffery_correction(double l_over_a);

}  // namespace ibdem::analytic
