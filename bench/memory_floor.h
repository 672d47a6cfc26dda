// MemoryFloor: what bench_stores' query loops cost with no store in them, only one cold memory
// read per point. Each point reads one 64-byte line of a buffer of max(64 MiB, 2 x L3), the line
// picked by a hash of the point's coordinates: addresses independent of each other and of the
// data, as a hashed store's are. One point at a time (irradiance), the out-of-order window
// overlaps as many reads as it holds points; in batches (irradiance_batch), each line is
// requested 32 points before it is read, by the loop LeafAnswers' batched queries use
// (for_each_prefetched). No store answers a cold point with fewer than one such read, so this is
// the floor at the moment it is measured:
// bench_stores --floor times it in the same rounds as the stores, and `--ratio-to
// memory_floor/random_line` gives each store's per-round multiple of it. Why: this machine's
// floor moves with its neighbours (a store's time rising 1.7x within milliseconds), and a
// store's time beside the floor of the same seconds says how much of it is the store's.
// Cost: one hash (three multiplies) and one read per point.
#pragma once
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>

#include "stores/common/prefetch_ahead.h"
#include "stores/irradiance_store.h"
#include "tracer/core/huge_pages.h"

namespace octgi {

// The last-level cache's size (0 where the system does not say): buffers that must not fit in it
// are sized from it.
inline std::size_t last_level_cache_bytes() { return static_cast<std::size_t>(std::max(0L, sysconf(_SC_LEVEL3_CACHE_SIZE))); }

class MemoryFloor {
 public:
  MemoryFloor() {
    const std::size_t bytes = std::bit_ceil(std::max<std::size_t>(std::size_t{64} << 20, 2 * last_level_cache_bytes()));
    lines_.assign(bytes / sizeof(Line), Line{});
    for (std::size_t i = 0; i < lines_.size(); ++i) lines_[i].value = static_cast<float>(i & 1023) * (1.0f / 1024.0f);
    line_bits_ = std::countr_zero(lines_.size());
  }
  Rgb irradiance(const vec3& x, const vec3&) const { return Rgb(lines_[line_of(x)].value); }
  void irradiance_batch(const QueryPoint* q, Rgb* out, std::size_t n) const {
    for_each_prefetched<32, std::size_t>(
        n, [&](std::size_t i) { return line_of(q[i].position); }, [&](std::size_t line) { __builtin_prefetch(&lines_[line]); },
        [&](std::size_t i, std::size_t line) { out[i] = Rgb(lines_[line].value); });
  }
  std::size_t memory_bytes() const { return lines_.size() * sizeof(Line); }

 private:
  struct alignas(64) Line {
    float value = 0.0f;
  };
  std::size_t line_of(const vec3& x) const {
    std::uint32_t b[3];
    std::memcpy(b, &x, sizeof b);
    const std::uint64_t h = (b[0] * 0x9E3779B97F4A7C15ull) ^ (b[1] * 0xC2B2AE3D27D4EB4Full) ^ (b[2] * 0x165667B19E3779F9ull);
    return static_cast<std::size_t>(h >> (64 - line_bits_));
  }
  big_vector<Line> lines_;
  int line_bits_ = 0;
};

}  // namespace octgi
