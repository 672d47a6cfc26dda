// Stable LSD radix sort of 64-bit keys on a bit field, for Morton orders (voxelization pairs,
// photons before splatting).
// Keys are (code << 32 | index): sorting stably on the code bits gives the same order as a
// full comparison sort (index breaks ties), in ceil(bits / 11) linear passes of 2048 buckets
// instead of N log N comparisons with their mispredicted branches.
// Cost: O(N * passes) time, one scratch array of N keys.
#pragma once
#include <array>
#include <cstdint>
#include <utility>

#include "tracer/core/huge_pages.h"

namespace octgi {

// Keys: a big_vector or scratch_vector of std::uint64_t; the scratch array is of the same kind.
template <class Keys>
void radix_sort_bits(Keys& keys, int lo_bit, int hi_bit) {
  constexpr int kDigit = 11;
  constexpr std::size_t kBuckets = std::size_t{1} << kDigit;
  Keys scratch(keys.size());
  for (int shift = lo_bit; shift < hi_bit; shift += kDigit) {
    const int width = std::min(kDigit, hi_bit - shift);
    const std::uint64_t mask = (std::uint64_t{1} << width) - 1;
    std::array<std::size_t, kBuckets> offset{};
    for (std::uint64_t k : keys) ++offset[(k >> shift) & mask];
    std::size_t sum = 0;
    for (std::size_t b = 0; b <= mask; ++b) sum += std::exchange(offset[b], sum);
    for (std::uint64_t k : keys) scratch[offset[(k >> shift) & mask]++] = k;
    keys.swap(scratch);
  }
}

}  // namespace octgi
