// VTK ImageData of a plane and of a box: the extents, origin and spacing in the header, one value
// (or one triple) per point in x-fastest order, and the size check.

#include "verification/run/vtk.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace ibdem::vtk {
namespace {

int count_lines_between(const std::string& text, const std::string& open, const std::string& close) {
  const auto a = text.find(open), b = text.find(close, a);
  std::istringstream in(text.substr(a, b - a));
  std::string line;
  int n = -2;  // the rest of the opening tag's line, and the indent before the closing tag
  while (std::getline(in, line)) ++n;
  return n;
}

TEST(VtkImage, APlaneImageHasAFlatExtent) {
  Image im;
  im.nx = 3;
  im.ny = 2;
  im.origin_x = im.origin_y = 0.25;
  im.spacing = 0.5;
  im.fields = {{"density", 1, {1, 2, 3, 4, 5, 6}}};
  const std::string s = image_data(im);
  EXPECT_NE(s.find("WholeExtent=\"0 2 0 1 0 0\" Origin=\"0.25 0.25 0\" Spacing=\"0.5 0.5 0.5\""), std::string::npos) << s;
  EXPECT_NE(s.find("<Piece Extent=\"0 2 0 1 0 0\">"), std::string::npos);
  EXPECT_EQ(count_lines_between(s, "Name=\"density\"", "</DataArray>"), 6);
}

TEST(VtkImage, ABoxHasItsDepthAndOnePointPerNode) {
  Image im;
  im.nx = 2;
  im.ny = 3;
  im.nz = 4;
  im.origin_x = im.origin_y = im.origin_z = 0.05;
  im.spacing = 0.1;
  im.time = 1.5;
  im.fields = {{"velocity", 3, std::vector<double>(3 * 24, 0.5)}};
  const std::string s = image_data(im);
  EXPECT_NE(s.find("WholeExtent=\"0 1 0 2 0 3\" Origin=\"0.05 0.05 0.05\""), std::string::npos) << s;
  EXPECT_NE(s.find("<Piece Extent=\"0 1 0 2 0 3\">"), std::string::npos);
  EXPECT_EQ(count_lines_between(s, "Name=\"velocity\"", "</DataArray>"), 24);
  im.fields = {{"density", 1, std::vector<double>(6)}};  // a plane's worth
  EXPECT_THROW(image_data(im), std::invalid_argument);
}

// The box's vorticity: a rigid rotation u = W x r has curl 2W at every node, edges included (the
// differences are exact for a linear field); a periodic shear u_x = sin(k z) the central
// difference's k cos(k z) sin(k h) / (k h) across the seam; a plane field's z component is the
// plane's vorticity.
TEST(Vorticity, OfARotationIsTwiceItsAngularVelocityAndOfAPeriodicShearItsDifference) {
  const int n[3] = {4, 5, 6};
  const bool walls[3] = {false, false, false};
  const double h = 0.5;
  const double w[3] = {0.3, -0.2, 0.7};
  std::array<std::vector<double>, 3> v;
  for (auto& c : v) c.resize(120);
  for (int z = 0; z < 6; ++z)
    for (int y = 0; y < 5; ++y)
      for (int x = 0; x < 4; ++x) {
        const std::size_t i = x + 4 * (y + 5 * z);
        const double r[3] = {h * x - 1.0, h * y + 0.2, h * z - 0.4};
        v[0][i] = w[1] * r[2] - w[2] * r[1];
        v[1][i] = w[2] * r[0] - w[0] * r[2];
        v[2][i] = w[0] * r[1] - w[1] * r[0];
      }
  const std::vector<double> curl = vorticity(n, h, v, walls);
  for (std::size_t i = 0; i < 120; ++i)
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(curl[3 * i + a], 2.0 * w[a], 1e-12) << i << " " << a;

  const bool periodic[3] = {true, true, true};
  const double k = 2.0 * 3.141592653589793 / (6 * h);
  for (std::size_t i = 0; i < 120; ++i) {
    const int z = static_cast<int>(i / 20);
    v[0][i] = std::sin(k * h * z), v[1][i] = v[2][i] = 0.0;
  }
  const std::vector<double> shear = vorticity(n, h, v, periodic);
  for (std::size_t i = 0; i < 120; ++i) {
    const int z = static_cast<int>(i / 20);
    EXPECT_NEAR(shear[3 * i + 1], k * std::cos(k * h * z) * std::sin(k * h) / (k * h), 1e-12) << i;
    EXPECT_NEAR(shear[3 * i], 0.0, 1e-15);
    EXPECT_NEAR(shear[3 * i + 2], 0.0, 1e-15);
  }

  const int plane[3] = {4, 5, 1};
  const bool sides[3] = {true, false, false};
  std::array<std::vector<double>, 3> p{std::vector<double>(20), std::vector<double>(20), std::vector<double>(20, 0.0)};
  for (std::size_t i = 0; i < 20; ++i) p[0][i] = std::cos(0.7 * i), p[1][i] = std::sin(1.3 * i);
  const std::vector<double> as_box = vorticity(plane, h, p, sides);
  const std::vector<double> flat = vorticity(4, 5, h, p[0], p[1], true, false);
  for (std::size_t i = 0; i < 20; ++i) EXPECT_EQ(as_box[3 * i + 2], flat[i]) << i;
}

}  // namespace
}  // namespace ibdem::vtk
