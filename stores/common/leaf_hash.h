// A hash index of a VoxelOctree's non-empty leaves, for lookups in one dependent miss: the leaf's
// Morton code -> its entry (first voxel, run), open addressing with linear probing in a table of
// 16-byte slots (4 per cache line) at most half full, Fibonacci hashing of the code. A query is
// cell_of + one slot read (the neighbour slot on the same line when it collides) instead of the
// octree's top-table read and D - T dependent block reads; the voxel list is the second miss.
// Same answers as VoxelOctree::leaf_entry for every point (tests). Build O(leaves); memory
// 32-64 B per leaf, bounded by the voxel count.
// Measured (bench_stores, cornell_bunnies, 2.73M photons, one thread, best of 5, one process):
// NOT faster than the descent on coherent gather queries: depth 9 single 159 vs 149 ns, batched
// 53 vs 45 ns; depth 10 233 vs 227, 102 vs 77. The descent's upper levels stay in cache for
// nearby queries while each hash slot is a DRAM miss of its own; homes by the code's leading
// bits (to keep that locality) cluster and probe for 715 ns at depth 9. What remains of a single
// query is then the voxel-list miss, which only an index carrying the voxel's answer inline
// would remove: that index is stores/common/leaf_answers.h (index = "packed"). Kept as a
// parameter (index = "hash").
#pragma once
#include <bit>
#include <cstdint>

#include "stores/common/voxel_octree.h"

namespace octgi {

class LeafHash {
 public:
  void build(const VoxelOctree& octree) {
    octree_ = &octree;
    std::size_t leaves = 0;
    const std::uint32_t top = (1u << octree.depth()) - 1, lo[3] = {0, 0, 0}, hi[3] = {top, top, top};
    octree.for_each_leaf_in_range(lo, hi, [&](std::uint32_t, std::uint32_t, const std::uint32_t*) { ++leaves; });
    const std::size_t capacity = std::bit_ceil(std::max<std::size_t>(16, 2 * leaves));
    bits_ = std::countr_zero(capacity);
    mask_ = capacity - 1;
    slots_.assign(capacity, Slot{});
    octree.for_each_leaf_in_range(lo, hi, [&](std::uint32_t first, std::uint32_t count, const std::uint32_t* c) {
      const std::uint64_t key = VoxelOctree::morton(c[0], c[1], c[2]) + 1;  // 0 marks an empty slot
      std::size_t i = home(key);
      while (slots_[i].key != 0) i = (i + 1) & mask_;
      slots_[i] = Slot{key, ((first + 1) << 3) | (count - 1), 0};
    });
  }

  // The leaf entry of cell c (0: empty), as VoxelOctree::leaf_entry gives it.
  std::uint32_t entry(const std::uint32_t c[3]) const { return probe(key_of(c)); }
  std::uint32_t entry(const vec3& p) const {
    std::uint32_t c[3];
    return octree_->cell_of(p, c) ? entry(c) : 0;
  }
  static std::uint64_t key_of(const std::uint32_t c[3]) { return VoxelOctree::morton(c[0], c[1], c[2]) + 1; }
  const void* home_slot(std::uint64_t key) const { return &slots_[home(key)]; }  // to prefetch
  std::uint32_t probe(std::uint64_t key) const {
    for (std::size_t i = home(key);; i = (i + 1) & mask_) {
      const Slot& s = slots_[i];
      if (s.key == key) return s.entry;
      if (s.key == 0) return 0;
    }
  }
  std::size_t memory_bytes() const { return slots_.size() * sizeof(Slot); }

 private:
  struct alignas(16) Slot {
    std::uint64_t key = 0;
    std::uint32_t entry = 0, pad = 0;
  };
  std::size_t home(std::uint64_t key) const {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> (64 - bits_)) & mask_;
  }
  const VoxelOctree* octree_ = nullptr;
  big_vector<Slot> slots_;
  int bits_ = 4;
  std::size_t mask_ = 15;
};

}  // namespace octgi
