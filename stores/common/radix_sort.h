// Stable LSD radix sort of 64-bit keys on a bit field, for Morton orders (voxelization pairs,
// photons before splatting).
// Keys are (code << 32 | index): sorting stably on the code bits gives the same order as a
// full comparison sort (index breaks ties), in ceil(bits / 12) linear passes of equal digits
// instead of N log N comparisons with their mispredicted branches. Equal digits: 24 bits (an
// octree of depth 8) in two passes of 12 rather than 11 + 11 + 2; 2^19 random 24-bit keys
// sorted in 5.8 ms against 9.3 ms (27 and 30 bits: 5.3 and 5.1 ms against 7.8 and 8.3 ms).
// Cost: O(N * passes) time, one scratch array of N keys, 4096 counters.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <utility>

#include "tracer/core/huge_pages.h"

namespace octgi {

// Keys: a big_vector or scratch_vector of std::uint64_t; the scratch array is of the same kind.
template <class Keys>
void radix_sort_bits(Keys& keys, int lo_bit, int hi_bit) {
  constexpr int kMaxDigit = 12;
  if (hi_bit <= lo_bit) return;
  const int passes = (hi_bit - lo_bit + kMaxDigit - 1) / kMaxDigit;
  const int digit = (hi_bit - lo_bit + passes - 1) / passes;
  Keys scratch(keys.size());
  std::array<std::size_t, std::size_t{1} << kMaxDigit> offset;
  for (int shift = lo_bit; shift < hi_bit; shift += digit) {
    const int width = std::min(digit, hi_bit - shift);
    const std::uint64_t mask = (std::uint64_t{1} << width) - 1;
    std::fill(offset.begin(), offset.begin() + static_cast<std::ptrdiff_t>(mask + 1), std::size_t{0});
    for (std::uint64_t k : keys) ++offset[(k >> shift) & mask];
    std::size_t sum = 0;
    for (std::size_t b = 0; b <= mask; ++b) sum += std::exchange(offset[b], sum);
    for (std::uint64_t k : keys) scratch[offset[(k >> shift) & mask]++] = k;
    keys.swap(scratch);
  }
}

}  // namespace octgi
