// radix_sort_bits (stores/common/radix_sort.h): for every field width its digit split meets
// (one pass, equal digits of up to 12 bits, a short last digit), the order of a comparison sort
// of (code, index) keys, with codes repeated so stability decides ties, and bits outside the
// field ignored; the same order on any thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>

#include "stores/common/radix_sort.h"
#include "tracer/core/huge_pages.h"
#include "tracer/core/rng.h"

namespace octgi {
namespace {

TEST(RadixSort, SortsLikeAComparisonSortOnTheCodeFieldForEveryDigitSplit) {
  constexpr std::size_t kKeys = 50000;
  for (int bits : {1, 7, 11, 12, 13, 23, 24, 25, 30, 32}) {
    Pcg32 rng(5, static_cast<std::uint64_t>(bits));
    // Few distinct codes for narrow fields, so most keys tie on the code.
    const std::uint64_t mask = bits == 32 ? 0xffffffffull : (std::uint64_t{1} << bits) - 1;
    big_vector<std::uint64_t> keys(kKeys);
    for (std::size_t i = 0; i < kKeys; ++i) keys[i] = (static_cast<std::uint64_t>(rng.next_u32()) & mask) << 32 | i;
    big_vector<std::uint64_t> expected = keys;
    std::sort(expected.begin(), expected.end());
    radix_sort_bits(keys, 32, 32 + bits);
    EXPECT_TRUE(keys == expected) << bits << " bits";
  }
}

TEST(RadixSort, IgnoresBitsBelowTheField) {
  // The field is bits [8, 20); the low byte is noise that must not change the order, which is
  // then by field alone, ties in input order (stable).
  constexpr std::size_t kKeys = 20000;
  Pcg32 rng(6, 1);
  big_vector<std::uint64_t> keys(kKeys);
  for (std::size_t i = 0; i < kKeys; ++i)
    keys[i] = static_cast<std::uint64_t>(i) << 20 | (rng.next_u32() & 0xfffu) << 8 | (rng.next_u32() & 0xffu);
  big_vector<std::uint64_t> expected = keys;
  std::stable_sort(expected.begin(), expected.end(), [](std::uint64_t a, std::uint64_t b) {
    return (a >> 8 & 0xfffu) < (b >> 8 & 0xfffu);
  });
  radix_sort_bits(keys, 8, 20);
  EXPECT_TRUE(keys == expected);
}

TEST(RadixSort, KeepsTheStableOrderOnEveryThreadCount) {
  // Enough keys for several blocks (one per thread, at least 2^16 keys each), not a multiple of
  // the block count; a narrow field with noise below it, so only stability orders the ties.
  constexpr std::size_t kKeys = 300001;
  Pcg32 rng(7, 1);
  big_vector<std::uint64_t> input(kKeys);
  for (std::size_t i = 0; i < kKeys; ++i)
    input[i] = static_cast<std::uint64_t>(rng.next_u32() & 0x3ffu) << 32 | (static_cast<std::uint64_t>(rng.next_u32()) & 0xffffffffu);
  big_vector<std::uint64_t> expected = input;
  std::stable_sort(expected.begin(), expected.end(), [](std::uint64_t a, std::uint64_t b) { return (a >> 32) < (b >> 32); });
  for (int threads : {1, 2, 3, 4}) {
    big_vector<std::uint64_t> keys = input;
    radix_sort_bits(keys, 32, 42, threads);
    EXPECT_TRUE(keys == expected) << threads << " threads";
  }
}

}  // namespace
}  // namespace octgi
