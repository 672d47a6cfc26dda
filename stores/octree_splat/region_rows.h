// A splat region's voxels re-sorted into rows along x, so a photon group lists its candidate
// voxels by row slices instead of an octree walk. The region's leaves are walked once and their
// voxels counting-sorted by row (z, y); within a row they stay in Morton order, which is x order.
// The voxels of a box [lo, hi] are then, row by row, one contiguous slice each; a short row is
// taken whole (the splat's per-photon box test drops what lies outside), a long one is cut to
// [lo.x, hi.x] by binary search. Adjacent slices merge, so a group's list is a few block copies
// of structure-of-arrays data rather than a walk with a dependent node read per step.
// Cost: build O(region voxels) per region and splat pass, 40 bytes per voxel and 4 bytes per
// row (side^2 + 1 rows; the splat keeps side <= kMaxSide); listing a box of r rows O(r) reads of
// the row table (in cache) plus the copy of the voxels listed.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "stores/common/voxel_octree.h"

namespace octgi {

struct RegionRows {
  static constexpr std::uint32_t kMaxSide = 256;  // a 256 KiB row table, within L2
  // Rows longer than this are cut by binary search; shorter ones are copied whole.
  static constexpr std::uint32_t kWholeRow = 8;

  std::uint32_t side = 0, lo[3] = {0, 0, 0};
  std::vector<std::uint32_t> row_start;  // row (z - lo.z) * side + (y - lo.y): [row_start[r], row_start[r + 1])
  std::vector<float> px, py, pz, nx, ny, nz;
  std::vector<std::uint32_t> cx, cy, cz, voxel;
  std::vector<std::uint32_t> leaf_first, leaf_count, leaf_row, leaf_x, leaf_by_voxel;  // scratch of build()

  std::size_t size() const { return voxel.size(); }

  // The voxels of the cube of `region_side` leaves at leaf coordinates region_lo, with their
  // kernel points (surface or cell centre) from points[].
  void build(const VoxelOctree& octree, const vec3* points, const std::uint32_t region_lo[3], std::uint32_t region_side) {
    side = region_side;
    for (int a = 0; a < 3; ++a) lo[a] = region_lo[a];
    const std::uint32_t hi[3] = {lo[0] + side - 1, lo[1] + side - 1, lo[2] + side - 1};
    leaf_first.clear(), leaf_count.clear(), leaf_row.clear(), leaf_x.clear();
    octree.for_each_leaf_in_range(lo, hi, [&](std::uint32_t first, std::uint32_t count, const std::uint32_t c[3]) {
      leaf_first.push_back(first);
      leaf_count.push_back(count);
      leaf_row.push_back((c[2] - lo[2]) * side + (c[1] - lo[1]));
      leaf_x.push_back(c[0]);
    });
    const std::size_t rows = static_cast<std::size_t>(side) * side;
    row_start.assign(rows + 1, 0);
    std::size_t total = 0;
    for (std::size_t l = 0; l < leaf_row.size(); ++l) row_start[leaf_row[l] + 1] += leaf_count[l], total += leaf_count[l];
    for (std::size_t r = 0; r < rows; ++r) row_start[r + 1] += row_start[r];
    for (auto* v : {&px, &py, &pz, &nx, &ny, &nz}) v->resize(total);
    for (auto* v : {&cx, &cy, &cz, &voxel}) v->resize(total);
    // The walk's order is not Morton order (its stack pops siblings last first), but voxels are
    // stored in Morton order: taking the leaves by their first voxel fills every row in x order.
    std::uint32_t vmin = ~0u, vmax = 0;
    for (std::size_t l = 0; l < leaf_first.size(); ++l)
      vmin = std::min(vmin, leaf_first[l]), vmax = std::max(vmax, leaf_first[l] + leaf_count[l]);
    leaf_by_voxel.assign(vmax > vmin ? vmax - vmin : 0, ~0u);
    for (std::size_t l = 0; l < leaf_first.size(); ++l) leaf_by_voxel[leaf_first[l] - vmin] = static_cast<std::uint32_t>(l);
    const vec3* normals = octree.normals().data();
    // row_start[r] serves as row r's fill cursor, then is restored by one shift.
    for (const std::uint32_t l : leaf_by_voxel) {
      if (l == ~0u) continue;
      const std::uint32_t r = leaf_row[l];
      const std::uint32_t y = lo[1] + r % side, z = lo[2] + r / side;
      for (std::uint32_t v = leaf_first[l]; v < leaf_first[l] + leaf_count[l]; ++v) {
        const std::uint32_t at = row_start[r]++;
        px[at] = points[v].x, py[at] = points[v].y, pz[at] = points[v].z;
        nx[at] = normals[v].x, ny[at] = normals[v].y, nz[at] = normals[v].z;
        cx[at] = leaf_x[l], cy[at] = y, cz[at] = z, voxel[at] = v;
      }
    }
    for (std::size_t r = rows; r > 0; --r) row_start[r] = row_start[r - 1];
    row_start[0] = 0;
  }

  // Calls f(begin, end) for slices covering every voxel whose cell lies in [blo, bhi] (inside the
  // region), perhaps with more of their rows; slices are disjoint and in row order.
  template <class F>
  void for_each_slice(const std::uint32_t blo[3], const std::uint32_t bhi[3], F&& f) const {
    std::uint32_t run_begin = 0, run_end = 0;
    // Most rows of a surface's box are empty: the row loop is kept to plain locals (with y
    // counted alongside the pointer, g++ kept it in a stack slot, a store-to-load chain per row
    // that was a fifth of splat_region's own time).
    const std::uint32_t rows_per_layer = bhi[1] - blo[1] + 1;
    const std::uint32_t* const table = row_start.data();
    const std::uint32_t* const xs = cx.data();
    const std::uint32_t x_lo = blo[0], x_hi = bhi[0];
    for (std::uint32_t z = blo[2]; z <= bhi[2]; ++z) {
      const std::uint32_t* row = table + static_cast<std::size_t>(z - lo[2]) * side + (blo[1] - lo[1]);
      for (const std::uint32_t* const end = row + rows_per_layer; row != end; ++row) {
        std::uint32_t b = row[0], e = row[1];
        if (b == e) continue;
        if (e - b > kWholeRow) {
          b = static_cast<std::uint32_t>(std::lower_bound(xs + b, xs + e, x_lo) - xs);
          e = static_cast<std::uint32_t>(std::upper_bound(xs + b, xs + e, x_hi) - xs);
          if (b == e) continue;
        }
        if (b != run_end) {
          if (run_end > run_begin) f(run_begin, run_end);
          run_begin = b;
        }
        run_end = e;
      }
    }
    if (run_end > run_begin) f(run_begin, run_end);
  }
};

}  // namespace octgi
