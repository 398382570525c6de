#pragma once
#include <Eigen/Core>

namespace ibdem {
using Vec2 = Eigen::Vector2d;

// z-component of the 2D cross product a x b.
inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
// omega e_z x r for a scalar angular velocity omega.
inline Vec2 cross(double omega, const Vec2& r) { return Vec2(-omega * r.y(), omega * r.x()); }
}  // namespace ibdem
