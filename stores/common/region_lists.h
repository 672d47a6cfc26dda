// Items listed under every spatial region they touch, as compressed rows: a counting sort in
// two passes (count per region, prefix sum, fill). Voxelization lists each triangle under the
// regions its bounds touch; splatting lists each photon under the regions its filter box
// touches; both then work region by region in parallel, each region's items in item order, so
// the result does not depend on the thread count.
// Cost: two calls of for_each_region per item, O(items x regions touched), 4 bytes per listing.
#pragma once
#include <cstdint>
#include <vector>

#include "tracer/core/huge_pages.h"

namespace octgi {

struct RegionLists {
  std::vector<std::uint32_t> start;  // region r's items: members[start[r] .. start[r + 1])
  big_vector<std::uint32_t> members;
  std::size_t regions() const { return start.size() - 1; }
  bool empty(std::size_t r) const { return start[r] == start[r + 1]; }
};

// for_each_region(i, f) calls f(region) for every region item i touches (regions < `regions`).
template <class ForEachRegion>
RegionLists list_by_region(std::size_t items, std::size_t regions, ForEachRegion&& for_each_region) {
  RegionLists l;
  l.start.assign(regions + 1, 0);
  for (std::uint32_t i = 0; i < items; ++i) for_each_region(i, [&](std::size_t r) { ++l.start[r + 1]; });
  for (std::size_t r = 0; r < regions; ++r) l.start[r + 1] += l.start[r];
  l.members.resize(l.start[regions]);
  std::vector<std::uint32_t> fill(l.start.begin(), l.start.end() - 1);
  for (std::uint32_t i = 0; i < items; ++i) for_each_region(i, [&](std::size_t r) { l.members[fill[r]++] = i; });
  return l;
}

}  // namespace octgi
