#include "verification/run/vtk.hpp"

#include <array>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace ibdem::vtk {

std::string image_data(const Image& im) {
  const std::size_t points =
      static_cast<std::size_t>(im.nx) * static_cast<std::size_t>(im.ny) * static_cast<std::size_t>(im.nz);
  for (const auto& f : im.fields)
    if (f.values.size() != points * static_cast<std::size_t>(f.components) || (f.components != 1 && f.components != 3))
      throw std::invalid_argument("vtk field '" + f.name + "' has " + std::to_string(f.values.size()) +
                                  " values for " + std::to_string(points) + " points");
  std::string out;
  out.reserve(points * 16 * (1 + im.fields.size()));
  char buf[256];
  out += "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\">\n";
  std::snprintf(buf, sizeof buf,
                "  <ImageData WholeExtent=\"0 %d 0 %d 0 %d\" Origin=\"%.10g %.10g %.10g\" Spacing=\"%.10g %.10g %.10g\">\n",
                im.nx - 1, im.ny - 1, im.nz - 1, im.origin_x, im.origin_y, im.origin_z, im.spacing, im.spacing,
                im.spacing);
  out += buf;
  std::snprintf(buf, sizeof buf,
                "    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
                "format=\"ascii\">%.10g</DataArray>\n    </FieldData>\n",
                im.time);
  out += buf;
  std::snprintf(buf, sizeof buf, "    <Piece Extent=\"0 %d 0 %d 0 %d\">\n      <PointData>\n", im.nx - 1, im.ny - 1,
                im.nz - 1);
  out += buf;
  for (const auto& f : im.fields) {
    std::snprintf(buf, sizeof buf,
                  "        <DataArray type=\"Float64\" Name=\"%s\" NumberOfComponents=\"%d\" format=\"ascii\">\n",
                  f.name.c_str(), f.components);
    out += buf;
    if (f.components == 1) {
      for (std::size_t i = 0; i < points; ++i) {
        std::snprintf(buf, sizeof buf, "%.7g\n", f.values[i]);
        out += buf;
      }
    } else {
      for (std::size_t i = 0; i < points; ++i) {
        std::snprintf(buf, sizeof buf, "%.7g %.7g %.7g\n", f.values[3 * i], f.values[3 * i + 1], f.values[3 * i + 2]);
        out += buf;
      }
    }
    out += "        </DataArray>\n";
  }
  out += "      </PointData>\n    </Piece>\n  </ImageData>\n</VTKFile>\n";
  return out;
}

std::string collection(const std::vector<std::pair<double, std::string>>& snapshots) {
  std::ostringstream s;
  s << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n  <Collection>\n";
  char buf[64];
  for (const auto& [t, file] : snapshots) {
    std::snprintf(buf, sizeof buf, "%.10g", t);
    s << "    <DataSet timestep=\"" << buf << "\" part=\"0\" file=\"" << file << "\"/>\n";
  }
  s << "  </Collection>\n</VTKFile>\n";
  return s.str();
}

namespace {

// Derivative along one axis at index i of n_axis nodes: central, one-sided at an edge, wrapped if
// periodic; value(k) is the field at index k along the axis.
template <class Value>
double derivative(double h, int i, int n_axis, bool periodic, Value&& value) {
  if (n_axis < 2) return 0.0;
  if (periodic) return (value((i + 1) % n_axis) - value((i - 1 + n_axis) % n_axis)) / (2 * h);
  if (i == 0) return (value(1) - value(0)) / h;
  if (i == n_axis - 1) return (value(n_axis - 1) - value(n_axis - 2)) / h;
  return (value(i + 1) - value(i - 1)) / (2 * h);
}

}  // namespace

std::vector<double> vorticity(int nx, int ny, double h, const std::vector<double>& ux,
                              const std::vector<double>& uy, bool periodic_x, bool periodic_y) {
  const std::size_t n = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  if (ux.size() != n || uy.size() != n) throw std::invalid_argument("vorticity: field size mismatch");
  std::vector<double> w(n, 0.0);
  auto at = [&](const std::vector<double>& f, int x, int y) { return f[static_cast<std::size_t>(y) * nx + x]; };
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const double dvdx = derivative(h, x, nx, periodic_x, [&](int k) { return at(uy, k, y); });
      const double dudy = derivative(h, y, ny, periodic_y, [&](int k) { return at(ux, x, k); });
      w[static_cast<std::size_t>(y) * nx + x] = dvdx - dudy;
    }
  return w;
}

std::vector<double> vorticity(const int n[3], double h, const std::array<std::vector<double>, 3>& v,
                              const bool periodic[3]) {
  const std::size_t cells = static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1]) * static_cast<std::size_t>(n[2]);
  for (const auto& c : v)
    if (c.size() != cells) throw std::invalid_argument("vorticity: field size mismatch");
  std::vector<double> w(3 * cells, 0.0);
  const std::size_t stride[3] = {1, static_cast<std::size_t>(n[0]), static_cast<std::size_t>(n[0]) * n[1]};
  for (int z = 0; z < n[2]; ++z)
    for (int y = 0; y < n[1]; ++y)
      for (int x = 0; x < n[0]; ++x) {
        const int at[3] = {x, y, z};
        const std::size_t i = x + stride[1] * y + stride[2] * z;
        // d v[c] / d x_axis at this node.
        const auto d = [&](int c, int axis) {
          const std::size_t base = i - stride[axis] * at[axis];
          return derivative(h, at[axis], n[axis], periodic[axis], [&](int k) { return v[c][base + stride[axis] * k]; });
        };
        w[3 * i] = d(2, 1) - d(1, 2);
        w[3 * i + 1] = d(0, 2) - d(2, 0);
        w[3 * i + 2] = d(1, 0) - d(0, 1);
      }
  return w;
}

}  // namespace ibdem::vtk
