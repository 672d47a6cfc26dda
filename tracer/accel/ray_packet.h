// Ray packets: kRayPacket rays in structure-of-arrays vectors (GCC vector extensions, as in
// triangle_packets.h) and their running closest hits, for tests of one triangle against all of
// them (WaldPacketTest::intersect_rays) and the kd-tree's packet traversal (kdtree_packets.h).
#pragma once
#include <cstdint>
#include <cstring>
#if defined(__AVX__)
#include <immintrin.h>
#endif

namespace octgi {

inline constexpr int kRayPacket = 16;

namespace raypacket {

typedef float rfloat __attribute__((vector_size(4 * kRayPacket)));
typedef std::int32_t rint __attribute__((vector_size(4 * kRayPacket)));

// Bit l set where lane l of the comparison mask m is true (all ones).
inline unsigned bits(rint m) {
#if defined(__AVX512F__)
  return static_cast<unsigned>(_mm512_cmplt_epi32_mask((__m512i)m, _mm512_setzero_si512()));
#elif defined(__AVX__)
  __m256 lo, hi;
  std::memcpy(&lo, &m, sizeof lo);
  std::memcpy(&hi, reinterpret_cast<const char*>(&m) + sizeof lo, sizeof hi);
  return static_cast<unsigned>(_mm256_movemask_ps(lo)) | static_cast<unsigned>(_mm256_movemask_ps(hi)) << 8;
#else
  unsigned b = 0;
  for (int l = 0; l < kRayPacket; ++l) b |= static_cast<unsigned>(m[l] < 0) << l;
  return b;
#endif
}

// All ones in the lanes whose bit is set in b.
inline rint lanes(unsigned b) {
  rint bit;
  for (int l = 0; l < kRayPacket; ++l) bit[l] = static_cast<std::int32_t>(1u << l);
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
