// LeafAnswers: a VoxelOctree's voxels with their answers inline, for nearest lookups in one
// dependent miss. A hash of leaf cells, open addressing by cache lines: a line holds four voxels
// as columns (four 32-bit tags, four normals as three 10-bit integers, four irradiances as three
// IEEE halves of a power-of-two-scaled value, and a byte of occupied slots). A cell's code
// (x | y << D | z << 2D, n = 3D bits) is multiplied by an odd constant modulo 2^n, a bijection:
// the product's top bits pick the home line (Fibonacci hashing), its other bits are the tag, so
// line and tag together name the cell with no key stored. A line is filled slot by slot and a
// full line spills into the next; a spilled voxel's tag carries its distance from home in its top
// four bits, so it never matches another home's cell. A cell's voxels follow the probe sequence
// in leaf order, so "the first voxel of the cell whose normal passes" reads them in the octree's.
// Why: a descent is the top-table read, D - T dependent block reads and the voxel-list read; on
// random gather hits most are DRAM misses. A single query is one line read, and the out-of-order
// core overlaps as many queries' line reads as its window holds queries: an independent random
// load over 64 MiB costs ~6 ns here when nothing else is in the window, a dependent one ~250 ns.
// So the query is made of few instructions: the four tags compared in one SIMD compare against
// the occupied mask, an integer normal test (the query's normal quantized independently of the
// load), one F16C conversion, no calls. Measured (bench_stores --csv, cornell_bunnies, 2.09M
// voxels at depth 9, 1 thread, best of 5, one process): single 207 ns against the descent's 469
// (kd_precomputed 1127), batched 62.7 against 99.9.
// Precision: the normal test's dot to about 0.3%, each channel to 2^-11 relative (half mantissa),
// values below 2^-39 of the store's largest irradiance to zero: far below any estimate's noise.
// Depth at most 15; the tag has 28 bits, so the table has at least 2^(3D - 28) lines (none at
// depth <= 10, 8 MiB at depth 15). Build O(voxels); memory 32-64 B per voxel (at most half full).
#pragma once
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "stores/common/voxel_octree.h"

namespace octgi {

class LeafAnswers {
 public:
  static constexpr int kMaxDepth = 15;
  // A normal as the table's normal test sees it (also the query's side).
  struct QuantizedNormal {
    std::int32_t x, y, z;
  };
  // Round half away from zero by truncation; min/max and copysign compile without branches or
  // calls, so the query's window stays short.
  static QuantizedNormal quantize(const vec3& n) {
    auto q = [](float t) {
      const float c = std::min(std::max(t, -1.0f), 1.0f) * 511.0f;
      return static_cast<std::int32_t>(c + std::copysign(0.5f, c));
    };
    return {q(n.x), q(n.y), q(n.z)};
  }
  // Where a query looks: its cell's home line and tag; inside = false outside the cube.
  struct Address {
    std::size_t line = 0;
    std::uint32_t tag = 0;
    bool inside = false;
  };

  // voxel(i) -> {normal, irradiance} of voxel i (leaf order; irradiance >= 0).
  template <class Voxel>
  void build(const VoxelOctree& octree, Voxel&& voxel) {
    if (octree.depth() > kMaxDepth) throw std::invalid_argument("LeafAnswers: depth above 15");
    octree_ = &octree;
    depth_ = octree.depth();
    code_bits_ = 3 * depth_;
    code_mask_ = (std::uint64_t{1} << code_bits_) - 1;
    multiplier_ = (0x9E3779B97F4A7C15ull >> (64 - code_bits_)) | 1u;  // 2^n / golden ratio, odd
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
    from_half_scale_ = std::ldexp(1.0f, e - 15);
    // At most half full. A voxel spilled more than 15 lines from home cannot be tagged: double the
    // table and refill (never seen at half load; it bounds the probe sequence).
    std::size_t lines = std::bit_ceil(std::max<std::size_t>(4, 2 * octree.voxel_count() / kSlots));
    lines = std::max(lines, std::size_t{1} << std::max(0, code_bits_ - kTagBits));
    while (!fill(octree, voxel, lines)) lines *= 2;
  }

  // The address of x's cell.
  Address address_at(const vec3& x) const {
    std::uint32_t c[3];
    return octree_->cell_of(x, c) ? address_of(c) : Address{};
  }
  Address address_of(const std::uint32_t c[3]) const {
    const std::uint64_t code = (static_cast<std::uint64_t>(c[2]) << (2 * depth_)) | (static_cast<std::uint64_t>(c[1]) << depth_) | c[0];
    const std::uint64_t h = (code * multiplier_) & code_mask_;
    return {static_cast<std::size_t>((h >> tag_bits_) << spread_bits_), static_cast<std::uint32_t>(h & tag_mask_), true};
  }
  const void* line_of(const Address& a) const { return &lines_[a.line]; }  // to prefetch
  // The normal test's threshold for min_cos, on the products of quantized normals.
  static std::int32_t threshold(float min_cos) { return static_cast<std::int32_t>(std::floor(min_cos * 511.0f * 511.0f)); }

  // The first voxel of the cell (leaf order) whose quantized normal's product with n exceeds the
  // threshold, and, with skip_unlit, whose irradiance is not zero; found: its irradiance.
  // The home line's tags are compared at once and the cell's first slot picked by bit arithmetic:
  // a branch on which slot matched would mispredict often, and each misprediction discards the
  // next queries' loads issued behind it.
  template <bool skip_unlit>
  [[gnu::always_inline]] bool find(const Address& a, const QuantizedNormal& n, std::int32_t min_product, Rgb& out) const {
    if (!a.inside) return false;
    const Line& home = lines_[a.line];
    const unsigned mine = matches(home, a.tag);
    if (mine != 0) [[likely]] {
      const int j = std::countr_zero(mine);
      if (passes<skip_unlit>(home, j, n, min_product)) [[likely]] {
        out = irradiance(home, j);
        return true;
      }
    } else if (home.occupied != kFull) {
      return false;  // an empty cell
    }
    return find_rest<skip_unlit>(a, mine, n, min_product, out);
  }
  // Batched queries: a chunk's home lines all requested before the first is read, so their misses
  // overlap; then done(i, address) for each i in order (it calls find).
  template <class Position, class Done>
  void for_each_address_batched(std::size_t n, Position&& position, Done&& done) const {
    constexpr std::size_t kChunk = 64;
    Address address[kChunk];
    for (std::size_t b = 0; b < n; b += kChunk) {
      const std::size_t m = std::min(kChunk, n - b);
      for (std::size_t i = 0; i < m; ++i) {
        address[i] = address_at(position(b + i));
        __builtin_prefetch(line_of(address[i]));
      }
      for (std::size_t i = 0; i < m; ++i) done(b + i, address[i]);
    }
  }
  std::size_t memory_bytes() const { return lines_.size() * sizeof(Line); }

 private:
  static constexpr int kSlots = 4, kTagBits = 28, kMaxSpill = 15;
  static constexpr std::uint8_t kFull = (1u << kSlots) - 1;
  // One cache line: slot j is tag[j], normal[j] (10-bit x | y << 10 | z << 20) and the three
  // halves at half[3j..3j+2]; occupied's bit j marks it used (slots fill from 0).
  struct alignas(64) Line {
    std::uint32_t tag[kSlots] = {};
    std::uint32_t normal[kSlots] = {};
    std::uint16_t half[3 * kSlots] = {};
    std::uint8_t occupied = 0;
  };
  static_assert(sizeof(Line) == 64);

  static unsigned matches(const Line& l, std::uint32_t tag) {
#if defined(__SSE2__)
    const __m128i eq = _mm_cmpeq_epi32(_mm_load_si128(reinterpret_cast<const __m128i*>(l.tag)), _mm_set1_epi32(static_cast<int>(tag)));
    return static_cast<unsigned>(_mm_movemask_ps(_mm_castsi128_ps(eq))) & l.occupied;
#else
    unsigned m = 0;
    for (int j = 0; j < kSlots; ++j) m |= static_cast<unsigned>(l.tag[j] == tag) << j;
    return m & l.occupied;
#endif
  }
  // The rest of the probe sequence, rare: the home line's later matches (a cell with several
  // voxels), then while lines are full, the next line's voxels spilled from this home.
  template <bool skip_unlit>
  bool find_rest(const Address& a, unsigned mine, const QuantizedNormal& n, std::int32_t min_product, Rgb& out) const {
    std::size_t line = a.line;
    const Line* l = &lines_[line];
    mine &= mine - 1;  // find tried the first match
    for (int spill = 0;;) {
      for (; mine != 0; mine &= mine - 1) {
        const int j = std::countr_zero(mine);
        if (passes<skip_unlit>(*l, j, n, min_product)) {
          out = irradiance(*l, j);
          return true;
        }
      }
      if (l->occupied != kFull || spill == kMaxSpill) return false;
      line = (line + 1) & (lines_.size() - 1);
      l = &lines_[line];
      mine = matches(*l, a.tag | (static_cast<std::uint32_t>(++spill) << kTagBits));
    }
  }
  template <class Voxel>
  bool fill(const VoxelOctree& octree, Voxel& voxel, std::size_t lines) {
    // Homes: the product's top bits; a table with more lines than cells (a shallow octree with
    // several voxels per cell) spreads the homes out and the tag is empty.
    const int line_bits = std::countr_zero(lines);
    tag_bits_ = std::max(0, code_bits_ - line_bits);
    spread_bits_ = std::max(0, line_bits - code_bits_);
    tag_mask_ = (std::uint64_t{1} << tag_bits_) - 1;
    lines_.assign(lines, Line{});
    bool ok = true;
    const std::uint32_t top = (1u << depth_) - 1, lo[3] = {0, 0, 0}, hi[3] = {top, top, top};
    octree.for_each_leaf_in_range(lo, hi, [&](std::uint32_t first, std::uint32_t count, const std::uint32_t* c) {
      const Address a = address_of(c);
      std::size_t line = a.line;
      int spill = 0;
      for (std::uint32_t k = 0; k < count && ok; ++k) {  // in leaf order along the probe sequence
        while (lines_[line].occupied == kFull && spill < kMaxSpill) {
          line = (line + 1) & (lines - 1);
          ++spill;
        }
        Line& l = lines_[line];
        if (l.occupied == kFull) {
          ok = false;
          return;
        }
        const int j = std::countr_one(static_cast<unsigned>(l.occupied));
        const auto [normal, irradiance] = voxel(first + k);
        put(l, j, a.tag | (static_cast<std::uint32_t>(spill) << kTagBits), normal, irradiance);
      }
    });
    return ok;
  }
  void put(Line& l, int j, std::uint32_t tag, const vec3& normal, const Rgb& irradiance) const {
    l.tag[j] = tag;
    const QuantizedNormal q = quantize(normal);
    l.normal[j] = (static_cast<std::uint32_t>(q.x) & 1023u) | ((static_cast<std::uint32_t>(q.y) & 1023u) << 10) |
                  ((static_cast<std::uint32_t>(q.z) & 1023u) << 20);
    l.half[3 * j] = float_to_half(irradiance.r * to_half_scale_);
    l.half[3 * j + 1] = float_to_half(irradiance.g * to_half_scale_);
    l.half[3 * j + 2] = float_to_half(irradiance.b * to_half_scale_);
    l.occupied |= static_cast<std::uint8_t>(1u << j);
  }
  Rgb irradiance(const Line& l, int j) const {
#if defined(__F16C__)
    // Eight bytes from the slot's halves: the fourth half is the next slot's (or, for the last
    // slot, the occupied byte and padding), multiplied and dropped.
    std::uint64_t bits;
    std::memcpy(&bits, reinterpret_cast<const unsigned char*>(&l) + offsetof(Line, half) + 6 * j, 8);
    const __m128 v = _mm_cvtph_ps(_mm_cvtsi64_si128(static_cast<long long>(bits)));
    alignas(16) float f[4];
    _mm_store_ps(f, _mm_mul_ps(v, _mm_set1_ps(from_half_scale_)));
    return Rgb(f[0], f[1], f[2]);
#else
    return Rgb(half_to_float(l.half[3 * j]), half_to_float(l.half[3 * j + 1]), half_to_float(l.half[3 * j + 2])) *
           from_half_scale_;
#endif
  }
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
  static float half_to_float(std::uint16_t h) {
    const std::uint32_t e = (h >> 10) & 31u, m = h & 1023u;
    if (e == 0) return static_cast<float>(m) * (1.0f / 16777216.0f);
    return std::bit_cast<float>(((e + 112u) << 23) | (m << 13));
  }
  template <bool skip_unlit>
  static bool passes(const Line& l, int j, const QuantizedNormal& n, std::int32_t min_product) {
    const std::uint32_t w = l.normal[j];
    const std::int32_t x = static_cast<std::int32_t>(w << 22) >> 22, y = static_cast<std::int32_t>(w << 12) >> 22,
                       z = static_cast<std::int32_t>(w << 2) >> 22;
    if (x * n.x + y * n.y + z * n.z <= min_product) return false;
    if constexpr (skip_unlit) {
      if ((l.half[3 * j] | l.half[3 * j + 1] | l.half[3 * j + 2]) == 0) return false;
    }
    return true;
  }

  const VoxelOctree* octree_ = nullptr;
  int depth_ = 1, code_bits_ = 3, tag_bits_ = 0, spread_bits_ = 0;
  std::uint64_t multiplier_ = 1, code_mask_ = 7, tag_mask_ = 0;
  big_vector<Line> lines_;
  float to_half_scale_ = 1.0f, from_half_scale_ = 1.0f;
};

}  // namespace octgi
