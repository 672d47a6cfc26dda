// Shared geometric types: GLM vectors, rays, hits, boxes, and the Rgb alias.
// Everything here is header-only and allocation-free; it sits on every hot path.
#pragma once
#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace octgi {

using vec3 = glm::vec3;
using dvec3 = glm::dvec3;
using Rgb = glm::vec3;  // linear RGB; radiance, irradiance or power depending on context

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kInf = std::numeric_limits<float>::infinity();
inline constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
inline constexpr std::uint32_t kNoPrim = 0xffffffffu;
// Barycentric slack of the kd-tree triangle tests: a ray through a shared edge or vertex sees
// both neighbours instead of slipping between two rounding errors (no escapes through closed
// meshes); 1e-6 of a triangle is far below a pixel.
inline constexpr float kEdgeSlack = 1e-6f;

struct Ray {
  vec3 origin;
  vec3 dir;  // need not be normalized; t is in units of |dir|
  float tmin = 0.0f;
  float tmax = kInf;
};

struct Hit {
  float t = kInf;
  std::uint32_t prim = kNoPrim;
  float u = 0.0f, v = 0.0f;  // barycentrics of vertex 1 and vertex 2
  bool found() const { return prim != kNoPrim; }
};

// The accepted hit of a triangle test whose distance and barycentrics are scaled by a factor
// whose reciprocal is `inv` (the division waits until a hit is accepted).
inline bool take_hit(Hit& hit, float t_scaled, float u_scaled, float v_scaled, float inv, std::uint32_t prim) {
  hit.t = t_scaled * inv;
  hit.u = u_scaled * inv;
  hit.v = v_scaled * inv;
  hit.prim = prim;
  return true;
}

struct Aabb {
  vec3 lo{kInf};
  vec3 hi{-kInf};
  void extend(const vec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  void extend(const Aabb& b) {
    lo = glm::min(lo, b.lo);
    hi = glm::max(hi, b.hi);
  }
  bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  vec3 extent() const { return hi - lo; }
  float area() const {
    vec3 e = glm::max(hi - lo, vec3(0.0f));
    return 2.0f * (e.x * e.y + e.y * e.z + e.z * e.x);
  }
  int longest_axis() const {
    vec3 e = extent();
    return e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
  }
};

inline float max_component(const vec3& v) { return std::max(v.x, std::max(v.y, v.z)); }
inline float luminance(const Rgb& c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }
inline bool all_finite(const vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Orthonormal basis around unit n (Duff et al. 2017, "Building an orthonormal basis, revisited").
inline void orthonormal_basis(const vec3& n, vec3& t, vec3& b) {
  float sign = std::copysign(1.0f, n.z);
  float a = -1.0f / (sign + n.z);
  float c = n.x * n.y * a;
  t = vec3(1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x);
  b = vec3(c, sign + n.y * n.y * a, -n.y);
}

// Cosine-weighted direction about unit n from two uniforms (Malley's method); pdf = cos/pi.
inline vec3 cosine_direction(const vec3& n, float u1, float u2) {
  float r = std::sqrt(u1);
  float phi = 2.0f * kPi * u2;
  float x = r * std::cos(phi), y = r * std::sin(phi);
  float z = std::sqrt(std::max(0.0f, 1.0f - u1));
  vec3 t, b;
  orthonormal_basis(n, t, b);
  return glm::normalize(x * t + y * b + z * n);
}

// Uniform point on a triangle from two uniforms (barycentrics of v1, v2).
inline void uniform_triangle(float u1, float u2, float& b1, float& b2) {
  float s = std::sqrt(u1);
  b1 = 1.0f - s;
  b2 = u2 * s;
}

// Origin offset along the geometric normal that survives float rounding at any scene scale:
// a few ulps of the largest coordinate plus a tiny absolute floor.
inline vec3 offset_origin(const vec3& p, const vec3& n_toward) {
  float scale = std::max(max_component(glm::abs(p)), 1e-3f);
  return p + n_toward * (scale * 2e-5f);
}

}  // namespace octgi
