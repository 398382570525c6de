#pragma once
// Markers on a sphere (issue: three dimensions, item 3): quasi-uniform points on the unit sphere
// from the Fibonacci (golden-angle spiral) lattice, each standing for an equal share of the
// surface.  Point k of n sits at height z_k = 1 - (2k + 1)/n and azimuth k * pi (3 - sqrt 5): the
// heights split the sphere into n bands of equal area (Archimedes), and the golden-angle azimuths
// keep neighbouring bands' points apart (Swinbank & Purser 2006, Q. J. R. Meteorol. Soc. 132,
// 1769; Gonzalez 2010, Math. Geosci. 42, 49).  A sphere of radius R with markers about h apart
// takes n = round(4 pi R^2 / h^2) of them, each with the area element 4 pi R^2 / n ~ h^2, the 3D
// counterpart of the disks' arc element Delta s = pi D / n (METHOD.md §2).

#include <vector>

#include <Eigen/Core>

namespace ibdem::ib {

// Markers about `spacing` apart on a sphere of radius `radius` (both in lattice units): at least 4.
int sphere_marker_count(double radius, double spacing = 1.0);

// The n unit directions of the Fibonacci lattice (n >= 1), in the order above.
std::vector<Eigen::Vector3d> sphere_marker_directions(int n);

// Area element of each of n markers on a sphere of radius `radius`: 4 pi R^2 / n.
double sphere_marker_area(double radius, int n);

}  // namespace ibdem::ib
