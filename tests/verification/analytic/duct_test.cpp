// The duct series of verification/analytic/duct.hpp against what defines it: no slip on the four
// walls, nu (u_yy + u_zz) = -g inside (checked with GSL's numerical derivatives), its mean
// velocity equal to the section average of its own profile (GSL's quadrature), symmetry in the
// exchange of the two axes, and the limit of a wide duct, whose middle is the plane channel.

#include "verification/analytic/duct.hpp"

#include <gsl/gsl_deriv.h>
#include <gsl/gsl_integration.h>
#include <gtest/gtest.h>

#include <cmath>

namespace ibdem::analytic {
namespace {

struct Along {
  const DuctPoiseuille* duct;
  double y, z;
  int axis;  // 0: vary y, 1: vary z
  int order;  // 0: u, 1: first derivative
};

double along(double s, void* p) {
  const auto* a = static_cast<const Along*>(p);
  const double y = a->axis == 0 ? s : a->y, z = a->axis == 1 ? s : a->z;
  if (a->order == 0) return a->duct->velocity(y, z);
  Along inner{a->duct, y, z, a->axis, 0};
  gsl_function f{along, &inner};
  double d = 0.0, err = 0.0;
  gsl_deriv_central(&f, s, 1e-3, &d, &err);
  return d;
}

double second_derivative(const DuctPoiseuille& d, double y, double z, int axis) {
  Along a{&d, y, z, axis, 1};
  gsl_function f{along, &a};
  double r = 0.0, err = 0.0;
  gsl_deriv_central(&f, axis == 0 ? y : z, 1e-2, &r, &err);
  return r;
}

const DuctPoiseuille kDuct{2.0, 1.0, 3.0, 0.5};  // wy = 2, wz = 1, g = 3, nu = 1/2

TEST(DuctPoiseuille, VanishesOnTheWalls) {
  for (double s : {0.0, 0.13, 0.5, 0.77, 1.0}) {
    EXPECT_NEAR(kDuct.velocity(0.0, s), 0.0, 1e-14);
    EXPECT_NEAR(kDuct.velocity(2.0, s), 0.0, 1e-14);
    EXPECT_NEAR(kDuct.velocity(2.0 * s, 0.0), 0.0, 1e-14);
    EXPECT_NEAR(kDuct.velocity(2.0 * s, 1.0), 0.0, 1e-14);
  }
}

TEST(DuctPoiseuille, SolvesThePoissonEquation) {
  for (double y : {0.3, 0.9, 1.0, 1.6})
    for (double z : {0.2, 0.5, 0.8}) {
      const double lap = second_derivative(kDuct, y, z, 0) + second_derivative(kDuct, y, z, 1);
      EXPECT_NEAR(kDuct.viscosity * lap, -kDuct.acceleration, 1e-5 * kDuct.acceleration) << y << ", " << z;
    }
}

double section_average(const DuctPoiseuille& d) {
  gsl_integration_workspace* ws = gsl_integration_workspace_alloc(200);
  gsl_integration_workspace* inner_ws = gsl_integration_workspace_alloc(200);
  struct Outer {
    const DuctPoiseuille* d;
    gsl_integration_workspace* ws;
  } outer{&d, inner_ws};
  gsl_function fy{[](double y, void* p) {
                    auto* o = static_cast<Outer*>(p);
                    struct In {
                      const DuctPoiseuille* d;
                      double y;
                    } in{o->d, y};
                    gsl_function fz{[](double z, void* q) {
                                      auto* i = static_cast<In*>(q);
                                      return i->d->velocity(i->y, z);
                                    },
                                    &in};
                    double r = 0.0, err = 0.0;
                    gsl_integration_qag(&fz, 0.0, o->d->width_z, 1e-13, 1e-11, 200, GSL_INTEG_GAUSS31, o->ws, &r, &err);
                    return r;
                  },
                  &outer};
  double r = 0.0, err = 0.0;
  gsl_integration_qag(&fy, 0.0, d.width_y, 1e-13, 1e-11, 200, GSL_INTEG_GAUSS31, ws, &r, &err);
  gsl_integration_workspace_free(inner_ws);
  gsl_integration_workspace_free(ws);
  return r / (d.width_y * d.width_z);
}

TEST(DuctPoiseuille, MeanVelocityIsTheAverageOfTheProfile) {
  EXPECT_NEAR(kDuct.mean_velocity(), section_average(kDuct), 1e-9 * kDuct.mean_velocity());
  const DuctPoiseuille square{1.0, 1.0, 1.0, 1.0};
  EXPECT_NEAR(square.mean_velocity(), section_average(square), 1e-9 * square.mean_velocity());
}

TEST(DuctPoiseuille, ExchangingTheAxesExchangesTheProfile) {
  const DuctPoiseuille swapped{kDuct.width_z, kDuct.width_y, kDuct.acceleration, kDuct.viscosity};
  for (double y : {0.1, 0.7, 1.3})
    for (double z : {0.05, 0.4, 0.9}) EXPECT_NEAR(kDuct.velocity(y, z), swapped.velocity(z, y), 1e-13);
}

TEST(DuctPoiseuille, WideDuctIsThePlaneChannelInTheMiddle) {
  // wz = 40 wy: in the middle the z walls are 20 widths away and their effect is e^-(20 pi) small.
  const DuctPoiseuille wide{1.0, 40.0, 2.0, 0.25};
  for (double y : {0.1, 0.5, 0.8}) {
    const double plane = wide.acceleration * y * (1.0 - y) / (2.0 * wide.viscosity);
    EXPECT_NEAR(wide.velocity(y, 20.0), plane, 1e-12 * plane);
  }
}

}  // namespace
}  // namespace ibdem::analytic
