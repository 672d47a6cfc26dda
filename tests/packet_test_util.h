// Helpers shared by the packet culling tests (packet_frustum_test, eye_windows_test): rays as
// a packet's lanes, the tracer's own single-triangle Wald test as the judge of a hit, and
// targets on a triangle's vertices and edges.
#pragma once
#include "tracer/accel/kdtree.h"
#include "tracer/core/rng.h"

namespace octgi::test {

// The first n rays as vector lanes (the rest repeat ray 0); o and d hold the lanes' storage.
inline RayLanes lanes_of(const Ray* rays, int n, float o[3][kRayLanes], float d[3][kRayLanes]) {
  for (int l = 0; l < kRayLanes; ++l) {
    const Ray r = rays[l < n ? l : 0];
    for (int a = 0; a < 3; ++a) o[a][l] = r.origin[a], d[a][l] = r.dir[a];
  }
  using raypacket::load;
  return RayLanes{{load(o[0]), load(o[1]), load(o[2])}, {load(d[0]), load(d[1]), load(d[2])}, load(o[0])};
}

// Whether the kd_wald tracer's triangle test accepts the ray (edge slack included).
inline bool wald_hits(const Triangle& t, const Ray& r) {
  const WaldTriangle w = WaldTest::make(t, 0);
  Hit hit;
  hit.t = r.tmax;
  const float o[3] = {r.origin.x, r.origin.y, r.origin.z}, d[3] = {r.dir.x, r.dir.y, r.dir.z};
  return WaldTest::intersect(w, o, d, r.tmin, hit);
}

// A point of the triangle for lane `lane`'s ray: a quarter of the time a vertex (v0 or v1 by
// the lane's parity), a quarter on the edge v0-v1, a quarter on the edge v1-v2, else inside.
inline vec3 edge_biased_point(Pcg32& rng, const Triangle& tri, int lane) {
  float b1 = rng.uniform(), b2 = rng.uniform();
  if (b1 + b2 > 1.0f) b1 = 1.0f - b1, b2 = 1.0f - b2;
  const int kind = static_cast<int>(rng.next_u32() % 4);
  if (kind == 0) b1 = static_cast<float>(lane % 2), b2 = 0.0f;
  if (kind == 1) b2 = 0.0f;
  if (kind == 2) b2 = 1.0f - b1;
  return tri.v0 + b1 * (tri.v1 - tri.v0) + b2 * (tri.v2 - tri.v0);
}

}  // namespace octgi::test
