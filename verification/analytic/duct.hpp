#pragma once
// Body-force driven flow through a rectangular duct (BENCHMARKS.md S1): no-slip walls at
// y = 0, y = wy and z = 0, z = wz, flow along x, u(y, z) the solution of
//   nu (d^2u/dy^2 + d^2u/dz^2) = -g,   u = 0 on the walls,
// as the Fourier series of White, Viscous Fluid Flow (3rd ed., 2006), Eq. 3-48: with the half
// widths a = wy/2, b = wz/2 and centred coordinates Y = y - a, Z = z - b,
//   u = (16 a^2 g / (nu pi^3)) sum_{i = 1, 3, 5, ...} (-1)^((i-1)/2) / i^3
//         [1 - cosh(i pi Z / 2a) / cosh(i pi b / 2a)] cos(i pi Y / 2a),
// and the mean velocity over the section (White Eq. 3-49)
//   U = (g a^2 / (3 nu)) [1 - (192 a / (pi^5 b)) sum_i tanh(i pi b / 2a) / i^5].
// The series of the "1" terms is the plane-channel parabola g (a^2 - Y^2) / (2 nu), summed here in
// closed form; what remains falls as exp(-i pi (b - |Z|) / 2a) / i^3, and of the two equivalent
// forms (the roles of y and z exchanged) the one whose point lies farther from its cosh walls is
// used.  Sums stop when a term is below 1e-17 of the parabola's scale.

namespace ibdem::analytic {

struct DuctPoiseuille {
  double width_y = 1.0;
  double width_z = 1.0;
  double acceleration = 0.0;  // body force per unit mass along x
  double viscosity = 1.0;

  double velocity(double y, double z) const;
  double mean_velocity() const;
};

}  // namespace ibdem::analytic
