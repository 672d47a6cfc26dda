// LeafAnswers: a VoxelOctree's voxels with their answers inline, for nearest lookups in one
// dependent miss. A hash of leaf cells (open addressing, table at most half full, Fibonacci
// hashing of the cell's linear index); a cell's home is a cache line of four 16-byte slots and
// linear probing starts at its first slot. A slot holds one voxel: the cell's key (48 bits), its
// irradiance as three IEEE halves of a power-of-two-scaled value (48 bits) and its unit normal as
// three 10-bit signed integers (30 bits). A cell's voxels occupy slots in leaf order along the
// probe sequence, so "the first voxel of the cell whose normal passes" reads them in the
// octree's order.
// Why: a descent is the top-table read, D - T dependent block reads and the voxel-list read; on
// random gather hits most are DRAM misses and the out-of-order core overlaps few of them (an
// independent random load over 64 MiB costs 11 ns here, a dependent one ~200 ns). A slot read is
// the whole query. Few instructions wait on it, so the window reaches the next queries' loads:
// the home line's keys are compared without branches, the normal test is integer (3 products
// against the query's normal, quantized independently of the load) and the colour one F16C
// conversion. Measured (bench_stores, cornell_bunnies, depth 9, 1 thread, each ratio from one
// process, three runs on this noisy VM): packed / descent time single 0.59-0.79 (105.8 vs 162.2
// ns at best), batched 0.64-0.77 (30.3 vs 47.2 ns).
// Precision: the normal test's dot to about 0.3%, each channel to 2^-11 relative (half mantissa),
// values below 2^-39 of the store's largest irradiance to zero: far below any estimate's noise.
// Depth at most 15 (three coordinates in the 48-bit key). Build O(voxels); memory 32-64 B per
// voxel.
#pragma once
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#if defined(__F16C__)
#include <immintrin.h>
#endif

#include "stores/common/voxel_octree.h"

namespace octgi {

class LeafAnswers {
 public:
  static constexpr int kMaxDepth = 15;  // the key: three coordinates and the empty mark in 48 bits
  // A normal as the table's normal test sees it (also the query's side).
  struct QuantizedNormal {
    std::int32_t x, y, z;
  };
  // Round half up with floor, which compiles to one instruction (std::lround is a library call,
  // and its instructions in the window would crowd out the next queries' loads).
  static QuantizedNormal quantize(const vec3& n) {
    auto q = [](float t) { return static_cast<std::int32_t>(std::floor(std::clamp(t, -1.0f, 1.0f) * 511.0f + 0.5f)); };
    return {q(n.x), q(n.y), q(n.z)};
  }

  // voxel(i) -> {normal, irradiance} of voxel i (leaf order; irradiance >= 0).
  template <class Voxel>
  void build(const VoxelOctree& octree, Voxel&& voxel) {
    if (octree.depth() > kMaxDepth) throw std::invalid_argument("LeafAnswers: depth above 15");
    octree_ = &octree;
    depth_ = octree.depth();
    const std::size_t capacity = std::bit_ceil(std::max<std::size_t>(16, 2 * octree.voxel_count()));
    bits_ = std::countr_zero(capacity / kLine);
    slot_mask_ = capacity - 1;
    slots_.assign(capacity, Slot{});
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
    const std::uint32_t top = (1u << depth_) - 1, lo[3] = {0, 0, 0}, hi[3] = {top, top, top};
    octree.for_each_leaf_in_range(lo, hi, [&](std::uint32_t first, std::uint32_t count, const std::uint32_t* c) {
      const std::uint64_t key = key_of(c);
      std::size_t i = home(key) * kLine;  // linear probing from the home line's first slot
      for (std::uint32_t k = 0; k < count; ++k) {  // in leaf order along the probe sequence
        while (slot_key(slots_[i]) != 0) i = (i + 1) & slot_mask_;
        const auto [normal, irradiance] = voxel(first + k);
        slots_[i] = pack(key, normal, irradiance);
      }
    });
  }

  std::uint64_t key_of(const std::uint32_t c[3]) const {  // 0 marks an empty slot
    return ((static_cast<std::uint64_t>(c[2]) << (2 * depth_)) | (static_cast<std::uint64_t>(c[1]) << depth_) | c[0]) + 1;
  }
  // The key of x's cell, 0 outside the cube.
  std::uint64_t key_at(const vec3& x) const {
    std::uint32_t c[3];
    return octree_->cell_of(x, c) ? key_of(c) : 0;
  }
  const void* home_slot(std::uint64_t key) const { return &slots_[home(key) * kLine]; }  // to prefetch
  // The normal test's threshold for min_cos, on the products of quantized normals.
  static std::int32_t threshold(float min_cos) { return static_cast<std::int32_t>(std::floor(min_cos * 511.0f * 511.0f)); }

  // The first voxel of the cell (leaf order) whose quantized normal's product with n exceeds the
  // threshold, and, with skip_unlit, whose irradiance is not zero; found: its irradiance.
  // The home line's four keys are compared without branches and the cell's first slot picked by
  // bit arithmetic: a branch on which slot matched would mispredict often (a cell's voxel is not
  // always its line's first), and each misprediction discards the next queries' loads issued
  // behind it, serializing their misses (measured: 140 ns with a per-slot probe loop, against a
  // 40 ns bare home-slot read).
  template <bool skip_unlit>
  bool find(std::uint64_t key, const QuantizedNormal& n, std::int32_t min_product, Rgb& out) const {
    if (key == 0) return false;
    std::size_t line = home(key);
    const Slot* s = &slots_[line * kLine];
    unsigned mine = 0, empty = 0;
    for (int j = 0; j < kLine; ++j) {
      const std::uint64_t k = slot_key(s[j]);
      mine |= static_cast<unsigned>(k == key) << j;
      empty |= static_cast<unsigned>(k == 0) << j;
    }
    const unsigned before_empty = (empty & (0u - empty)) - 1;  // all ones when the line is full
    const unsigned candidates = mine & before_empty;
    if (candidates != 0) [[likely]] {  // the cell's first voxel is in its home line
      const Slot& first = s[std::countr_zero(candidates)];
      if (passes<skip_unlit>(first, n, min_product)) [[likely]] {
        out = irradiance(first);
        return true;
      }
    } else if (empty != 0) {
      return false;  // an empty cell
    }
    // The rest, rare: more voxels of the cell or a full line; the probe sequence slot by slot.
    for (std::size_t i = line * kLine;; i = (i + 1) & slot_mask_) {
      const std::uint64_t k = slot_key(slots_[i]);
      if (k == 0) return false;
      if (k == key && passes<skip_unlit>(slots_[i], n, min_product)) {
        out = irradiance(slots_[i]);
        return true;
      }
    }
  }
  // Batched queries: a chunk's home lines all requested before the first is read, so their misses
  // overlap; then done(i, key) for each i in order (it calls find).
  template <class Position, class Done>
  void for_each_key_batched(std::size_t n, Position&& position, Done&& done) const {
    constexpr std::size_t kChunk = 64;
    std::uint64_t key[kChunk];
    for (std::size_t b = 0; b < n; b += kChunk) {
      const std::size_t m = std::min(kChunk, n - b);
      for (std::size_t i = 0; i < m; ++i) {
        key[i] = key_at(position(b + i));
        __builtin_prefetch(home_slot(key[i]));
      }
      for (std::size_t i = 0; i < m; ++i) done(b + i, key[i]);
    }
  }
  std::size_t memory_bytes() const { return slots_.size() * sizeof(Slot); }

 private:
  // bytes 0-5: key; 6-11: r, g, b halves of irradiance * to_half_scale_; 12-15: the normal's
  // 10-bit x | y << 10 | z << 20. 16-byte aligned: a slot never straddles a cache line.
  struct alignas(16) Slot {
    unsigned char bytes[16] = {};
  };
  static std::uint64_t slot_key(const Slot& s) {
    std::uint64_t k;
    std::memcpy(&k, s.bytes, 8);
    return k & 0xFFFFFFFFFFFFull;
  }
  Rgb irradiance(const Slot& s) const {
#if defined(__F16C__)
    const __m128 v = _mm_cvtph_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(s.bytes + 6)));
    alignas(16) float f[4];
    _mm_store_ps(f, _mm_mul_ps(v, _mm_set1_ps(from_half_scale_)));
    return Rgb(f[0], f[1], f[2]);
#else
    std::uint16_t h[3];
    std::memcpy(h, s.bytes + 6, 6);
    return Rgb(half_to_float(h[0]), half_to_float(h[1]), half_to_float(h[2])) * from_half_scale_;
#endif
  }
  Slot pack(std::uint64_t key, const vec3& normal, const Rgb& irradiance) const {
    Slot s;
    std::memcpy(s.bytes, &key, 6);  // little-endian: the key's low 48 bits
    const std::uint16_t h[3] = {float_to_half(irradiance.r * to_half_scale_), float_to_half(irradiance.g * to_half_scale_),
                                float_to_half(irradiance.b * to_half_scale_)};
    std::memcpy(s.bytes + 6, h, 6);
    const QuantizedNormal q = quantize(normal);
    const std::uint32_t w = (static_cast<std::uint32_t>(q.x) & 1023u) | ((static_cast<std::uint32_t>(q.y) & 1023u) << 10) |
                            ((static_cast<std::uint32_t>(q.z) & 1023u) << 20);
    std::memcpy(s.bytes + 12, &w, 4);
    return s;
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
  static bool passes(const Slot& s, const QuantizedNormal& n, std::int32_t min_product) {
    std::uint32_t w;
    std::memcpy(&w, s.bytes + 12, 4);
    const std::int32_t x = static_cast<std::int32_t>(w << 22) >> 22, y = static_cast<std::int32_t>(w << 12) >> 22,
                       z = static_cast<std::int32_t>(w << 2) >> 22;
    if (x * n.x + y * n.y + z * n.z <= min_product) return false;
    if constexpr (skip_unlit) {
      std::uint64_t halves;
      std::memcpy(&halves, s.bytes + 6, 8);
      if ((halves & 0xFFFFFFFFFFFFull) == 0) return false;
    }
    return true;
  }
  // The home line of a key (Fibonacci hashing: the product's top bits).
  std::size_t home(std::uint64_t key) const { return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> (64 - bits_)); }

  const VoxelOctree* octree_ = nullptr;
  int depth_ = 1;
  big_vector<Slot> slots_;
  static constexpr int kLine = 4;  // slots per cache line
  int bits_ = 2;                   // log2 of the line count
  std::size_t slot_mask_ = 15;
  float to_half_scale_ = 1.0f, from_half_scale_ = 1.0f;
};

}  // namespace octgi
