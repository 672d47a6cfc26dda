// Frustum culling of a leaf's triangles for a ray packet (the idea of Reshetov, Soupikov and
// Hurley 2005, "Multi-level ray tracing algorithm", and Benthin 2006: test what a whole packet
// can hit before testing its rays). The rays of a packet that share an origin O lie in a
// pyramid with apex O: the packet's directions projected on the plane perpendicular to their
// mean a give a rectangle [u_lo, u_hi] x [v_lo, v_hi], whose four sides are planes through O.
// Each triangle is bounded by its smallest enclosing sphere (c, r); a triangle whose sphere lies
// wholly outside one of the four planes cannot be hit by any ray of the packet, and is skipped.
// Why: the SAH prices a leaf by its triangle packets (kd-tree leaves of about 16-20 triangles,
// tested 16 at a time by one ray), so a primary ray meets about 100 triangles; tested one
// triangle against 16 rays, a 4x4 pixel block costs one 40-operation test per triangle of the
// union of its leaves (about 7 per ray). Most of those triangles lie beside the block: the cull
// is about 25 vector operations for 16 triangles.
// Exactness: the cull only skips triangles that no ray of the packet can hit, so each ray's hit
// is the one its own traversal takes. The sphere is enlarged by 1e-4 of its radius (rounding of
// its centre and radius), and a plane test by 1e-5 of the centre's distance (|w|_1 bounds |w|):
// the directions' rounding against the planes (a few eps), and Wald's test accepting points up
// to its edge slack outside a triangle (1e-6 of its size plus 4 eps of the ray origin's
// distance) are both far inside that margin. A packet whose rays do not share an origin, or
// spread more than 60 degrees from their mean, gets no frustum (every triangle is tested).
// Cost: the frustum once per packet (vector operations over its rays, a few scalar ones for the
// planes); per triangle packet about 25 vector operations; 16 bytes per triangle (4 floats).
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

#include "tracer/accel/ray_packet.h"
#include "tracer/accel/triangle_packets.h"

namespace octgi {

// The enclosing spheres of one triangle packet's triangles, lane for lane; unused lanes have
// radius -inf, outside every frustum.
struct alignas(64) TriangleSpheres {
  vfloat cx, cy, cz, r;

  static TriangleSpheres make(const std::vector<Triangle>& tris, const std::uint32_t* prims, int count) {
    TriangleSpheres s;
    for (int i = 0; i < kPacketLanes; ++i) {
      s.cx[i] = s.cy[i] = s.cz[i] = 0.0f;
      s.r[i] = -kInf;
      if (i >= count) continue;
      const Triangle& t = tris[prims[i]];
      // The radius from the rounded centre to the farthest vertex: a sphere holding the three
      // vertices holds the triangle.
      const vec3 c(smallest_sphere_centre(dvec3(t.v0), dvec3(t.v1), dvec3(t.v2)));
      const double reach = std::max({glm::length(dvec3(t.v0) - dvec3(c)), glm::length(dvec3(t.v1) - dvec3(c)),
                                     glm::length(dvec3(t.v2) - dvec3(c))});
      s.cx[i] = c.x, s.cy[i] = c.y, s.cz[i] = c.z;
      s.r[i] = static_cast<float>(reach * (1.0 + 1e-4));
    }
    return s;
  }

  // The centre of the smallest sphere holding a triangle: the longest edge's midpoint when the
  // opposite angle is right or obtuse, else the circumcentre (a degenerate triangle, all angles
  // acute by rounding: its bounding box's centre).
  static dvec3 smallest_sphere_centre(const dvec3& a, const dvec3& b, const dvec3& c) {
    auto obtuse_at = [](const dvec3& corner, const dvec3& p, const dvec3& q) { return glm::dot(p - corner, q - corner) <= 0.0; };
    if (obtuse_at(a, b, c)) return 0.5 * (b + c);
    if (obtuse_at(b, a, c)) return 0.5 * (a + c);
    if (obtuse_at(c, a, b)) return 0.5 * (a + b);
    const dvec3 ab = b - a, ac = c - a, n = glm::cross(ab, ac);
    const double n2 = glm::dot(n, n);
    if (!(n2 > 0.0)) return 0.5 * (glm::min(a, glm::min(b, c)) + glm::max(a, glm::max(b, c)));
    return a + (glm::dot(ab, ab) * glm::cross(ac, n) + glm::dot(ac, ac) * glm::cross(n, ab)) / (2.0 * n2);
  }
};

class PacketFrustum {
 public:
  // The pyramid of the rays in `live`; false (and no culling) where they do not share an
  // origin or spread too wide. The per-ray work is in vector registers, with no square root or
  // division per ray but one (a scalar pass in double cost a fifth of the packet's traversal).
  // Any axis a with a . D > 0 for every ray gives a valid pyramid, so the mean need not be of
  // unit directions.
  bool build(const RayLanes& rays, unsigned live) {
    using namespace raypacket;
    valid_ = false;
    if (live == 0) return false;
    const int first = __builtin_ctz(live);
    const rint in = lanes(live);
    const rint same = (rays.o[0] == broadcast(rays.o[0][first])) & (rays.o[1] == broadcast(rays.o[1][first])) &
                      (rays.o[2] == broadcast(rays.o[2][first]));
    if (bits(same & in) != live) return false;
    const rfloat zero = broadcast(0.0f);
    vec3 a(horizontal_sum(select(in, rays.d[0], zero)), horizontal_sum(select(in, rays.d[1], zero)),
           horizontal_sum(select(in, rays.d[2], zero)));
    if (!(glm::dot(a, a) > 0.0f) || !std::isfinite(glm::dot(a, a))) return false;
    a = glm::normalize(a);
    const vec3 u = glm::normalize(glm::cross(a, std::abs(a.x) < 0.5f ? vec3(1, 0, 0) : vec3(0, 1, 0))), v = glm::cross(a, u);
    auto dot = [&](const vec3& w) { return (rays.d[0] * w.x + rays.d[1] * w.y) + rays.d[2] * w.z; };
    const rfloat s = dot(a), len2 = (rays.d[0] * rays.d[0] + rays.d[1] * rays.d[1]) + rays.d[2] * rays.d[2];
    if ((bits(in & (s > 0.0f) & (4.0f * s * s > len2)) != live)) return false;  // within 60 degrees of a
    const rfloat pu = dot(u) / s, pv = dot(v) / s;
    float u_lo, u_hi, v_lo, v_hi;
    lane_range(pu, in, u_lo, u_hi);
    lane_range(pv, in, v_lo, v_hi);
    // Inward normals: (u_hi a - u) . D = s (u_hi - pu) >= 0, and so on.
    const vec3 normal[4] = {glm::normalize(u_hi * a - u), glm::normalize(u - u_lo * a), glm::normalize(v_hi * a - v),
                            glm::normalize(v - v_lo * a)};
    for (int i = 0; i < 4; ++i) {
      if (!std::isfinite(normal[i].x + normal[i].y + normal[i].z)) return false;
      for (int k = 0; k < 3; ++k) n_[i][k] = normal[i][k];
    }
    for (int k = 0; k < 3; ++k) o_[k] = rays.o[k][first];
    valid_ = true;
    return true;
  }
  bool valid() const { return valid_; }

  // Bit j: triangle j of the packet may be hit by a ray of the frustum (its sphere is not wholly
  // outside a side plane).
  unsigned candidates(const TriangleSpheres& s) const {
    using namespace packet;
    const vfloat wx = s.cx - splat(o_[0]), wy = s.cy - splat(o_[1]), wz = s.cz - splat(o_[2]);
    const vfloat reach = s.r + 1e-5f * (abs(wx) + abs(wy) + abs(wz));
    vint outside = (vint){};
    for (int i = 0; i < 4; ++i) {
      const vfloat dist = (splat(n_[i][0]) * wx + splat(n_[i][1]) * wy) + splat(n_[i][2]) * wz;
      outside |= dist < -reach;
    }
    return lane_mask(~outside);
  }
  // Bit j: lane j holds a triangle (no frustum: every triangle is a candidate).
  static unsigned present(const TriangleSpheres& s) { return packet::lane_mask(s.r >= 0.0f); }

 private:
  float o_[3] = {0, 0, 0};
  float n_[4][3] = {};
  bool valid_ = false;
};

}  // namespace octgi
