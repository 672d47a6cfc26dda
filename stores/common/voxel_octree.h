// VoxelOctree: the voxelized sparse octree shared by octree_splat and kd_to_octree
// (Vostryakov 2006, section 3 phase 1 and 3.1). Leaf cells at a fixed depth D over the scene's
// bounding cube hold the scene's surface as voxels: one per surface orientation, the average
// normal of the triangles overlapping the cell (exact triangle/box test), a new voxel whenever
// a triangle's normal is more than 45 degrees from every voxel already in the cell.
//
// Layout (the paper's pointer tree, flattened for the cache): nodes are 32-bit entries in
// blocks of 8 siblings (32 bytes), in depth-first pre-order, so a subtree's blocks are
// contiguous; entry 0 means empty. An entry at depth < D is the index of its children's block;
// at depth D it encodes its voxels: ((first + 1) << 3) | (count - 1). Voxels of a cell are
// contiguous and in leaf (Morton) order, so neighbouring leaves' voxels share cache lines.
// Build: the cube is cut into 512 regions voxelized in parallel: per triangle a recursive SAT
// descent from the smallest cell holding it (a cell's 8 children tested at once in vector lanes,
// each lane the scalar test's answer), (cell, triangle) pairs sorted per region, then
// clustered; regions concatenate in Morton order. O(pairs log pairs), deterministic for any
// thread count. Query: one read of a dense table for the top T = clamp(D - 3, min(D, 5), 7)
// levels (at most 8 MiB, 1 MiB at D = 9), then D - T block reads.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "tracer/core/huge_pages.h"
#include "tracer/core/math.h"
#include "tracer/scene/scene.h"

namespace octgi {

struct VoxelizeParams {
  int depth = 9;           //!< leaf depth D (voxel side = cube side / 2^D), 1..20
  bool two_sided = false;  //!< also create the opposite orientation of every surface
  int threads = 0;         //!< 0: all cores
};

struct VoxelizeStats {
  double seconds = 0;
  std::size_t triangles = 0, pairs = 0, leaves = 0, voxels = 0, nodes = 0;
};

class VoxelOctree {
 public:
  static constexpr int kMaxDepth = 20;
  static constexpr int kMaxVoxelsPerCell = 8;

  VoxelizeStats build(const Scene& scene, const VoxelizeParams& params);

  int depth() const { return depth_; }
  float voxel_side() const { return voxel_side_; }
  vec3 origin() const { return origin_; }
  float cube_side() const { return cube_side_; }
  std::size_t voxel_count() const { return normals_.size(); }
  std::size_t node_count() const { return nodes_.size() + top_.size(); }  // entries, top table included
  std::size_t memory_bytes() const {  // structure only (nodes, normals, surface points)
    return (nodes_.size() + top_.size()) * 4 + normals_.size() * sizeof(vec3) + surface_points_.size() * sizeof(vec3);
  }
  const big_vector<vec3>& normals() const { return normals_; }
  const big_vector<vec3>& surface_points() const { return surface_points_; }
  const big_vector<std::uint32_t>& nodes() const { return nodes_; }

  // Morton code of integer cell coordinates (x in bit 0, y in bit 1, z in bit 2 of each triple);
  // the order of leaves in memory and of photons when splatting.
  // Inline: the splat's sort and the voxelizer call it once per photon and per (cell, triangle).
  static std::uint64_t morton(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
    return spread_bits(x) | (spread_bits(y) << 1) | (spread_bits(z) << 2);
  }
  static std::uint64_t spread_bits(std::uint64_t x) {  // 21 bits -> every third bit
    x &= 0x1fffff;
    x = (x | x << 32) & 0x1f00000000ffffull;
    x = (x | x << 16) & 0x1f0000ff0000ffull;
    x = (x | x << 8) & 0x100f00f00f00f00full;
    x = (x | x << 4) & 0x10c30c30c30c30c3ull;
    x = (x | x << 2) & 0x1249249249249249ull;
    return x;
  }

  // Integer leaf coordinates of p; false outside the cube.
  bool cell_of(const vec3& p, std::uint32_t c[3]) const {
    const vec3 f = (p - origin_) * inv_voxel_side_;
    if (!(f.x >= 0.0f && f.y >= 0.0f && f.z >= 0.0f)) return false;
    const float lim = static_cast<float>(1u << depth_);
    if (!(f.x < lim && f.y < lim && f.z < lim)) return false;
    c[0] = static_cast<std::uint32_t>(f.x);
    c[1] = static_cast<std::uint32_t>(f.y);
    c[2] = static_cast<std::uint32_t>(f.z);
    return true;
  }

  // Leaf entry of p (0: outside or empty): one table read for the top levels, then a descent
  // of the remaining D - T levels.
  std::uint32_t leaf_entry(const vec3& p) const {
    std::uint32_t c[3];
    return cell_of(p, c) ? leaf_entry_at(c) : 0;
  }
  // Leaf entry of integer leaf coordinates c (each < 2^D).
  std::uint32_t leaf_entry_at(const std::uint32_t c[3]) const {
    std::uint32_t v = top_entry(c);
    for (int shift = depth_ - top_level_ - 1; shift >= 0 && v != 0; --shift) v = nodes_[v + octant_of(c, shift)];
    return v;
  }
  static std::uint32_t octant_of(const std::uint32_t c[3], int shift) {
    return ((c[0] >> shift) & 1u) | (((c[1] >> shift) & 1u) << 1) | (((c[2] >> shift) & 1u) << 2);
  }
  // The entry of leaf cell c's ancestor at level top_level() (1 <= T <= D), by direct index: the
  // top levels are a dense grid, so their descent is one lookup. Like any entry: 0 if empty,
  // else a children block index (T < D) or the leaf's voxels (T = D).
  int top_level() const { return top_level_; }
  std::uint32_t top_entry(const std::uint32_t c[3]) const { return *top_slot(c); }
  const std::uint32_t* top_slot(const std::uint32_t c[3]) const {  // where top_entry reads (to prefetch)
    const int s = depth_ - top_level_;
    return &top_[((c[2] >> s) << (2 * top_level_)) | ((c[1] >> s) << top_level_) | (c[0] >> s)];
  }
  static std::uint32_t first_voxel(std::uint32_t entry) { return (entry >> 3) - 1; }
  static std::uint32_t voxel_run(std::uint32_t entry) { return (entry & 7u) + 1; }

  // Calls f(first_voxel, count, cell_coords) for every non-empty leaf whose cell lies in the
  // integer range [lo, hi] (inclusive, leaf coordinates, already clamped to the cube).
  // Descent starts at the deepest node holding the whole range (one path from the root), then
  // enumerates that small subtree; a splat of a few voxels never scans the upper levels.
  template <class F>
  void for_each_leaf_in_range(const std::uint32_t lo[3], const std::uint32_t hi[3], F&& f) const {
    struct Todo {
      std::uint32_t block;
      std::uint32_t x, y, z;  // cell coordinates of the block's parent at its level
      int level;              // level of the block's entries
    } stack[8 * kMaxDepth + 8];
    int common = 0;  // deepest level whose cell contains the whole range
    while (common < depth_ && (lo[0] >> (depth_ - common - 1)) == (hi[0] >> (depth_ - common - 1)) &&
           (lo[1] >> (depth_ - common - 1)) == (hi[1] >> (depth_ - common - 1)) &&
           (lo[2] >> (depth_ - common - 1)) == (hi[2] >> (depth_ - common - 1)))
      ++common;
    if (common == depth_) --common;  // a single leaf: enumerate its parent's block
    std::uint32_t block = 0;
    int level = 1;
    if (common >= top_level_) {  // the dense top table spares T reads
      if ((block = top_entry(lo)) == 0) return;
      level = top_level_ + 1;
    }
    for (; level <= common; ++level) {
      const int shift = depth_ - level;
      block = nodes_[block + octant_of(lo, shift)];
      if (block == 0) return;
    }
    int sp = 0;
    const int top_shift = depth_ - common;
    stack[sp++] = {block, lo[0] >> top_shift, lo[1] >> top_shift, lo[2] >> top_shift, common + 1};
    while (sp > 0) {
      const Todo t = stack[--sp];
      const int shift = depth_ - t.level;
      // The octants to visit as a bit mask (non-empty and inside the range on all three axes),
      // then visited in octant order: a branch per octant mispredicted about once a block.
      const std::uint32_t* entries = &nodes_[t.block];
      unsigned visit = 0;
      for (unsigned octant = 0; octant < 8; ++octant) visit |= static_cast<unsigned>(entries[octant] != 0) << octant;
      auto axis_mask = [&](std::uint32_t parent, int a, unsigned low_half, unsigned high_half) {
        const std::uint32_t first = 2 * parent, l = lo[a] >> shift, h = hi[a] >> shift;
        return ((first >= l && first <= h) ? low_half : 0u) | ((first + 1 >= l && first + 1 <= h) ? high_half : 0u);
      };
      visit &= axis_mask(t.x, 0, 0x55u, 0xAAu) & axis_mask(t.y, 1, 0x33u, 0xCCu) & axis_mask(t.z, 2, 0x0Fu, 0xF0u);
      for (; visit != 0; visit &= visit - 1) {
        const unsigned octant = static_cast<unsigned>(__builtin_ctz(visit));
        const std::uint32_t v = entries[octant];
        const std::uint32_t x = 2 * t.x + (octant & 1u), y = 2 * t.y + ((octant >> 1) & 1u), z = 2 * t.z + (octant >> 2);
        if (shift == 0) {
          const std::uint32_t c[3] = {x, y, z};
          f(first_voxel(v), voxel_run(v), c);
        } else {
          stack[sp++] = {v, x, y, z, t.level + 1};
        }
      }
    }
  }

  // Leaf entries of n query points with up to 32 descents in flight, each advanced one
  // prefetched level per visit and refilled with the next query when it finishes (Kocberber et
  // al. 2015, "asynchronous memory access chaining"): about 32 independent misses in flight
  // instead of one. position(i) gives point i; when a descent reaches its leaf, prefetch(entry)
  // may prefetch the leaf's voxels, and on the next visit done(i, entry) takes the answer (entry
  // 0: outside the cube or empty). Each i is done exactly once; the order is not i's.
  // Shared by octree_splat and kd_to_octree, so their query times compare fills, not code.
  template <class Position, class Prefetch, class Done>
  void leaf_entries_batched(std::size_t n, Position&& position, Prefetch&& prefetch, Done&& done) const {
    constexpr int kSlots = 32;
    const int below_top = depth_ - top_level_;
    struct Slot {
      std::uint32_t cell[3];
      std::uint32_t entry;
      int left;  // levels below `entry` still to descend; -1: the top table is still to read
      std::size_t query;
    } slot[kSlots];
    std::size_t next = 0;
    auto start = [&](Slot& s) {  // the next query inside the cube into s (outside ones done at once)
      for (; next < n; ++next) {
        if (!cell_of(position(next), s.cell)) {
          done(next, 0u);
          continue;
        }
        __builtin_prefetch(top_slot(s.cell));
        s.left = -1;
        s.query = next++;
        return true;
      }
      return false;
    };
    int active = 0;
    while (active < kSlots && start(slot[active])) ++active;
    while (active > 0) {
      for (int k = 0; k < active;) {
        Slot& s = slot[k];
        bool finished = false;
        if (s.left < 0) {
          s.entry = *top_slot(s.cell);
          s.left = below_top;
        } else if (s.left > 0) {
          --s.left;
          s.entry = nodes_[s.entry + octant_of(s.cell, s.left)];
        } else {
          done(s.query, s.entry);
          finished = true;
        }
        if (!finished && s.entry == 0) {
          done(s.query, 0u);
          finished = true;
        }
        if (!finished) {
          if (s.left > 0) __builtin_prefetch(nodes_.data() + s.entry);
          else prefetch(s.entry);
        }
        if (finished && !start(s)) s = slot[--active];  // k now holds the last slot, visited next
        else ++k;
      }
    }
  }

  // Integer leaf range of the axis-aligned box [p - r, p + r], clamped; false if disjoint.
  bool range_of(const vec3& p, float r, std::uint32_t lo[3], std::uint32_t hi[3]) const {
    const float lim = static_cast<float>((1u << depth_) - 1);
    for (int a = 0; a < 3; ++a) {
      float l = std::floor((p[a] - r - origin_[a]) * inv_voxel_side_);
      float h = std::floor((p[a] + r - origin_[a]) * inv_voxel_side_);
      if (h < 0.0f || l > lim || !(l == l) || !(h == h)) return false;
      lo[a] = static_cast<std::uint32_t>(std::max(l, 0.0f));
      hi[a] = static_cast<std::uint32_t>(std::min(h, lim));
    }
    return true;
  }

 private:
  void fit_cube(const Scene& scene, int depth);
  std::vector<std::array<std::uint32_t, 6>> triangle_leaf_ranges(const Scene& scene, int threads) const;
  void build_blocks(const big_vector<std::uint64_t>& cell_code, const big_vector<std::uint8_t>& counts);
  void build_top_table();

  int depth_ = 0;
  vec3 origin_{0.0f};
  float cube_side_ = 1.0f, voxel_side_ = 1.0f, inv_voxel_side_ = 1.0f;
  big_vector<std::uint32_t> nodes_;
  int top_level_ = 0;
  big_vector<std::uint32_t> top_;  // (2^T)^3 entries at level T = clamp(D - 3, min(D, 5), 7): at most 8 MiB
  big_vector<vec3> normals_;         // unit average normal per voxel
  big_vector<vec3> surface_points_;  // cell centre projected onto the voxel's surface
};

}  // namespace octgi
