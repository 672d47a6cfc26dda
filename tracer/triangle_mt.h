// Moller-Trumbore ray/triangle test (Moller & Trumbore 1997, "Fast, minimum storage
// ray-triangle intersection"), with precomputed edges: 40-byte record. Cost: 1 division,
// two cross products, four dot products; one combined branch.
#pragma once
#include "tracer/math.h"
#include "tracer/scene.h"

namespace octgi {

struct MtTriangle {
  vec3 v0, e1, e2;
  std::uint32_t prim;
};
static_assert(sizeof(MtTriangle) == 40);

struct MtTest {
  using Record = MtTriangle;
  static constexpr const char* name = "kd_mt";

  static Record make(const Triangle& tri, std::uint32_t prim) {
    return Record{tri.v0, tri.v1 - tri.v0, tri.v2 - tri.v0, prim};
  }

  static bool intersect(const Record& r, const float* o, const float* d, float tmin, Hit& hit) {
    const vec3 dir(d[0], d[1], d[2]);
    const vec3 p = glm::cross(dir, r.e2);
    const float det = glm::dot(r.e1, p);
    const float inv = 1.0f / det;  // det == 0 gives inf/NaN, rejected below
    const vec3 s = vec3(o[0], o[1], o[2]) - r.v0;
    const float u = glm::dot(s, p) * inv;
    const vec3 q = glm::cross(s, r.e1);
    const float v = glm::dot(dir, q) * inv;
    const float t = glm::dot(r.e2, q) * inv;
    // Same single combined branch as WaldTest, so the comparison measures arithmetic, not
    // branch layout.
    const bool accept = (t < hit.t) & (t > tmin) & (u >= 0.0f) & (v >= 0.0f) & (u + v <= 1.0f);
    if (!accept) return false;
    hit.t = t;
    hit.prim = r.prim;
    hit.u = u;
    hit.v = v;
    return true;
  }
};

}  // namespace octgi
