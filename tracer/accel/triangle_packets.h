// Triangle packets: the triangles of one kd-tree leaf tested kPacketLanes at a time with one
// ray, in structure-of-arrays records (GCC vector extensions, so the compiler emits AVX-512,
// AVX2 or SSE for whatever -march allows; one intrinsic, lane_mask). Two flavours, the same
// arithmetic as their scalar tests lane by lane:
//   WaldPacketTest: Wald's projection test (triangle_wald.h). Each lane has its own projection
//     axis k, so the ray's k, u, v components are picked per lane with two blends each.
//   MtPacketTest: Moller-Trumbore (triangle_mt.h).
// Unused lanes of a leaf's last packet hold NaN, which fails every comparison. A packet hit
// takes the nearest accepted lane (the first on ties): the scalar loop's answer except for
// exactly equal distances. The division waits for an accepted lane, as in the scalar tests.
// A packet's accepted lanes become a scalar bit mask in one instruction where the ISA has one
// (AVX-512 vpcmpd into a mask register, AVX vmovmskps; the vector extensions have no such
// operation): the "any lane?" branch then waits for the compare alone, not for a four-level
// shuffle reduction (+3-4% rays/s for both tests).
// Cost per packet: about 50 vector operations for Wald (12 of them the per-lane axis blends),
// 60 for Moller-Trumbore, one branch; packets of 12 and 10 cache lines (ids read on a hit only).
#pragma once
#include <cmath>
#include <cstring>
#include <utility>
#if defined(__AVX__)
#include <immintrin.h>
#endif

#include "tracer/accel/ray_packet.h"
#include "tracer/accel/triangle_mt.h"
#include "tracer/accel/triangle_wald.h"

namespace octgi {

#if defined(__AVX512F__)
inline constexpr int kPacketLanes = 16;  // one zmm register per field
#else
inline constexpr int kPacketLanes = 8;   // one ymm (or two xmm) registers per field
#endif
typedef float vfloat __attribute__((vector_size(4 * kPacketLanes)));
typedef std::int32_t vint __attribute__((vector_size(4 * kPacketLanes)));

namespace packet {

// Lane permutations with compile-time indices: __builtin_shufflevector, which GCC (12+) and
// clang both provide (GCC's __builtin_shuffle is GCC-only).
template <std::size_t... I>
inline vfloat broadcast_lane0(vfloat v, std::index_sequence<I...>) { return __builtin_shufflevector(v, v, (I * 0)...); }

inline vfloat splat(float x) {  // a broadcast of lane 0 (0 + x would cost an add: it is not x for -0)
  const vfloat v = {x};
  return broadcast_lane0(v, std::make_index_sequence<kPacketLanes>{});
}
// abs, sign_bits, flip and the butterfly reductions: ray_packet.h, shared with the ray packets.
template <std::size_t... I>
constexpr vint lane_bits(std::index_sequence<I...>) { return vint{static_cast<std::int32_t>(1u << I)...}; }
using Lanes = std::make_index_sequence<kPacketLanes>;

// Bit i set where lane i of the comparison mask m is true (all ones).
inline unsigned lane_mask(vint m) {
#if defined(__AVX512F__)
  return static_cast<unsigned>(_mm512_cmplt_epi32_mask((__m512i)m, _mm512_setzero_si512()));
#elif defined(__AVX__)
  return static_cast<unsigned>(_mm256_movemask_ps((__m256)m));
#else
  constexpr vint bit = lane_bits(Lanes{});
  return static_cast<unsigned>(butterfly(m & bit, [](vint a, vint b) { return a | b; })[0]);
#endif
}
// Nearest accepted lane of t (the first of equal minima), without a per-lane branch.
inline int nearest(vint accept, vfloat t) {
  const vfloat m = accept ? t : splat(kInf);
  const vfloat lo = butterfly(m, [](vfloat a, vfloat b) { return a < b ? a : b; });
  return __builtin_ctz(lane_mask((m == lo) & accept));
}

// The hit update shared by both tests: distance and barycentrics were scaled by |denominator|.
inline bool take_nearest(vint accept, vfloat t, vfloat u, vfloat v, vfloat scale, const std::uint32_t* prim, Hit& hit) {
  if (lane_mask(accept) == 0) return false;
  const vfloat inv = 1.0f / scale;
  const int j = nearest(accept, t * inv);
  return take_hit(hit, t[j], u[j], v[j], inv[j], prim[j]);
}

// Fills a packet's lanes from up to kPacketLanes triangles; the rest get NaN.
template <class Packet, class Fill>
Packet make(const std::vector<Triangle>& tris, const std::uint32_t* prims, int count, Fill fill) {
  Packet p;
  std::memset(static_cast<void*>(&p), 0, sizeof p);
  for (int i = 0; i < kPacketLanes; ++i) {
    if (i < count) fill(p, i, tris[prims[i]], prims[i]);
    else fill(p, i, Triangle{vec3(kNaN), vec3(kNaN), vec3(kNaN)}, kNoPrim);
  }
  return p;
}

}  // namespace packet

struct alignas(64) WaldPacket {
  vfloat n_u, n_v, a_k, a_u, a_v, b_nu, b_nv, c_nu, c_nv;
  // Rounding-bound factors 4 eps (|b_nu| + |c_nu|) and 4 eps (|b_nv| + |c_nv|), never negative, so
  // their sign bits carry the lane's projection axis: slack_u's is k == 0, slack_v's k == 1 (a
  // packet one cache line shorter than with a separate axis field).
  vfloat slack_u, slack_v;
  std::uint32_t prim[kPacketLanes];
};

struct WaldPacketTest {
  using Record = WaldPacket;
  static constexpr int kLanes = kPacketLanes;
  static constexpr const char* name = "kd_wald";

  static Record make(const std::vector<Triangle>& tris, const std::uint32_t* prims, int count) {
    return packet::make<Record>(tris, prims, count, [](Record& p, int i, const Triangle& tri, std::uint32_t prim) {
      const bool pad = prim == kNoPrim;
      const WaldTriangle w = pad ? WaldTriangle{} : WaldTest::make(tri, prim);
      p.n_u[i] = w.n_u, p.n_v[i] = w.n_v, p.a_k[i] = pad ? kNaN : w.a_k, p.a_u[i] = w.a_u, p.a_v[i] = w.a_v;
      p.b_nu[i] = w.b_nu, p.b_nv[i] = w.b_nv, p.c_nu[i] = w.c_nu, p.c_nv[i] = w.c_nv;
      p.slack_u[i] = w.axis() == 0 ? -w.slack_u : w.slack_u;
      p.slack_v[i] = w.axis() == 1 ? -w.slack_v : w.slack_v;
      p.prim[i] = prim;
    });
  }

  static bool intersect(const Record& r, const float* o, const float* d, float tmin, Hit& hit) {
    using namespace packet;
    // Lane k picks (k, u, v) = (0, 1, 2), (1, 2, 0) or (2, 0, 1): two blends per component
    // (measured as fast as one variable permute each).
    const vint k0 = (vint)r.slack_u < 0, k1 = (vint)r.slack_v < 0;
    const vfloat o0 = splat(o[0]), o1 = splat(o[1]), o2 = splat(o[2]);
    const vfloat d0 = splat(d[0]), d1 = splat(d[1]), d2 = splat(d[2]);
    const vfloat ok = k0 ? o0 : (k1 ? o1 : o2), ou = k0 ? o1 : (k1 ? o2 : o0), ov = k0 ? o2 : (k1 ? o0 : o1);
    const vfloat dk = k0 ? d0 : (k1 ? d1 : d2), du_ = k0 ? d1 : (k1 ? d2 : d0), dv_ = k0 ? d2 : (k1 ? d0 : d1);
    const vfloat du = ou - r.a_u, dv = ov - r.a_v;
    const vfloat denom = dk + r.n_u * du_ + r.n_v * dv_;
    const vfloat t_num = (r.a_k - ok) - r.n_u * du - r.n_v * dv;
    // Everything scaled by |denom|: the sign flipped once, on t (hu = du |denom| + t_scaled du_).
    const vfloat scale = abs(denom);
    const vfloat t_scaled = flip(t_num, sign_bits(denom));
    const vfloat hu = du * scale + t_scaled * du_;
    const vfloat hv = dv * scale + t_scaled * dv_;
    const vfloat beta = hu * r.b_nu + hv * r.b_nv;
    const vfloat gamma = hu * r.c_nu + hv * r.c_nv;
    // |du| |slack_u| = |du slack_u|: one abs per term (the slack factors' sign bits carry k).
    const vfloat slack = scale * (kEdgeSlack + (abs(du * r.slack_u) + abs(dv * r.slack_v)));
    // Both must clear -slack; a NaN in either fails the sum's test below.
    const vfloat least = beta < gamma ? beta : gamma;
    const vint accept = (t_scaled < hit.t * scale) & (t_scaled > tmin * scale) & (least >= -slack) &
                        (beta + gamma <= scale + slack);
    return take_nearest(accept, t_scaled, beta, gamma, scale, r.prim, hit);
  }

  // The record's triangles one by one, each against all rays of a packet (the lanes in
  // `active`): per (ray, triangle) the arithmetic of intersect() above, and per ray the hit
  // intersect() would take from this record (the nearest accepted triangle, the first on ties,
  // accepted against the hit before the record), so a ray's hit is the same bit for bit.
  // About 40 vector operations per triangle for all 16 rays, against 50 per ray and record.
  // Only the triangles in `triangles` (bit j: lane j) are tested, in lane order.
  static void intersect_rays(const Record& r, const RayLanes& ray, raypacket::rint active, HitLanes& hit, unsigned triangles) {
    using namespace packet;
    using namespace raypacket;
    const rfloat inf = broadcast(kInf);
    rfloat best = inf, best_t = inf, best_u = inf, best_v = inf, best_inv = inf;
    rint best_prim = broadcast_int(static_cast<std::int32_t>(kNoPrim)), taken = rint{};
    for (unsigned left = triangles; left != 0; left &= left - 1) {
      const int j = __builtin_ctz(left);
      const int k = std::signbit(r.slack_u[j]) ? 0 : (std::signbit(r.slack_v[j]) ? 1 : 2);  // as k0, k1 above
      const int ua = k == 2 ? 0 : k + 1, va = k == 0 ? 2 : k - 1;
      const rfloat ok = ray.o[k], ou = ray.o[ua], ov = ray.o[va];
      const rfloat dk = ray.d[k], du_ = ray.d[ua], dv_ = ray.d[va];
      const rfloat n_u = broadcast(r.n_u[j]), n_v = broadcast(r.n_v[j]);
      const rfloat du = ou - broadcast(r.a_u[j]), dv = ov - broadcast(r.a_v[j]);
      const rfloat denom = dk + n_u * du_ + n_v * dv_;
      const rfloat t_num = (broadcast(r.a_k[j]) - ok) - n_u * du - n_v * dv;
      const rfloat scale = abs(denom);
      const rfloat t_scaled = flip(t_num, sign_bits(denom));
      const rfloat hu = du * scale + t_scaled * du_;
      const rfloat hv = dv * scale + t_scaled * dv_;
      const rfloat beta = hu * broadcast(r.b_nu[j]) + hv * broadcast(r.b_nv[j]);
      const rfloat gamma = hu * broadcast(r.c_nu[j]) + hv * broadcast(r.c_nv[j]);
      const rfloat slack =
          scale * (kEdgeSlack + (abs(du * broadcast(r.slack_u[j])) + abs(dv * broadcast(r.slack_v[j]))));
      const rfloat least = select(beta < gamma, beta, gamma);
      const rint accept = active & (t_scaled < hit.t * scale) & (t_scaled > ray.tmin * scale) & (least >= -slack) &
                          (beta + gamma <= scale + slack);
      if (bits(accept) == 0) continue;
      const rfloat inv = 1.0f / scale;
      const rfloat t = t_scaled * inv;
      const rint take = accept & ((t < best) | ~taken);
      best = select(take, t, best);
      best_t = select(take, t_scaled, best_t);
      best_u = select(take, beta, best_u);
      best_v = select(take, gamma, best_v);
      best_inv = select(take, inv, best_inv);
      best_prim = select(take, broadcast_int(static_cast<std::int32_t>(r.prim[j])), best_prim);
      taken |= take;
    }
    hit.t = select(taken, best_t * best_inv, hit.t);
    hit.u = select(taken, best_u * best_inv, hit.u);
    hit.v = select(taken, best_v * best_inv, hit.v);
    hit.prim = select(taken, best_prim, hit.prim);
  }
};


struct alignas(64) MtPacket {
  vfloat v0x, v0y, v0z, e1x, e1y, e1z, e2x, e2y, e2z;
  std::uint32_t prim[kPacketLanes];
};

struct MtPacketTest {
  using Record = MtPacket;
  static constexpr int kLanes = kPacketLanes;
  static constexpr const char* name = "kd_mt";

  static Record make(const std::vector<Triangle>& tris, const std::uint32_t* prims, int count) {
    return packet::make<Record>(tris, prims, count, [](Record& p, int i, const Triangle& tri, std::uint32_t prim) {
      const MtTriangle m = MtTest::make(tri, prim);
      p.v0x[i] = m.v0.x, p.v0y[i] = m.v0.y, p.v0z[i] = m.v0.z;
      p.e1x[i] = m.e1.x, p.e1y[i] = m.e1.y, p.e1z[i] = m.e1.z;
      p.e2x[i] = m.e2.x, p.e2y[i] = m.e2.y, p.e2z[i] = m.e2.z;
      p.prim[i] = prim;
    });
  }

  static bool intersect(const Record& r, const float* o, const float* d, float tmin, Hit& hit) {
    using namespace packet;
    const vfloat dx = splat(d[0]), dy = splat(d[1]), dz = splat(d[2]);
    const vfloat px = dy * r.e2z - dz * r.e2y, py = dz * r.e2x - dx * r.e2z, pz = dx * r.e2y - dy * r.e2x;
    const vfloat det = (r.e1x * px + r.e1y * py) + r.e1z * pz;
    const vint sign = sign_bits(det);
    const vfloat scale = abs(det);
    const vfloat sx = o[0] - r.v0x, sy = o[1] - r.v0y, sz = o[2] - r.v0z;
    const vfloat u = flip((sx * px + sy * py) + sz * pz, sign);
    const vfloat qx = sy * r.e1z - sz * r.e1y, qy = sz * r.e1x - sx * r.e1z, qz = sx * r.e1y - sy * r.e1x;
    const vfloat v = flip((dx * qx + dy * qy) + dz * qz, sign);
    const vfloat t = flip((r.e2x * qx + r.e2y * qy) + r.e2z * qz, sign);
    const float eps4 = 4.0f * std::numeric_limits<float>::epsilon();
    const vfloat slack_u = scale * kEdgeSlack + eps4 * ((abs(sx) * abs(px) + abs(sy) * abs(py)) + abs(sz) * abs(pz));
    const vfloat slack_v = scale * kEdgeSlack + eps4 * ((abs(dx) * abs(qx) + abs(dy) * abs(qy)) + abs(dz) * abs(qz));
    const vint accept = (t < hit.t * scale) & (t > tmin * scale) & (u >= -slack_u) & (v >= -slack_v) &
                        (u + v <= scale + slack_u + slack_v);
    return take_nearest(accept, t, u, v, scale, r.prim, hit);
  }
};

}  // namespace octgi
