// Wald's optimized projection ray/triangle test (I. Wald, "Realtime Ray Tracing and Interactive
// Global Illumination", PhD thesis 2004, section 7.1). Per triangle a 48-byte record: the plane
// projected on its dominant axis k (n_u, n_v, n_d: normal divided by N_k, and N.A/N_k), and two
// 2D edge equations giving the barycentrics beta, gamma directly from the projected hit point.
//
// Derivation (done here and checked against Moller-Trumbore and Embree by tests, not taken from
// the thesis, whose printed t formula other implementations report as a typo): with P = O + tD on the plane N.(P - A) = 0 divided by N_k, and
// n_u = N_u/N_k, n_v = N_v/N_k,
//   t = ((A_k - O_k) + n_u (A_u - O_u) + n_v (A_v - O_v)) / (D_k + n_u D_u + n_v D_v).
// With e1 = B - A and e2 = C - A projected to (u, v), det = e1_u e2_v - e1_v e2_u, and the hit
// relative to A, h = (O - A) + tD projected:
//   beta  = ( e2_v h_u - e2_u h_v) / det,   gamma = (-e1_v h_u + e1_u h_v) / det.
// One deliberate change from the thesis: it folds A into constants (n_d = N.A/N_k, and
// offsets b_d, c_d), which subtracts numbers of the size of the coordinates and loses t and
// the barycentrics to cancellation far from the origin or at short range (1e-3 relative error
// at t = 0.01 in a 500-unit scene). Storing A in those three slots keeps the record at 48 bytes
// and costs three subtractions.
// The edge rounding-bound factors are precomputed into the record (the axis shares a word with
// the primitive id), so the record stays 48 bytes.
// Cost: about 16 multiply-adds and one combined branch; the division only on a hit.
#pragma once
#include <stdexcept>

#include "tracer/core/math.h"
#include "tracer/scene/scene.h"

namespace octgi {

struct alignas(16) WaldTriangle {
  float n_u, n_v, a_k;
  std::uint32_t k_prim;  // projection axis k in bits 30-31, primitive id in bits 0-29
  float b_nu, b_nv, a_u;
  float slack_u;  // edge rounding-bound factors 4 eps (|b_nu| + |c_nu|), 4 eps (|b_nv| + |c_nv|)
  float c_nu, c_nv, a_v;
  float slack_v;
  std::uint32_t axis() const { return k_prim >> 30; }
  std::uint32_t primitive() const { return k_prim & kPrimMask; }
  static constexpr std::uint32_t kPrimMask = (1u << 30) - 1;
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
    if (prim > WaldTriangle::kPrimMask) throw std::length_error("kd_wald: more than 2^30 triangles");
    r.k_prim = static_cast<std::uint32_t>(k) << 30 | prim;
    r.n_u = static_cast<float>(n[u] / n[k]);
    r.n_v = static_cast<float>(n[v] / n[k]);
    r.a_k = static_cast<float>(a[k]);
    r.a_u = static_cast<float>(a[u]);
    r.a_v = static_cast<float>(a[v]);
    dvec3 e1 = b - a, e2 = c - a;
    double det = e1[u] * e2[v] - e1[v] * e2[u];
    r.b_nu = static_cast<float>(e2[v] / det);
    r.b_nv = static_cast<float>(-e2[u] / det);
    r.c_nu = static_cast<float>(-e1[v] / det);
    r.c_nv = static_cast<float>(e1[u] / det);
    const float eps4 = 4.0f * std::numeric_limits<float>::epsilon();
    r.slack_u = eps4 * (std::abs(r.b_nu) + std::abs(r.c_nu));
    r.slack_v = eps4 * (std::abs(r.b_nv) + std::abs(r.c_nv));
    return r;
  }

  // Updates hit if this triangle is hit in (tmin, hit.t). o and d as arrays for indexed access.
  static bool intersect(const Record& r, const float* o, const float* d, float tmin, Hit& hit) {
    const Projected p = project(r, o, d);
    const float beta = p.hu * r.b_nu + p.hv * r.b_nv;
    const float gamma = p.hu * r.c_nu + p.hv * r.c_nv;
    // One combined branch: measured faster than the thesis' early exits, in traversal and in the
    // microbenchmark (their outcome is data-dependent and mispredicts); a parallel ray (scale 0)
    // fails the t comparisons.
    const bool accept = (p.t_scaled < hit.t * p.scale) & (p.t_scaled > tmin * p.scale) & (beta >= -p.slack) &
                        (gamma >= -p.slack) & (beta + gamma <= p.scale + p.slack);
    return accept && take_hit(hit, p.t_scaled, beta, gamma, 1.0f / p.scale, r.primitive());
  }

  // The thesis' order: exit as soon as the distance, then beta, then gamma fails. Same answers
  // as intersect(); kept for the microbenchmark, which times both forms.
  static bool intersect_early(const Record& r, const float* o, const float* d, float tmin, Hit& hit) {
    const Projected p = project(r, o, d);
    if (!((p.t_scaled < hit.t * p.scale) & (p.t_scaled > tmin * p.scale))) return false;
    const float beta = p.hu * r.b_nu + p.hv * r.b_nv;
    if (beta < -p.slack) return false;
    const float gamma = p.hu * r.c_nu + p.hv * r.c_nv;
    if (gamma < -p.slack || beta + gamma > p.scale + p.slack) return false;
    return take_hit(hit, p.t_scaled, beta, gamma, 1.0f / p.scale, r.primitive());
  }

 private:
  // The ray against the triangle's plane, in its projection: distance and hit point relative to
  // A, all scaled by |denom|.
  struct Projected {
    float t_scaled, hu, hv, scale, slack;
  };
  static Projected project(const Record& r, const float* o, const float* d) {
    static constexpr std::uint32_t next[5] = {0, 1, 2, 0, 1};
    const std::uint32_t k = r.axis(), ku = next[k + 1], kv = next[k + 2];
    const float du = o[ku] - r.a_u, dv = o[kv] - r.a_v;  // origin relative to vertex A
    const float denom = d[k] + r.n_u * d[ku] + r.n_v * d[kv];
    const float t_num = (r.a_k - o[k]) - r.n_u * du - r.n_v * dv;  // t = t_num / denom
    const float scale = std::abs(denom);
    // The sign of denom applied once, to t, by a multiply: flipping sign bits through integer
    // registers cost 9 domain-crossing instructions and made the test 30% slower in this VM's
    // slow phases. The hit point then follows from |denom|: hu = du |denom| + t_scaled d_u.
    const float t_scaled = t_num * std::copysign(1.0f, denom);
    // Rounding bound of beta and gamma: the hit point relative to A cancels |du|, |dv|-sized
    // terms, so a ray from far away (relative to the triangle) needs a wider edge tolerance, or
    // it slips between two neighbours through their shared edge. Scaled like beta and gamma.
    const float slack = scale * (kEdgeSlack + std::abs(du) * r.slack_u + std::abs(dv) * r.slack_v);
    return Projected{t_scaled, du * scale + t_scaled * d[ku], dv * scale + t_scaled * d[kv], scale, slack};
  }
};

}  // namespace octgi
