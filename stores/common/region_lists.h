// Items listed under every spatial region they touch, as compressed rows: a counting sort in
// two passes (count per region, prefix sum, fill). Voxelization lists each triangle under the
// regions its bounds touch; splatting lists each photon under the regions its filter box
// touches; both then work region by region in parallel, each region's items in item order, so
// the result does not depend on the thread count.
// Cost: two calls of for_each_region per item, O(items x regions touched), 4 bytes per listing.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "tracer/core/huge_pages.h"
#include "tracer/core/parallel.h"

namespace octgi {

struct RegionLists {
  std::vector<std::uint32_t> start;  // region r's items: members[start[r] .. start[r + 1])
  big_vector<std::uint32_t> members;
  std::size_t regions() const { return start.size() - 1; }
  bool empty(std::size_t r) const { return start[r] == start[r + 1]; }
};

// for_each_region(i, f) calls f(region) for every region item i touches (regions < `regions`).
// The items are cut into blocks (one for one thread), each counted and then filled on its own
// with its offsets from the blocks before it: the same lists for any thread count, item order
// kept.
template <class ForEachRegion>
RegionLists list_by_region(std::size_t items, std::size_t regions, ForEachRegion&& for_each_region, int threads = 1) {
  RegionLists l;
  l.start.assign(regions + 1, 0);
  const std::size_t blocks = threads > 1 ? std::clamp<std::size_t>((items + 4095) / 4096, 1, 4 * static_cast<std::size_t>(threads)) : 1;
  const std::size_t per = (items + blocks - 1) / blocks;
  std::vector<std::uint32_t> count(blocks * regions, 0);  // block b's items in region r: count[b * regions + r]
  // Both passes walk the blocks alike: visit(slots, item, r) for every region r of every item,
  // slots being the item's block's row of count. Each worker takes copies of the functor, the
  // sizes and the array pointers rather than references into the caller's frame, where the
  // calling thread runs worker 0 (parallel_for inlines it there) and writes its own spills
  // (most likely the lines' sharing is what cost): Figure 1's splat passes listed their 1.5M
  // photons (2 threads) in 93 ms by reference, in 28-32 ms with the copies.
  auto each_block = [&](auto visit) {
    parallel_for(blocks, threads, 1, [each = for_each_region, visit, counts = count.data(), per, items, regions](
                                          std::size_t bb, std::size_t be, int) mutable {
      for (std::size_t b = bb; b < be; ++b) {
        std::uint32_t* slots = counts + b * regions;
        for (std::size_t i = b * per, e = std::min(items, (b + 1) * per); i < e; ++i) {
          const auto item = static_cast<std::uint32_t>(i);
          each(item, [&visit, slots, item](std::size_t r) { visit(slots, item, r); });
        }
      }
    });
  };
  each_block([](std::uint32_t* slots, std::uint32_t, std::size_t r) { ++slots[r]; });
  for (std::size_t r = 0; r < regions; ++r) {
    std::uint32_t at = l.start[r];
    for (std::size_t b = 0; b < blocks; ++b) {
      const std::uint32_t c = count[b * regions + r];
      count[b * regions + r] = at;  // now block b's first slot in region r
      at += c;
    }
    l.start[r + 1] = at;
  }
  l.members.resize(l.start[regions]);
  each_block([members = l.members.data()](std::uint32_t* slots, std::uint32_t item, std::size_t r) { members[slots[r]++] = item; });
  return l;
}

}  // namespace octgi
