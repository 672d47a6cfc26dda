// Wald's optimized projection ray/triangle test (I. Wald, "Realtime Ray Tracing and Interactive
// Global Illumination", PhD thesis 2004, section 7.1). Per triangle a 48-byte record: the plane
// projected on its dominant axis k (n_u, n_v, n_d: normal divided by N_k, and N.A/N_k), and two
// 2D edge equations giving the barycentrics beta, gamma directly from the projected hit point.
//
// Derivation (done here, not copied; the thesis' printed t formula has a sign slip that other
// implementations flag): with P = O + tD on the plane P_k + n_u P_u + n_v P_v = n_d,
//   t = (n_d - O_k - n_u O_u - n_v O_v) / (D_k + n_u D_u + n_v D_v).
// With e1 = B - A and e2 = C - A projected to (u, v) and det = e1_u e2_v - e1_v e2_u:
//   beta  = ( e2_v P_u - e2_u P_v + (A_v e2_u - A_u e2_v)) / det
//   gamma = (-e1_v P_u + e1_u P_v + (A_u e1_v - A_v e1_u)) / det
// Cost: 1 division, about 10 multiply-adds, one combined branch.
#pragma once
#include "tracer/math.h"
#include "tracer/scene.h"

namespace octgi {

struct alignas(16) WaldTriangle {
  float n_u, n_v, n_d;
  std::uint32_t k;
  float b_nu, b_nv, b_d;
  std::uint32_t prim;
  float c_nu, c_nv, c_d;
  std::uint32_t pad;
};
static_assert(sizeof(WaldTriangle) == 48);

struct WaldTest {
  using Record = WaldTriangle;
  static constexpr const char* name = "kd_wald";

  static Record make(const Triangle& tri, std::uint32_t prim) {
    dvec3 a(tri.v0), b(tri.v1), c(tri.v2);
    dvec3 n = glm::cross(b - a, c - a);
    dvec3 an = glm::abs(n);
    int k = an.x >= an.y && an.x >= an.z ? 0 : (an.y >= an.z ? 1 : 2);
    int u = (k + 1) % 3, v = (k + 2) % 3;
    Record r{};
    r.k = static_cast<std::uint32_t>(k);
    r.n_u = static_cast<float>(n[u] / n[k]);
    r.n_v = static_cast<float>(n[v] / n[k]);
    r.n_d = static_cast<float>(glm::dot(n, a) / n[k]);
    dvec3 e1 = b - a, e2 = c - a;
    double det = e1[u] * e2[v] - e1[v] * e2[u];
    r.b_nu = static_cast<float>(e2[v] / det);
    r.b_nv = static_cast<float>(-e2[u] / det);
    r.b_d = static_cast<float>((a[v] * e2[u] - a[u] * e2[v]) / det);
    r.c_nu = static_cast<float>(-e1[v] / det);
    r.c_nv = static_cast<float>(e1[u] / det);
    r.c_d = static_cast<float>((a[u] * e1[v] - a[v] * e1[u]) / det);
    r.prim = prim;
    r.pad = 0;
    return r;
  }

  // Updates hit if this triangle is hit in (tmin, hit.t). o and d as arrays for indexed access.
  static bool intersect(const Record& r, const float* o, const float* d, float tmin, Hit& hit) {
    static constexpr std::uint32_t next[5] = {0, 1, 2, 0, 1};
    const std::uint32_t k = r.k, ku = next[k + 1], kv = next[k + 2];
    const float denom = d[k] + r.n_u * d[ku] + r.n_v * d[kv];
    const float t = (r.n_d - o[k] - r.n_u * o[ku] - r.n_v * o[kv]) / denom;
    const float hu = o[ku] + t * d[ku];
    const float hv = o[kv] + t * d[kv];
    const float beta = hu * r.b_nu + hv * r.b_nv + r.b_d;
    const float gamma = hu * r.c_nu + hv * r.c_nv + r.c_d;
    // One combined, well-predicted branch instead of four data-dependent ones; the comparisons
    // also reject the NaN t of a ray parallel to the plane.
    const bool accept = (t < hit.t) & (t > tmin) & (beta >= 0.0f) & (gamma >= 0.0f) & (beta + gamma <= 1.0f);
    if (!accept) return false;
    hit.t = t;
    hit.prim = r.prim;
    hit.u = beta;
    hit.v = gamma;
    return true;
  }
};

}  // namespace octgi
