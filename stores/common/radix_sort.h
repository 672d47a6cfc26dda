// Stable LSD radix sort of 64-bit keys on a bit field, for Morton orders (voxelization pairs,
// photons before splatting).
// Keys are (code << 32 | index): sorting stably on the code bits gives the same order as a
// full comparison sort (index breaks ties), in ceil(bits / 12) linear passes of equal digits
// instead of N log N comparisons with their mispredicted branches. Equal digits: 24 bits (an
// octree of depth 8) in two passes of 12 rather than 11 + 11 + 2; 2^19 random 24-bit keys
// sorted in 5.8 ms against 9.3 ms (27 and 30 bits: 5.3 and 5.1 ms against 7.8 and 8.3 ms).
// Cost: O(N * passes) time, one scratch array of N keys, 4096 counters per thread.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "tracer/core/huge_pages.h"
#include "tracer/core/parallel.h"

namespace octgi {

// Keys: a big_vector or scratch_vector of std::uint64_t; the scratch array is of the same kind.
// With threads > 1 each pass counts and scatters contiguous blocks of keys in parallel, block b's
// keys of a digit placed after those of blocks before it: still stable, so the same order for
// any thread count (the keys are distinct, and a stable sort's result is unique).
template <class Keys>
void radix_sort_bits(Keys& keys, int lo_bit, int hi_bit, int threads = 1) {
  constexpr int kMaxDigit = 12;
  constexpr std::size_t kBuckets = std::size_t{1} << kMaxDigit;
  if (hi_bit <= lo_bit) return;
  const int passes = (hi_bit - lo_bit + kMaxDigit - 1) / kMaxDigit;
  const int digit = (hi_bit - lo_bit + passes - 1) / passes;
  const std::size_t n = keys.size();
  // Blocks of at least 2^16 keys: below that, a thread's start costs more than its share.
  const std::size_t blocks = std::clamp<std::size_t>(n >> 16, 1, static_cast<std::size_t>(std::max(1, threads)));
  const std::size_t per = (n + blocks - 1) / blocks;
  Keys scratch(n);
  std::vector<std::size_t> offset(blocks * kBuckets);  // block b's next slot for digit d: offset[b * kBuckets + d]
  for (int shift = lo_bit; shift < hi_bit; shift += digit) {
    const int width = std::min(digit, hi_bit - shift);
    const std::uint64_t mask = (std::uint64_t{1} << width) - 1;
    const std::size_t buckets = static_cast<std::size_t>(mask + 1);
    // The workers take the arrays' addresses by value (why: region_lists.h).
    parallel_for(blocks, threads, 1, [in = keys.data(), off = offset.data(), n, per, shift, mask, buckets](std::size_t bb, std::size_t be, int) {
      for (std::size_t b = bb; b < be; ++b) {
        std::size_t* count = off + b * kBuckets;
        std::fill(count, count + buckets, std::size_t{0});
        for (std::size_t i = b * per, e = std::min(n, (b + 1) * per); i < e; ++i) ++count[(in[i] >> shift) & mask];
      }
    });
    std::size_t sum = 0;
    for (std::size_t d = 0; d < buckets; ++d)
      for (std::size_t b = 0; b < blocks; ++b) sum += std::exchange(offset[b * kBuckets + d], sum);
    parallel_for(blocks, threads, 1, [in = keys.data(), out = scratch.data(), off = offset.data(), n, per, shift, mask](std::size_t bb, std::size_t be, int) {
      for (std::size_t b = bb; b < be; ++b) {
        std::size_t* next = off + b * kBuckets;
        for (std::size_t i = b * per, e = std::min(n, (b + 1) * per); i < e; ++i) out[next[(in[i] >> shift) & mask]++] = in[i];
      }
    });
    keys.swap(scratch);
  }
}

}  // namespace octgi
