// list_by_region (stores/common/region_lists.h): with any thread count, the same lists as one
// thread's, each region's items in item order, every (item, region) pair listed once; and the
// block-parallel path is the one taken (enough items for several blocks).
#include <gtest/gtest.h>

#include <vector>

#include "stores/common/region_lists.h"
#include "tracer/core/rng.h"

namespace octgi {
namespace {

TEST(RegionLists, AnyThreadCountGivesOneThreadsListsInItemOrder) {
  // 100k items each touching 0-3 regions of 97 (some none, some the same region twice over
  // consecutive items), as photons' filter boxes touch regions.
  constexpr std::size_t kItems = 100000, kRegions = 97;
  std::vector<std::array<std::uint32_t, 3>> touched(kItems);
  std::vector<int> count(kItems);
  Pcg32 rng(9, 2);
  for (std::size_t i = 0; i < kItems; ++i) {
    count[i] = static_cast<int>(rng.next_u32() % 4);
    const std::uint32_t base = rng.next_u32() % kRegions;
    for (int k = 0; k < 3; ++k) touched[i][k] = (base + static_cast<std::uint32_t>(k) * 5) % kRegions;
  }
  auto each = [&](std::size_t i, auto&& f) {
    for (int k = 0; k < count[i]; ++k) f(touched[i][k]);
  };
  const RegionLists one = list_by_region(kItems, kRegions, each);
  std::size_t pairs = 0;
  for (int c : count) pairs += static_cast<std::size_t>(c);
  ASSERT_EQ(one.members.size(), pairs);
  for (std::size_t r = 0; r < kRegions; ++r)
    for (std::uint32_t j = one.start[r] + 1; j < one.start[r + 1]; ++j) ASSERT_LT(one.members[j - 1], one.members[j]);
  for (int threads : {2, 3, 8}) {
    const RegionLists many = list_by_region(kItems, kRegions, each, threads);
    EXPECT_EQ(many.start, one.start) << threads;
    EXPECT_TRUE(std::equal(many.members.begin(), many.members.end(), one.members.begin(), one.members.end())) << threads;
  }
}

}  // namespace
}  // namespace octgi
