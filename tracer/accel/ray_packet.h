// Ray packets: the rays of one vector, kRayLanes of them in structure-of-arrays vectors (GCC
// vector extensions, as in triangle_packets.h), and their running closest hits, for tests of
// one triangle against all of them (WaldPacketTest::intersect_rays) and the kd-tree's packet
// traversal (kdtree_packets.h).
// kRayLanes is the target's float register width, not the caller's packet: GCC lowers a
// comparison or a select of a vector wider than the target's registers lane by lane, through
// the stack (scalar compares, then partial stores read back whole, which stall store
// forwarding). With 16 lanes on AVX2 (Zen 3) the packet traversal traced 1.96 Mrays/s against
// the single-ray traversal's 6.77 (bench_tracers primary_packet, 1 thread). A caller's packet
// of kRayPacket rays (the gatherer's 4x4 pixel block) is traced as kRayPacket / kRayLanes
// vector packets.
#pragma once
#include <cstdint>
#include <cstring>
#if defined(__SSE__)
#include <immintrin.h>
#endif

namespace octgi {

inline constexpr int kRayPacket = 16;
#if defined(__AVX512F__)
inline constexpr int kRayLanes = 16;  // one zmm register per field
#elif defined(__AVX__)
inline constexpr int kRayLanes = 8;   // one ymm
#else
inline constexpr int kRayLanes = 4;   // one xmm (or the scalar fallback's four)
#endif
static_assert(kRayPacket % kRayLanes == 0);

namespace raypacket {

typedef float rfloat __attribute__((vector_size(4 * kRayLanes)));
typedef std::int32_t rint __attribute__((vector_size(4 * kRayLanes)));

// Bit l set where lane l of the comparison mask m is true (all ones).
inline unsigned bits(rint m) {
#if defined(__AVX512F__)
  return static_cast<unsigned>(_mm512_cmplt_epi32_mask((__m512i)m, _mm512_setzero_si512()));
#elif defined(__AVX__)
  return static_cast<unsigned>(_mm256_movemask_ps((__m256)m));
#elif defined(__SSE__)
  return static_cast<unsigned>(_mm_movemask_ps((__m128)m));
#else
  unsigned b = 0;
  for (int l = 0; l < kRayLanes; ++l) b |= static_cast<unsigned>(m[l] < 0) << l;
  return b;
#endif
}

// All ones in the lanes whose bit is set in b.
inline rint lanes(unsigned b) {
  rint bit;
  for (int l = 0; l < kRayLanes; ++l) bit[l] = static_cast<std::int32_t>(1u << l);
  return (bit & static_cast<std::int32_t>(b)) != 0;
}

inline rfloat broadcast(float x) { return x - rfloat{}; }  // x - (+0) is x, -0 included

inline rfloat load(const float* p) {
  rfloat v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

}  // namespace raypacket

// The rays of a packet, lane by lane: origin, direction, tmin.
struct RayLanes {
  raypacket::rfloat o[3], d[3], tmin;
};

// Each lane's closest hit so far: distance, barycentrics, primitive (as Hit).
struct HitLanes {
  raypacket::rfloat t, u, v;
  raypacket::rint prim;
};

}  // namespace octgi
