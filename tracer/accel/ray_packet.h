// Ray packets: kRayLanes rays in structure-of-arrays vectors (GCC vector extensions, as in
// triangle_packets.h) and their running closest hits, for tests of one triangle against all of
// them (WaldPacketTest::intersect_rays) and the kd-tree's packet traversal (kdtree_packets.h).
// A vector no wider than the target's registers: GCC lowers a comparison or a select of a
// vector wider than its registers lane by lane, through the stack (scalar compares, then
// partial stores read back whole, which stall store forwarding): a 16-lane vector on AVX2
// (Zen 3) made the packet traversal trace 1.96 Mrays/s against the single ray's 6.77. So with
// AVX-512 a packet is one 16-lane register per field; with AVX2 two 8-lane halves, a small
// struct whose operators work half by half (and select() for a vector's `m ? a : b`); with SSE
// alone (or AVX without AVX2) one 4-lane register, and the caller's 16 rays are cut into 4
// such packets.
#pragma once
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>
#if defined(__SSE__)
#include <immintrin.h>
#endif

namespace octgi {

inline constexpr int kRayPacket = 16;  // rays of a caller's packet (the gatherer's 4x4 block)
#if defined(__AVX2__)
inline constexpr int kRayLanes = 16;  // AVX-512: one zmm a field; AVX2: two ymm halves
#else
inline constexpr int kRayLanes = 4;   // one xmm (or the scalar fallback's four)
#endif
static_assert(kRayPacket % kRayLanes == 0);

namespace packet {
// Sign-bit arithmetic for any GCC float vector (triangle packets, ray packets and their halves);
// the int vector of the same width is the type of a comparison, x < x.
template <class F>
inline F abs(F x) { return (F)((decltype(x < x))x & 0x7fffffff); }
template <class F>
inline auto sign_bits(F x) { return (decltype(x < x))x & static_cast<std::int32_t>(0x80000000u); }
template <class F, class I>
inline F flip(F x, I sign) { return (F)((I)x ^ sign); }

// Horizontal reductions of any GCC vector of 32-bit lanes by log2(lanes) butterfly shuffles
// with compile-time lane indices (__builtin_shufflevector, which GCC 12+ and clang both
// provide): every lane ends with op over all lanes.
template <int S, class V, std::size_t... I>
inline V swap_lanes(V v, std::index_sequence<I...>) { return __builtin_shufflevector(v, v, (I ^ S)...); }
template <int S = 0, class V, class Op>
V butterfly(V x, Op op) {
  constexpr int kWidth = static_cast<int>(sizeof(V) / 4);
  constexpr int kStep = S == 0 ? kWidth / 2 : S;
  const V r = op(x, swap_lanes<kStep>(x, std::make_index_sequence<kWidth>{}));
  if constexpr (kStep == 1) return r;
  else return butterfly<kStep / 2>(r, op);
}
}  // namespace packet

namespace raypacket {

#if defined(__AVX2__) && !defined(__AVX512F__)
typedef float half_float __attribute__((vector_size(32)));
typedef std::int32_t half_int __attribute__((vector_size(32)));

struct rint {
  half_int lo, hi;
  std::int32_t operator[](int l) const { return l < 8 ? lo[l] : hi[l - 8]; }
};
struct rfloat {
  half_float lo, hi;
  float operator[](int l) const { return l < 8 ? lo[l] : hi[l - 8]; }
};

#define OCTGI_HALVES(R, A, B, op, a_lo, a_hi, b_lo, b_hi) \
  inline R operator op(A a, B b) { return R{a_lo op b_lo, a_hi op b_hi}; }
#define OCTGI_FLOAT_OP(R, op)                                       \
  OCTGI_HALVES(R, rfloat, rfloat, op, a.lo, a.hi, b.lo, b.hi)       \
  OCTGI_HALVES(R, rfloat, float, op, a.lo, a.hi, b, b)              \
  OCTGI_HALVES(R, float, rfloat, op, a, a, b.lo, b.hi)
OCTGI_FLOAT_OP(rfloat, +)
OCTGI_FLOAT_OP(rfloat, -)
OCTGI_FLOAT_OP(rfloat, *)
OCTGI_FLOAT_OP(rfloat, /)
OCTGI_FLOAT_OP(rint, <)
OCTGI_FLOAT_OP(rint, >)
OCTGI_FLOAT_OP(rint, <=)
OCTGI_FLOAT_OP(rint, >=)
OCTGI_FLOAT_OP(rint, ==)
OCTGI_HALVES(rint, rint, rint, &, a.lo, a.hi, b.lo, b.hi)
OCTGI_HALVES(rint, rint, rint, |, a.lo, a.hi, b.lo, b.hi)
OCTGI_HALVES(rint, rint, std::int32_t, &, a.lo, a.hi, b, b)
OCTGI_HALVES(rint, rint, std::int32_t, ^, a.lo, a.hi, b, b)
OCTGI_HALVES(rint, rint, std::int32_t, !=, a.lo, a.hi, b, b)
#undef OCTGI_FLOAT_OP
#undef OCTGI_HALVES
inline rfloat operator-(rfloat a) { return rfloat{-a.lo, -a.hi}; }
inline rint operator~(rint a) { return rint{~a.lo, ~a.hi}; }
inline rint& operator&=(rint& a, rint b) { return a = a & b; }
inline rint& operator|=(rint& a, rint b) { return a = a | b; }

// m ? a : b lane by lane (m all ones or all zeros per lane).
inline rfloat select(rint m, rfloat a, rfloat b) { return rfloat{m.lo ? a.lo : b.lo, m.hi ? a.hi : b.hi}; }
inline rint select(rint m, rint a, rint b) { return rint{m.lo ? a.lo : b.lo, m.hi ? a.hi : b.hi}; }
inline void set_lane(rfloat& v, int l, float x) {
  if (l < 8) v.lo[l] = x;
  else v.hi[l - 8] = x;
}
inline void set_lane(rint& v, int l, std::int32_t x) {
  if (l < 8) v.lo[l] = x;
  else v.hi[l - 8] = x;
}
inline rfloat broadcast(float x) { return rfloat{x - half_float{}, x - half_float{}}; }  // x - (+0) is x, -0 included
inline rint broadcast_int(std::int32_t x) { return rint{half_int{} + x, half_int{} + x}; }
// The packet:: sign-bit arithmetic, half by half.
inline rfloat abs(rfloat x) { return rfloat{packet::abs(x.lo), packet::abs(x.hi)}; }
inline rint sign_bits(rfloat x) { return rint{packet::sign_bits(x.lo), packet::sign_bits(x.hi)}; }
inline rfloat flip(rfloat x, rint sign) { return rfloat{packet::flip(x.lo, sign.lo), packet::flip(x.hi, sign.hi)}; }

inline unsigned bits(rint m) {  // bit l set where lane l of the comparison mask m is true
  return static_cast<unsigned>(_mm256_movemask_ps((__m256)m.lo)) | static_cast<unsigned>(_mm256_movemask_ps((__m256)m.hi)) << 8;
}
inline rint lanes(unsigned b) {  // all ones in the lanes whose bit is set in b
  const half_int bit = {1, 2, 4, 8, 16, 32, 64, 128};
  const std::int32_t low = static_cast<std::int32_t>(b & 0xffu), high = static_cast<std::int32_t>((b >> 8) & 0xffu);
  return rint{(bit & low) != 0, (bit & high) != 0};
}
#else
typedef float rfloat __attribute__((vector_size(4 * kRayLanes)));
typedef std::int32_t rint __attribute__((vector_size(4 * kRayLanes)));

inline rfloat select(rint m, rfloat a, rfloat b) { return m ? a : b; }
inline rint select(rint m, rint a, rint b) { return m ? a : b; }
inline void set_lane(rfloat& v, int l, float x) { v[l] = x; }
inline void set_lane(rint& v, int l, std::int32_t x) { v[l] = x; }
inline rfloat broadcast(float x) { return x - rfloat{}; }  // x - (+0) is x, -0 included
inline rint broadcast_int(std::int32_t x) { return rint{} + x; }

// Bit l set where lane l of the comparison mask m is true (all ones).
inline unsigned bits(rint m) {
#if defined(__AVX512F__)
  return static_cast<unsigned>(_mm512_cmplt_epi32_mask((__m512i)m, _mm512_setzero_si512()));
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
#endif

inline rfloat load(const float* p) {
  rfloat v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store(float* p, rfloat v) { std::memcpy(p, &v, sizeof v); }
inline void store(std::int32_t* p, rint v) { std::memcpy(p, &v, sizeof v); }

// Horizontal sum and minimum of a packet by packet::butterfly (log2 lanes dependent steps,
// not a chain through every lane: the frustum's seven reductions as scalar loops were a fifth
// of a primary packet's setup). The sum's order is not the lanes' order; its callers need any
// sum, not a particular rounding.
inline float horizontal_sum(rfloat x) {
  auto add = [](auto a, auto b) { return a + b; };
#if defined(__AVX2__) && !defined(__AVX512F__)
  return packet::butterfly(add(x.lo, x.hi), add)[0];
#else
  return packet::butterfly(x, add)[0];
#endif
}
inline float horizontal_min(rfloat x) {
  auto least = [](auto a, auto b) { return a < b ? a : b; };
#if defined(__AVX2__) && !defined(__AVX512F__)
  return packet::butterfly(least(x.lo, x.hi), least)[0];
#else
  return packet::butterfly(x, least)[0];
#endif
}
// The least and greatest of x over the lanes in `in` (a packet's extent along one axis).
inline void lane_range(rfloat x, rint in, float& lo, float& hi) {
  const rfloat inf = broadcast(std::numeric_limits<float>::infinity());
  lo = horizontal_min(select(in, x, inf));
  hi = -horizontal_min(select(in, -x, inf));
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
