// LeafAnswers: a VoxelOctree's voxels with their answers inline, for nearest lookups in one
// dependent miss. A hash of leaf cells, open addressing by cache lines: a line holds four voxels
// as columns (four 32-bit tags, four irradiances as three IEEE halves of a power-of-two-scaled
// value, four normals as halves, a column per axis). A cell's code (x | y << S | z << 2S with
// S = D + 1, n = 3S bits, so that the coordinate 2^D can stand for "outside") times an odd
// constant mod 2^n is a bijection: the product's top bits pick the home line (Fibonacci hashing),
// its other bits are the tag, so line and tag together name the cell with no key stored. A line is filled slot by slot (an unused slot's tag is kEmpty, which no
// cell has) and a full line spills into the next; a spilled voxel's tag carries its distance from
// home in its top four bits, so it never matches another home's cell. A cell's voxels follow the
// probe sequence in leaf order, so "the first voxel of the cell whose normal passes" is the
// lowest slot of the home line that matches both, and only where none does and the line is full
// are the next lines read.
// Why: a descent is the top-table read, D - T dependent block reads and the voxel-list read; on
// random gather hits most are DRAM misses. A single query is one line read, and the out-of-order
// core overlaps as many queries' line reads as its window holds queries. Measured on this
// machine (two SMT siblings sharing one core's window): a random line read with the addresses
// precomputed ~20 ns, a dependent one ~210 ns, and each instruction of a query costs about 1.5 ns
// (time ~ 210 ns x instructions / ~130). So the query is few instructions with one data-dependent
// branch: the cell by vector compares, the four tags and the four normal tests at once (three
// half conversions and a dot product), the first slot that passes both by bit arithmetic, one
// more half conversion for the answer, no calls. Measured (bench_stores --csv --rounds 5,
// cornell_bunnies, 2.73M photons, 147,456 gather hits, 1 thread, one process per line):
//   f5a7027: depth 9 single 99.5 ns vs kd_precomputed 1234 (12.4x), depth 10 132 (9.3x), batched 41.0
//   dea5dba: depth 9 single 70.0 ns vs kd_precomputed 1165 (16.6x), depth 10 85.7 (13.6x), batched 28.0
// (the descent: 456 / 251 single, 98.0 / 70.1 batched; the previous layout, 3aff80f, with 10:10:10
// integer normals tested one slot at a time: 207 single). The single query swings with the
// machine (it is window-bound, and the SMT sibling shares the window); the miss-bound
// kd_precomputed does not, so the ratio moves with it.
// Tried and not kept (session of 2026-12-21; the gather hits above, depth 9, 2.09M voxels): the
// 4.6% of queries that miss in their full home line and read the next one cost nothing
// measurable (the others alone ran as fast); a 16 MiB table (depth 8) was no faster than the
// 64 MiB one in runs minutes apart (no sign of L3 residency); the query with every line in L1
// took 16 ns, an upper bound (those lines mostly held other cells, so its not-found branch
// mispredicted); 16 more micro-ops a query cost 4% quiet, 30% busy. The hash as three
// multiplies, 8 instructions fewer, was no faster. Hoisting the table's constants out of the
// caller's query loop: inside store.irradiance they are loaded behind the store's mode branch, so
// the compiler reloads them per query (about 11 of the query's 21 loads). A by-value copy taken
// before the mode branch made the packed single query 3-8% faster (in the busiest stretches the
// loop ran 1.26-1.31x faster) but the descent, sharing the caller's loop, 5-13% slower. So the
// constants are a Query value, and a loop of single queries goes through with_single_lookup,
// which gives each mode a loop of its own: the packed loop holds Query in registers (10 loads and
// about 60 instructions a query), and the descent's loop has no packed constants in it. Measured
// in one process, 21 interleaved rounds, loop against a call per point (a quiet hour): packed
// 0.979 [0.910, 1.141], descent 0.920 [0.801, 0.998] (the descent's own loop, no mode tests).
// Precision: normals to half precision (the normal test's dot to about 5e-4), each channel to
// 2^-11 relative, values below 2^-39 of the store's largest irradiance to zero: far below any
// estimate's noise. Depth at most 15; the tag has 28 bits, so the table has at least
// 2^(3D + 3 - 28) lines (none at depth <= 8, 128 KiB at depth 12, 64 MiB at depth 15).
// Build O(voxels); memory 32-64 B per voxel (at most half full).
#pragma once
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#if defined(__F16C__) && defined(__SSE4_1__)
#define OCTGI_LEAF_ANSWERS_SIMD 1
#include <immintrin.h>
#endif

#include "stores/common/prefetch_ahead.h"
#include "stores/common/voxel_octree.h"

namespace octgi {

class LeafAnswers {
  static constexpr int kSlots = 4, kTagBits = 28, kMaxSpill = 14;
  static constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;  // spill 15: no voxel's tag
  // One cache line: slot j is tag[j], the halves half[3j..3j+2] and the normal (nx[j], ny[j],
  // nz[j]); the normals last, so the slot's 8-byte half read never leaves the line.
  struct alignas(64) Line {
    std::uint32_t tag[kSlots] = {kEmpty, kEmpty, kEmpty, kEmpty};
    std::uint16_t half[3 * kSlots] = {};
    std::uint16_t nx[kSlots] = {}, ny[kSlots] = {}, nz[kSlots] = {};
  };
  static_assert(sizeof(Line) == 64);

 public:
  static constexpr int kMaxDepth = 15;
  // Where a query looks: its cell's home line and tag.
  struct Address {
    std::size_t line = 0;
    std::uint32_t tag = 0;
  };

  // The query, with every constant it reads held by value (about 100 bytes, trivially
  // copyable): a loop of queries through a local copy keeps them in registers, where through
  // the table the compiler reloads them per query wherever the load is conditional (a store's
  // mode branch). Reloads cost window slots, and a single query overlaps its neighbours' misses
  // only as far as the window reaches. Valid while its LeafAnswers lives and is not rebuilt.
  class Query {
   public:
    // The address of x's cell. A point outside the cube (where VoxelOctree::cell_of finds no
    // cell) gets the coordinate 2^D on the axes where it is out, a cell no voxel has: its tag
    // matches nothing, with no test on the query's path.
    Address address_at(const vec3& x) const {
#if defined(OCTGI_LEAF_ANSWERS_SIMD)
      const __m128 f = _mm_floor_ps(_mm_mul_ps(_mm_sub_ps(load3(x), _mm_load_ps(origin4_)), _mm_load_ps(inv_side4_)));
      // Negative, NaN and huge: cvttps2dq gives a negative or 0x80000000, unsigned above 2^D.
      const __m128i c = _mm_min_epu32(_mm_cvttps_epi32(f), _mm_load_si128(reinterpret_cast<const __m128i*>(outside4_)));
      const std::uint64_t xy = static_cast<std::uint64_t>(_mm_cvtsi128_si64(c));
      const std::uint32_t cell[3] = {static_cast<std::uint32_t>(xy), static_cast<std::uint32_t>(xy >> 32), static_cast<std::uint32_t>(_mm_extract_epi32(c, 2))};
#else
      const vec3 f = glm::floor((x - vec3(origin4_[0], origin4_[1], origin4_[2])) * inv_side4_[0]);
      const float out = static_cast<float>(1u << depth_);
      auto axis = [&](float t) { return t >= 0.0f && t < out ? static_cast<std::uint32_t>(t) : 1u << depth_; };  // NaN: out
      const std::uint32_t cell[3] = {axis(f.x), axis(f.y), axis(f.z)};
#endif
      return address_of(cell);
    }
    // Cell coordinates in [0, 2^D] (2^D: outside) as a code of 3(D + 1) bits; the product's bits
    // sit at the top of 64: the home is its top line_bits bits (with more lines than codes, the
    // homes spread out), the tag the next bits, at most 28.
    Address address_of(const std::uint32_t c[3]) const {
      const int s = depth_ + 1;
      const std::uint64_t code = (static_cast<std::uint64_t>(c[2]) << (2 * s)) | (static_cast<std::uint64_t>(c[1]) << s) | c[0];
      const std::uint64_t h = code * multiplier_;
      return {static_cast<std::size_t>(h >> home_shift_), static_cast<std::uint32_t>((h << line_bits_) >> (64 - kTagBits))};
    }
    // The first voxel of the cell (leaf order) whose stored normal's dot with n exceeds min_cos;
    // found: its irradiance.
    [[gnu::always_inline]] bool find(const Address& a, const vec3& n, float min_cos, Rgb& out) const {
      const Line& home = lines_[a.line];
      const unsigned m = matches(home, a.tag, n, min_cos);
      if (m != 0) [[likely]] {
        out = irradiance(home, static_cast<unsigned>(std::countr_zero(m)));
        return true;
      }
      if (home.tag[kSlots - 1] == kEmpty) return false;  // not full: the cell has no more voxels
      return find_spilled(a, n, min_cos, out);
    }

   private:
    friend class LeafAnswers;
    // The rare path: the next lines' voxels spilled from this home, while lines are full.
    bool find_spilled(const Address& a, const vec3& n, float min_cos, Rgb& out) const {
      std::size_t line = a.line;
      for (std::uint32_t spill = 1; spill <= kMaxSpill; ++spill) {
        line = (line + 1) & line_mask_;
        const Line& l = lines_[line];
        if (const unsigned m = matches(l, a.tag | (spill << kTagBits), n, min_cos); m != 0) {
          out = irradiance(l, static_cast<unsigned>(std::countr_zero(m)));
          return true;
        }
        if (l.tag[kSlots - 1] == kEmpty) return false;
      }
      return false;
    }
    // j unsigned: its offset then folds into the read's address (no sign extension).
    Rgb irradiance(const Line& l, unsigned j) const {
#if defined(OCTGI_LEAF_ANSWERS_SIMD)
      // Eight bytes from the slot's halves: the fourth half is the next slot's (or, for the last
      // slot, the first normal's x), multiplied and dropped.
      std::uint64_t bits;
      std::memcpy(&bits, reinterpret_cast<const unsigned char*>(&l) + offsetof(Line, half) + 6 * std::size_t{j}, 8);
      const __m128 v = _mm_cvtph_ps(_mm_cvtsi64_si128(static_cast<long long>(bits)));
      alignas(16) float f[4];
      _mm_store_ps(f, _mm_mul_ps(v, _mm_set1_ps(from_half_scale_)));
      return Rgb(f[0], f[1], f[2]);
#else
      return Rgb(half_to_float(l.half[3 * j]), half_to_float(l.half[3 * j + 1]), half_to_float(l.half[3 * j + 2])) *
             from_half_scale_;
#endif
    }
    // The cube's origin, 1 / voxel side, 2^D, as the vector code loads them.
    alignas(16) float origin4_[4] = {}, inv_side4_[4] = {1.0f, 1.0f, 1.0f, 1.0f};
    alignas(16) std::uint32_t outside4_[4] = {2, 2, 2, 2};
    std::uint64_t multiplier_ = 1;
    int depth_ = 1, line_bits_ = 2, home_shift_ = 62;  // home_shift_ = 64 - line_bits_, kept for the query
    const Line* lines_ = nullptr;
    std::size_t line_mask_ = 0;  // lines - 1
    float from_half_scale_ = 1.0f;
  };

  // voxel(i) -> {normal, irradiance} of voxel i (leaf order; irradiance >= 0). keep_unlit = false
  // leaves out the voxels whose irradiance is zero, so a query finds the first lit one.
  template <class Voxel>
  void build(const VoxelOctree& octree, Voxel&& voxel, bool keep_unlit = true) {
    if (octree.depth() > kMaxDepth) throw std::invalid_argument("LeafAnswers: depth above 15");
    Query& q = query_;
    q.depth_ = octree.depth();
    const int code_bits = 3 * (q.depth_ + 1);
    q.multiplier_ = ((0x9E3779B97F4A7C15ull >> (64 - code_bits)) | 1u) << (64 - code_bits);  // odd mod 2^n, at the top
    const vec3 o = octree.origin();
    const float inv_side = 1.0f / octree.voxel_side();  // as VoxelOctree's: the same cells, to the last bit
    const float origin4[4] = {o.x, o.y, o.z, 0.0f}, inv4[4] = {inv_side, inv_side, inv_side, 1.0f};
    std::copy(origin4, origin4 + 4, q.origin4_);
    std::copy(inv4, inv4 + 4, q.inv_side4_);
    std::fill(q.outside4_, q.outside4_ + 4, 1u << q.depth_);
    float largest = 0.0f;
    for (std::size_t i = 0; i < octree.voxel_count(); ++i) {
      const Rgb e = voxel(i).second;
      largest = std::max({largest, e.r, e.g, e.b});
    }
    // A power of two puts the largest value in [2^14, 2^15): halves hold it with room, and the
    // scale is exact both ways.
    int e = 0;
    std::frexp(largest > 0.0f && std::isfinite(largest) ? largest : 1.0f, &e);
    to_half_scale_ = std::ldexp(1.0f, 15 - e);
    q.from_half_scale_ = std::ldexp(1.0f, e - 15);
    // At most half full. A voxel spilled more than kMaxSpill lines from home cannot be tagged:
    // double the table and refill (never seen at half load; it bounds the probe sequence).
    std::size_t lines = std::bit_ceil(std::max<std::size_t>(4, 2 * octree.voxel_count() / kSlots));
    lines = std::max(lines, std::size_t{1} << std::max(0, code_bits - kTagBits));
    while (!fill(octree, voxel, keep_unlit, lines)) lines *= 2;
  }

  // The query by value (see Query), and the same calls on the table itself.
  Query query() const {
    Query q = query_;
    q.lines_ = lines_.data();  // taken here, so a moved LeafAnswers hands out its own lines
    return q;
  }
  Address address_at(const vec3& x) const { return query_.address_at(x); }
  Address address_of(const std::uint32_t c[3]) const { return query_.address_of(c); }
  const void* line_of(const Address& a) const { return &lines_[a.line]; }  // to prefetch
  [[gnu::always_inline]] bool find(const Address& a, const vec3& n, float min_cos, Rgb& out) const {
    return query().find(a, n, min_cos, out);
  }
  // A normal as the table's normal test sees it (to compute its test outside the table).
  static vec3 stored_normal(const vec3& n) {
    return vec3(half_to_float(signed_half(n.x)), half_to_float(signed_half(n.y)), half_to_float(signed_half(n.z)));
  }
  // Batched queries, software-pipelined (for_each_prefetched): query i's home line is requested
  // kAhead queries before find reads it. done(i, address) for each i in order (it calls find).
  template <std::size_t kAhead = 32, class Position, class Done>
  void for_each_address_batched(std::size_t n, Position&& position, Done&& done) const {
    for_each_prefetched<kAhead, Address>(
        n, [&](std::size_t i) { return address_at(position(i)); }, [&](const Address& a) { __builtin_prefetch(line_of(a)); }, done);
  }
  std::size_t memory_bytes() const { return lines_.size() * sizeof(Line); }

 private:
#if defined(OCTGI_LEAF_ANSWERS_SIMD)
  // x, y, z and 0 in a register, reading no byte past z.
  static __m128 load3(const vec3& v) {
    double xy;
    std::memcpy(&xy, &v.x, sizeof xy);
    return _mm_insert_ps(_mm_castpd_ps(_mm_set_sd(xy)), _mm_set_ss(v.z), 0x20);
  }
  static __m128 load_halves(const std::uint16_t* h) { return _mm_cvtph_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(h))); }
#endif
  // Bit j: slot j holds the cell's voxel (tag) and its normal passes (NaN never does).
  static unsigned matches(const Line& l, std::uint32_t tag, const vec3& n, float min_cos) {
#if defined(OCTGI_LEAF_ANSWERS_SIMD)
    const __m128i same = _mm_cmpeq_epi32(_mm_load_si128(reinterpret_cast<const __m128i*>(l.tag)), _mm_set1_epi32(static_cast<int>(tag)));
    const __m128 dot = _mm_add_ps(_mm_add_ps(_mm_mul_ps(load_halves(l.nx), _mm_set1_ps(n.x)), _mm_mul_ps(load_halves(l.ny), _mm_set1_ps(n.y))),
                                  _mm_mul_ps(load_halves(l.nz), _mm_set1_ps(n.z)));
    const __m128 pass = _mm_cmpgt_ps(dot, _mm_set1_ps(min_cos));
    return static_cast<unsigned>(_mm_movemask_ps(_mm_and_ps(_mm_castsi128_ps(same), pass)));
#else
    unsigned m = 0;
    for (int j = 0; j < kSlots; ++j) {
      const float dot = half_to_float(l.nx[j]) * n.x + half_to_float(l.ny[j]) * n.y + half_to_float(l.nz[j]) * n.z;
      m |= static_cast<unsigned>(l.tag[j] == tag && dot > min_cos) << j;
    }
    return m;
#endif
  }
  // Leaves in leaf order, each cell's voxels along its probe sequence. The homes are random
  // lines of a table far larger than the caches: each home is requested kAhead leaves before it
  // is filled (the fill order, and so the table, unchanged), the leaves in between held in a
  // ring, not listed first in an array of all leaves (24 bytes a leaf of fresh memory, which on
  // this kind of VM cost more than the walk: Figure 1's listing took 10-14 ms of the 38).
  template <class Voxel>
  bool fill(const VoxelOctree& octree, Voxel& voxel, bool keep_unlit, std::size_t lines) {
    query_.line_bits_ = std::countr_zero(lines);
    query_.home_shift_ = 64 - query_.line_bits_;
    query_.line_mask_ = lines - 1;
    lines_.assign(lines, Line{});
    struct Leaf {
      Address home;
      std::uint32_t first, count;
    };
    auto place = [&](const Leaf& leaf) {
      std::size_t line = leaf.home.line;
      std::uint32_t spill = 0;
      for (std::uint32_t k = 0; k < leaf.count; ++k) {  // in leaf order along the probe sequence
        const auto [normal, irradiance] = voxel(leaf.first + k);
        if (!keep_unlit && !(irradiance.r > 0.0f || irradiance.g > 0.0f || irradiance.b > 0.0f)) continue;
        while (lines_[line].tag[kSlots - 1] != kEmpty && spill < kMaxSpill) {
          line = (line + 1) & (lines - 1);
          ++spill;
        }
        Line& l = lines_[line];
        if (l.tag[kSlots - 1] != kEmpty) return false;
        const int j = static_cast<int>(std::find(l.tag, l.tag + kSlots, kEmpty) - l.tag);
        put(l, j, leaf.home.tag | (spill << kTagBits), normal, irradiance);
      }
      return true;
    };
    constexpr std::size_t kAhead = 16;
    Leaf ring[kAhead];
    std::size_t walked = 0;
    bool placed = true;
    const std::uint32_t top = (1u << query_.depth_) - 1, lo[3] = {0, 0, 0}, hi[3] = {top, top, top};
    octree.for_each_leaf_in_range(lo, hi, [&](std::uint32_t first, std::uint32_t count, const std::uint32_t* c) {
      const Leaf leaf{query_.address_of(c), first, count};
      __builtin_prefetch(&lines_[leaf.home.line], 1);
      Leaf& slot = ring[walked++ % kAhead];
      if (walked > kAhead && placed) placed = place(slot);  // the leaf kAhead before this one
      slot = leaf;
    });
    for (std::size_t i = walked > kAhead ? walked - kAhead : 0; i < walked && placed; ++i) placed = place(ring[i % kAhead]);
    return placed;
  }
  void put(Line& l, int j, std::uint32_t tag, const vec3& normal, const Rgb& irradiance) const {
    l.tag[j] = tag;
    const float n[4] = {normal.x, normal.y, normal.z, 0.0f};
    const float e[4] = {irradiance.r * to_half_scale_, irradiance.g * to_half_scale_, irradiance.b * to_half_scale_, 0.0f};
    std::uint16_t hn[4], he[4];
    to_halves(n, hn, true);
    to_halves(e, he, false);
    l.nx[j] = hn[0], l.ny[j] = hn[1], l.nz[j] = hn[2];
    l.half[3 * j] = he[0], l.half[3 * j + 1] = he[1], l.half[3 * j + 2] = he[2];
  }
 public:
  // The half conversions, public for their tests. Four values as halves, as float_to_half (is_signed: signed_half) gives them value for value:
  // with F16C one clamp and one conversion instruction (the scalar pair was most of filling the
  // table, 28 of 40 ms at figure 1's 524k voxels). Clamped first so the instruction's own
  // choices (infinity above 65504, NaN, the sign of a negative) never apply: irradiance to
  // [0, 65504] (NaN to 0), a signed value's magnitude likewise, keeping its sign.
  static void to_halves(const float in[4], std::uint16_t out[4], bool is_signed) {
#if defined(OCTGI_LEAF_ANSWERS_SIMD)
    const __m128 v = _mm_loadu_ps(in), sign = _mm_set1_ps(-0.0f), zero = _mm_setzero_ps(), top = _mm_set1_ps(65504.0f);
    // max(x, 0) is 0 for NaN (the second operand wins), so NaN, -0 and negatives become +0.
    __m128 m = _mm_min_ps(_mm_max_ps(is_signed ? _mm_andnot_ps(sign, v) : v, zero), top);
    if (is_signed) m = _mm_or_ps(m, _mm_and_ps(v, sign));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out), _mm_cvtps_ph(m, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC));
#else
    for (int i = 0; i < 4; ++i) out[i] = is_signed ? signed_half(in[i]) : float_to_half(in[i]);
#endif
  }
  static std::uint16_t signed_half(float f) { return static_cast<std::uint16_t>((std::signbit(f) ? 0x8000u : 0u) | float_to_half(std::abs(f))); }
  // IEEE binary16, round to nearest even; negative and NaN values to 0 (irradiance is >= 0).
  static std::uint16_t float_to_half(float f) {
    if (!(f > 0.0f)) return 0;
    if (f >= 65504.0f) return 0x7BFF;
    const std::uint32_t b = std::bit_cast<std::uint32_t>(f);
    const int e = static_cast<int>(b >> 23) - 127;
    if (e < -25) return 0;
    if (e < -14) {  // subnormal half: f / 2^-24, rounded to nearest even
      const float m = f * 16777216.0f;
      return static_cast<std::uint16_t>(std::nearbyint(m));
    }
    std::uint32_t mant = b & 0x7FFFFFu;
    std::uint32_t h = (static_cast<std::uint32_t>(e + 15) << 10) | (mant >> 13);
    const std::uint32_t rest = mant & 0x1FFFu;
    if (rest > 0x1000u || (rest == 0x1000u && (h & 1u))) ++h;  // may carry into the exponent: still exact
    return static_cast<std::uint16_t>(std::min<std::uint32_t>(h, 0x7BFF));
  }
  static float half_to_float(std::uint16_t h) {  // finite halves (all this table stores)
    const std::uint32_t e = (h >> 10) & 31u, m = h & 1023u;
    const float magnitude = e == 0 ? static_cast<float>(m) * (1.0f / 16777216.0f) : std::bit_cast<float>(((e + 112u) << 23) | (m << 13));
    return (h & 0x8000u) ? -magnitude : magnitude;
  }

 private:
  Query query_;  // its lines_ is set by query()
  big_vector<Line> lines_;
  float to_half_scale_ = 1.0f;
};

}  // namespace octgi
