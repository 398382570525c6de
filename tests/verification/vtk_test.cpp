// VTK ImageData of a plane and of a box: the extents, origin and spacing in the header, one value
// (or one triple) per point in x-fastest order, and the size check.

#include "verification/run/vtk.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace ibdem::vtk
