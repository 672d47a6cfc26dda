// Exact triangle / axis-aligned box overlap by the separating axis theorem
// (Akenine-Moller 2001, "Fast 3D triangle-box overlap testing"): 13 axes, the three box
// normals, the triangle normal and the nine edge cross products. Touching counts as overlap.
// Cost: at most 13 projections of 3 points; no allocation.
// triangle_boxes_overlap: the same test for 8 boxes of one size at once (an octree cell's
// children), lane by lane the same operations in the same order, so each lane's answer is the
// scalar test's bit for bit (the build is contraction-free); it stops once every lane is out.
#pragma once
#include <cstdint>

#include "tracer/accel/ray_packet.h"  // packet::abs
#include "tracer/core/math.h"

namespace octgi {

inline bool triangle_box_overlap(const vec3& box_center, const vec3& half, const vec3& a, const vec3& b,
                                 const vec3& c) {
  const vec3 v0 = a - box_center, v1 = b - box_center, v2 = c - box_center;
  // Box face normals: the triangle's bounds against the box.
  for (int i = 0; i < 3; ++i) {
    float lo = std::min(v0[i], std::min(v1[i], v2[i])), hi = std::max(v0[i], std::max(v1[i], v2[i]));
    if (lo > half[i] || hi < -half[i]) return false;
  }
  const vec3 e[3] = {v1 - v0, v2 - v1, v0 - v2};
  // Triangle plane (tested before the edge axes: it rejects most cells near big triangles).
  const vec3 n = glm::cross(e[0], e[1]);
  const float pr = half.x * std::abs(n.x) + half.y * std::abs(n.y) + half.z * std::abs(n.z);
  if (std::abs(glm::dot(n, v0)) > pr) return false;
  // Nine edge cross axes: axis = unit_i x e_j.
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3; ++i) {
      vec3 axis(0.0f);
      const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
      axis[i1] = -e[j][i2];
      axis[i2] = e[j][i1];
      const float p0 = glm::dot(axis, v0), p1 = glm::dot(axis, v1), p2 = glm::dot(axis, v2);
      const float r = half[i1] * std::abs(axis[i1]) + half[i2] * std::abs(axis[i2]);
      const float lo = std::min(p0, std::min(p1, p2)), hi = std::max(p0, std::max(p1, p2));
      if (lo > r || hi < -r) return false;
    }
  }
  return true;
}

namespace tribox {
typedef float f8 __attribute__((vector_size(32)));
typedef std::int32_t i8 __attribute__((vector_size(32)));
inline f8 min8(f8 a, f8 b) { return b < a ? b : a; }  // std::min(a, b) lane by lane
inline f8 max8(f8 a, f8 b) { return a < b ? b : a; }  // std::max(a, b)
inline unsigned mask8(i8 m) {
  unsigned out = 0;
  for (int l = 0; l < 8; ++l) out |= static_cast<unsigned>(m[l] != 0) << l;
  return out;
}
}  // namespace tribox

// Bit l: triangle (a, b, c) overlaps the box of centre (cx[l], cy[l], cz[l]) and half size
// `half`, as triangle_box_overlap decides it.
inline unsigned triangle_boxes_overlap(const tribox::f8 cx, const tribox::f8 cy, const tribox::f8 cz, const vec3& half,
                                       const vec3& a, const vec3& b, const vec3& c) {
  using namespace tribox;
  using packet::abs;
  const f8 v0[3] = {a.x - cx, a.y - cy, a.z - cz}, v1[3] = {b.x - cx, b.y - cy, b.z - cz},
           v2[3] = {c.x - cx, c.y - cy, c.z - cz};
  i8 out = (i8){};
  for (int i = 0; i < 3; ++i) {
    const f8 lo = min8(v0[i], min8(v1[i], v2[i])), hi = max8(v0[i], max8(v1[i], v2[i]));
    out |= (lo > half[i]) | (hi < -half[i]);
  }
  if (mask8(~out) == 0) return 0;
  const f8 e[3][3] = {{v1[0] - v0[0], v1[1] - v0[1], v1[2] - v0[2]},
                      {v2[0] - v1[0], v2[1] - v1[1], v2[2] - v1[2]},
                      {v0[0] - v2[0], v0[1] - v2[1], v0[2] - v2[2]}};
  // glm::cross(e0, e1) and glm::dot(n, v0), term by term.
  const f8 n[3] = {e[0][1] * e[1][2] - e[1][1] * e[0][2], e[0][2] * e[1][0] - e[1][2] * e[0][0],
                   e[0][0] * e[1][1] - e[1][0] * e[0][1]};
  const f8 pr = (half.x * abs(n[0]) + half.y * abs(n[1])) + half.z * abs(n[2]);
  out |= abs((n[0] * v0[0] + n[1] * v0[1]) + n[2] * v0[2]) > pr;
  if (mask8(~out) == 0) return 0;
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3; ++i) {
      const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
      f8 axis[3];
      axis[i] = (f8){};
      axis[i1] = -e[j][i2];
      axis[i2] = e[j][i1];
      auto dot = [&](const f8* v) { return (axis[0] * v[0] + axis[1] * v[1]) + axis[2] * v[2]; };
      const f8 p0 = dot(v0), p1 = dot(v1), p2 = dot(v2);
      const f8 r = half[i1] * abs(axis[i1]) + half[i2] * abs(axis[i2]);
      const f8 lo = min8(p0, min8(p1, p2)), hi = max8(p0, max8(p1, p2));
      out |= (lo > r) | (hi < -r);
    }
  }
  return mask8(~out);
}

}  // namespace octgi
