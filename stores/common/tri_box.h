// Exact triangle / axis-aligned box overlap by the separating axis theorem
// (Akenine-Moller 2001, "Fast 3D triangle-box overlap testing"): 13 axes, the three box
// normals, the triangle normal and the nine edge cross products. Touching counts as overlap.
// Cost: at most 13 projections of 3 points; no allocation.
#pragma once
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

}  // namespace octgi
