// 2-D vectors and small helpers. Points carry their frame in their name (monogram
// notation, docs/model.md): p_PC is point C (centre of mass) in part frame P, a_P a direction.
#pragma once

#include <Eigen/Core>

namespace tolgrasp {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

// z-component of the 3-D cross product (a, 0) x (b, 0): > 0 when b is counter-clockwise of a.
inline double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// a rotated by +90 degrees (counter-clockwise). For a CCW polygon edge direction this is the
// inward normal direction.
inline Vec2 LeftPerp(const Vec2& a) { return Vec2(-a.y(), a.x()); }

}  // namespace tolgrasp
