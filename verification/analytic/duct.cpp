#include "verification/analytic/duct.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ibdem::analytic {

namespace {

constexpr double relative_cut = 1e-17;

// u nu / g for the duct |Y| <= a, |Z| <= b in the form with the cosh across Z: the parabola of
// the plane channel minus the series of the Z walls.
double duct_form(double a, double b, double Y, double Z) {
  const double pi = std::numbers::pi;
  const double parabola = 0.5 * (a * a - Y * Y);
  const double d = b - std::abs(Z);  // distance from the nearer Z wall
  double sum = 0.0;
  for (int i = 1;; i += 2) {
    const double k = i * pi / (2.0 * a);
    // cosh(k Z) / cosh(k b), without overflow.
    const double ratio = (std::exp(-k * d) + std::exp(-k * (std::abs(Z) + b))) / (1.0 + std::exp(-2.0 * k * b));
    const double sign = ((i - 1) / 2) % 2 == 0 ? 1.0 : -1.0;
    const double scale = 1.0 / (static_cast<double>(i) * i * i);
    sum += sign * scale * ratio * std::cos(k * Y);
    if (scale * ratio < relative_cut || i > 2000000) break;
  }
  return parabola - 16.0 * a * a / (pi * pi * pi) * sum;
}

}  // namespace

double DuctPoiseuille::velocity(double y, double z) const {
  const double a = 0.5 * width_y, b = 0.5 * width_z;
  const double Y = y - a, Z = z - b;
  // Relative distances from the walls each form's series decays from.
  const double along_z = (b - std::abs(Z)) / a, along_y = (a - std::abs(Y)) / b;
  const double value = along_z >= along_y ? duct_form(a, b, Y, Z) : duct_form(b, a, Z, Y);
  return acceleration / viscosity * value;
}

double DuctPoiseuille::mean_velocity() const {
  const double pi = std::numbers::pi;
  const double a = 0.5 * width_y, b = 0.5 * width_z;
  double sum = 0.0;
  for (int i = 1;; i += 2) {
    const double inv5 = 1.0 / std::pow(static_cast<double>(i), 5);
    sum += std::tanh(i * pi * b / (2.0 * a)) * inv5;
    if (inv5 < relative_cut) break;
  }
  return acceleration * a * a / (3.0 * viscosity) * (1.0 - 192.0 * a / (std::pow(pi, 5) * b) * sum);
}

}  // namespace ibdem::analytic
