// Ray packets through the kd-tree: up to kRayLanes rays that share an origin (a pinhole
// camera's primary rays of a 4x4 pixel block, or of its rows with SSE alone: ray_packet.h)
// descend together, so a node is fetched and its split distances computed once for all of them
// in vector registers (Wald, Slusallek, Benthin and Wagner 2001, "Interactive rendering with
// coherent ray tracing", section 4.2).
// Each ray takes exactly its single-ray path (KdTree::traverse): at an inner node a lane goes
// to the near child, the far child or both by traverse's own three tests, and the packet visits
// a child if any lane does, the lanes that do not being masked out; a lane stops where its
// single-ray traversal would (its hit before the node's entry distance). A leaf's triangles
// are tested one at a time against all lanes where the test has that form
// (WaldPacketTest::intersect_rays), after the packet's frustum has dropped those no lane can
// hit (packet_frustum.h); else lane by lane with traverse's own test. Either takes, per ray,
// the hit traverse takes, so every ray's hit equals intersect()'s bit for bit. The near-far
// order must be the packet's common one: a lane whose order differs (its origin on the split
// plane, or rays of different origins) leaves the packet and is traced alone at the end.
// Cost per packet: one node visit per node any lane visits (about 30 vector operations) plus
// the leaf tests; for coherent rays the node visits are shared by all its rays. A primary ray
// meets about 100 leaf triangles (the SAH's leaves hold 16-20, priced as one packet test for a
// single ray), 75% of its time before the frustum cull, which keeps about a fifth of them
// (bench_tracers' primary_packet row). Figure 1's 4x4 blocks at 1024^2 (counted at 6e0d04d):
// 14.5 inner nodes, 4.8 leaves, 9.7 triangle packets and 25.4 sphere candidates per block;
// leaves take 57% of the time, setup 18%, nodes 18%. Only 12% of the candidates are hit by any
// ray, but an exact cull of them (vertices against the side planes, corner rays against the
// edge planes) kept 5.4 and cost as much as it saved (issue 13, session 18), so it is not here.
// Given the eye's windows (eye_windows.h, one table per render), a packet from that eye tests
// each triangle packet's image-plane rectangles instead of its spheres: 4 comparisons instead
// of 25 operations, and 40% fewer candidates (15.4 a block where both tests apply, against the
// spheres' 25.4: a sphere bounds a triangle loosely); the visualization with a store that
// answers at once (1024^2, 2 threads, the table's build included) ran 1.16x and 1.13x faster
// (median per-round ratio, two processes of 15 interleaved rounds).
#pragma once
#include <cstddef>

#include "tracer/accel/kdtree.h"
#include "tracer/accel/ray_packet.h"

namespace octgi {

namespace detail {
// Up to kRayLanes rays into lanes (structure of arrays): origin, direction, tmin and tmax. Unused
// lanes get a harmless ray (they stay out of every mask).
inline void load_ray_lanes(const Ray* rays, int n, RayLanes& out, raypacket::rfloat& tmax) {
  using namespace raypacket;
#if defined(__AVX2__) && !defined(__AVX512F__)
  // A Ray is eight floats, one 256-bit row; eight rows transposed in registers give the eight
  // fields' lanes. Field by field through stack arrays, each vector load of eight scalar stores
  // missed store forwarding: the visualization with a store that answers at once ran 1.05x
  // faster this way (1024^2, 1 and 2 threads, median per-round ratio of 21 interleaved rounds).
  static_assert(sizeof(Ray) == 32 && offsetof(Ray, dir) == 12 && offsetof(Ray, tmin) == 24 && offsetof(Ray, tmax) == 28);
  const __m256 unused = _mm256_setr_ps(0, 0, 0, 1, 1, 1, 0, 0);
  for (int h = 0; h < 2; ++h) {
    __m256 r[8];
    for (int i = 0; i < 8; ++i)
      r[i] = 8 * h + i < n ? _mm256_loadu_ps(reinterpret_cast<const float*>(rays + 8 * h + i)) : unused;
    const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
    const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
    const __m256 t4 = _mm256_unpacklo_ps(r[4], r[5]), t5 = _mm256_unpackhi_ps(r[4], r[5]);
    const __m256 t6 = _mm256_unpacklo_ps(r[6], r[7]), t7 = _mm256_unpackhi_ps(r[6], r[7]);
    const __m256 s0 = _mm256_shuffle_ps(t0, t2, 0x44), s1 = _mm256_shuffle_ps(t0, t2, 0xEE);
    const __m256 s2 = _mm256_shuffle_ps(t1, t3, 0x44), s3 = _mm256_shuffle_ps(t1, t3, 0xEE);
    const __m256 s4 = _mm256_shuffle_ps(t4, t6, 0x44), s5 = _mm256_shuffle_ps(t4, t6, 0xEE);
    const __m256 s6 = _mm256_shuffle_ps(t5, t7, 0x44), s7 = _mm256_shuffle_ps(t5, t7, 0xEE);
    // Field f of rows 0-3 in the low 128 bits, of rows 4-7 in the high.
    const __m256 field[8] = {_mm256_permute2f128_ps(s0, s4, 0x20), _mm256_permute2f128_ps(s1, s5, 0x20),
                             _mm256_permute2f128_ps(s2, s6, 0x20), _mm256_permute2f128_ps(s3, s7, 0x20),
                             _mm256_permute2f128_ps(s0, s4, 0x31), _mm256_permute2f128_ps(s1, s5, 0x31),
                             _mm256_permute2f128_ps(s2, s6, 0x31), _mm256_permute2f128_ps(s3, s7, 0x31)};
    auto put = [h](rfloat& v, __m256 x) { (h == 0 ? v.lo : v.hi) = static_cast<half_float>(x); };
    for (int a = 0; a < 3; ++a) put(out.o[a], field[a]), put(out.d[a], field[3 + a]);
    put(out.tmin, field[6]);
    put(tmax, field[7]);
  }
#else
  alignas(64) float o[3][kRayLanes], d[3][kRayLanes], tmin[kRayLanes], t_max[kRayLanes];
  for (int l = 0; l < kRayLanes; ++l) {
    const Ray r = l < n ? rays[l] : Ray{vec3(0.0f), vec3(1.0f), 0.0f, 0.0f};
    for (int a = 0; a < 3; ++a) o[a][l] = r.origin[a], d[a][l] = r.dir[a];
    t_max[l] = r.tmax, tmin[l] = r.tmin;
  }
  for (int a = 0; a < 3; ++a) out.o[a] = load(o[a]), out.d[a] = load(d[a]);
  out.tmin = load(tmin);
  tmax = load(t_max);
#endif
}
}  // namespace detail

template <class Test>
void KdTree<Test>::intersect_packet(const Ray* rays, Hit* hits, int n, const EyeWindows* eye) const {
  for (int first = 0; first < n; first += kRayLanes)
    intersect_lanes(rays + first, hits + first, std::min(kRayLanes, n - first), eye);
}

template <class Test>
void KdTree<Test>::intersect_lanes(const Ray* rays, Hit* hits, int n, const EyeWindows* eye) const {
  using namespace raypacket;
  RayLanes lanes_in;
  rfloat tmax_in;
  detail::load_ray_lanes(rays, n, lanes_in, tmax_in);
  unsigned live = (1u << n) - 1u;  // n <= kRayLanes <= 16
  const rfloat* O = lanes_in.o;
  const rfloat* D = lanes_in.d;
  // Lane by lane the scalar 1 / d (IEEE division is correctly rounded either way), in six
  // vector divisions instead of 48 scalar ones.
  const rfloat INV[3] = {1.0f / D[0], 1.0f / D[1], 1.0f / D[2]};
  HitLanes hit{tmax_in, rfloat{}, rfloat{}, broadcast_int(static_cast<std::int32_t>(kNoPrim))};
  // traverse's clip to the scene box for all lanes at once (the same operations lane by lane).
  rfloat t0 = lanes_in.tmin, t1 = hit.t;
  rint inside = lanes(live);
  for (int a = 0; a < 3; ++a) {
    const rfloat tn = (bounds_.lo[a] - O[a]) * INV[a], tf = (bounds_.hi[a] - O[a]) * INV[a];
    const rint swap = tn > tf;
    const rfloat near = select(swap, tf, tn), far = select(swap, tn, tf) * (1.0f + 4.0f * std::numeric_limits<float>::epsilon());
    t0 = select(near > t0, near, t0);
    t1 = select(far < t1, far, t1);
    inside &= ~(t0 > t1);
  }
  live = bits(inside);
  PacketFrustum frustum;
  PacketWindow window;
  bool windowed = false;
  if constexpr (kTriangleAgainstPacket) {
    windowed = eye != nullptr && eye->owner == this && eye->packet_window(lanes_in, live, window);
    if (!windowed) frustum.build(lanes_in, live);
  }
  struct Todo {
    rfloat t0, t1;
    std::uint32_t node;
    unsigned lanes;
  };
  Todo stack[64];
  int sp = 0;
  std::uint32_t index = 0;
  unsigned active = live, ended = 0, alone = 0;
  for (;;) {
    // traverse's "if (hit.t < t0) break", lane by lane: a lane that stops stays stopped.
    const unsigned stop = active & bits(hit.t < t0);
    ended |= stop;
    active &= ~stop;
    if (active != 0) {
      const KdNode& node = nodes_[index];
      if (!node.leaf()) {
        const int a = node.axis();
        const rfloat split = broadcast(node.split);
        const rfloat t_plane = (split - O[a]) * INV[a];
        const unsigned below = active & bits((O[a] < split) | ((O[a] == split) & (D[a] <= 0.0f)));
        if (below != 0 && below != active) {  // lanes of the other order go alone
          const unsigned odd = (below & (active & -active)) ? active & ~below : below;
          alone |= odd;
          ended |= odd;
          active &= ~odd;
        }
        const bool below_first = (below & active) != 0;
        const std::uint32_t first = node.children() + (below_first ? 0u : 1u);
        const std::uint32_t second = node.children() + (below_first ? 1u : 0u);
        const rint near_only = (t_plane > t1) | (t_plane <= 0.0f);
        const rint far_only = ~near_only & (t_plane < t0);
        const rint both = ~near_only & ~far_only;
        const unsigned go_near = active & bits(near_only | both), go_far = active & bits(far_only | both);
        if (go_far == 0) {
          index = first;
        } else if (go_near == 0) {
          index = second;
        } else {
          stack[sp++] = Todo{select(both, t_plane, t0), t1, second, go_far};
          t1 = select(both, t_plane, t1);
          index = first;
          active = go_near;
        }
        continue;
      }
      const Record* rec = records_.data() + node.first_ref;
      const std::uint32_t count = (node.count() + kLanes - 1) / kLanes;
      if constexpr (kTriangleAgainstPacket) {
        const rint mask = lanes(active);
        const TriangleSpheres* spheres = spheres_.data() + node.first_ref;
        for (std::uint32_t i = 0; i < count; ++i) {
          const unsigned candidates = windowed ? window.candidates((*eye)[node.first_ref + i])
                                      : frustum.valid() ? frustum.candidates(spheres[i]) : PacketFrustum::present(spheres[i]);
          if (candidates != 0) Test::intersect_rays(rec[i], lanes_in, mask, hit, candidates);
        }
      } else {
        for (unsigned m = active; m != 0; m &= m - 1) {
          const int l = __builtin_ctz(m);
          const float ol[3] = {O[0][l], O[1][l], O[2][l]}, dl[3] = {D[0][l], D[1][l], D[2][l]};
          Hit h{hit.t[l], static_cast<std::uint32_t>(hit.prim[l]), hit.u[l], hit.v[l]};
          for (std::uint32_t i = 0; i < count; ++i) Test::intersect(rec[i], ol, dl, lanes_in.tmin[l], h);
          set_lane(hit.t, l, h.t), set_lane(hit.u, l, h.u), set_lane(hit.v, l, h.v);
          set_lane(hit.prim, l, static_cast<std::int32_t>(h.prim));
        }
      }
    }
    if (sp == 0) break;
    --sp;
    index = stack[sp].node;
    active = stack[sp].lanes & ~ended;
    t0 = stack[sp].t0;
    t1 = stack[sp].t1;
  }
  // The lanes through memory once, not one extract (a branch on the half) per field and lane.
  alignas(64) float out_t[kRayLanes], out_u[kRayLanes], out_v[kRayLanes];
  alignas(64) std::int32_t out_prim[kRayLanes];
  store(out_t, hit.t), store(out_u, hit.u), store(out_v, hit.v), store(out_prim, hit.prim);
  for (int l = 0; l < n; ++l) {
    const std::uint32_t prim = static_cast<std::uint32_t>(out_prim[l]);
    hits[l] = Hit{prim == kNoPrim ? kInf : out_t[l], prim, out_u[l], out_v[l]};
  }
  for (unsigned m = alone; m != 0; m &= m - 1) hits[__builtin_ctz(m)] = intersect(rays[__builtin_ctz(m)]);
}

}  // namespace octgi
