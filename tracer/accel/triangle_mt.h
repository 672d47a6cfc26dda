// Moller-Trumbore ray/triangle test (Moller & Trumbore 1997, "Fast, minimum storage
// ray-triangle intersection"), with precomputed edges: 40-byte record. Cost: 1 division on a hit only,
// two cross products, four dot products; one combined branch.
#pragma once
#include "tracer/core/math.h"
#include "tracer/scene/scene.h"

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

  // The paper's order: exit as soon as u, then v, then the distance fails. Same answers as
  // intersect(); kept for the microbenchmark, which times both forms (this one is slower).
  static bool intersect_early(const Record& r, const float* o, const float* d, float tmin, Hit& hit) {
    const vec3 dir(d[0], d[1], d[2]);
    const vec3 p = glm::cross(dir, r.e2);
    const float det = glm::dot(r.e1, p);
    const float sign = std::copysign(1.0f, det), scale = std::abs(det);
    const vec3 s = vec3(o[0], o[1], o[2]) - r.v0;
    const float u = glm::dot(s, p) * sign;
    const float eps4 = 4.0f * std::numeric_limits<float>::epsilon();
    const float slack_u = scale * kEdgeSlack + eps4 * glm::dot(glm::abs(s), glm::abs(p));
    if (!((u >= -slack_u) & (u <= scale + slack_u))) return false;
    const vec3 q = glm::cross(s, r.e1);
    const float v = glm::dot(dir, q) * sign;
    const float slack_v = scale * kEdgeSlack + eps4 * glm::dot(glm::abs(dir), glm::abs(q));
    if (v < -slack_v || u + v > scale + slack_u + slack_v) return false;
    const float t = glm::dot(r.e2, q) * sign;
    if (!((t < hit.t * scale) & (t > tmin * scale))) return false;
    return take_hit(hit, t, u, v, 1.0f / scale, r.prim);
  }

  static bool intersect(const Record& r, const float* o, const float* d, float tmin, Hit& hit) {
    const vec3 dir(d[0], d[1], d[2]);
    const vec3 p = glm::cross(dir, r.e2);
    const float det = glm::dot(r.e1, p);
    // Scaled by |det| so the division waits for an accepted hit (as in Moller & Trumbore's
    // culling variant), the same deferral WaldTest uses.
    const float sign = std::copysign(1.0f, det), scale = std::abs(det);
    const vec3 s = vec3(o[0], o[1], o[2]) - r.v0;
    const float u = glm::dot(s, p) * sign;
    const vec3 q = glm::cross(s, r.e1);
    const float v = glm::dot(dir, q) * sign;
    const float t = glm::dot(r.e2, q) * sign;
    // Rounding bound of u and v (|s|.|p| and |d|.|q| sized terms cancel), as in WaldTest.
    const float eps4 = 4.0f * std::numeric_limits<float>::epsilon();
    const float slack_u = scale * kEdgeSlack + eps4 * glm::dot(glm::abs(s), glm::abs(p));
    const float slack_v = scale * kEdgeSlack + eps4 * glm::dot(glm::abs(dir), glm::abs(q));
    const bool accept = (t < hit.t * scale) & (t > tmin * scale) & (u >= -slack_u) & (v >= -slack_v) &
                        (u + v <= scale + slack_u + slack_v);
    return accept && take_hit(hit, t, u, v, 1.0f / scale, r.prim);
  }
};

}  // namespace octgi
