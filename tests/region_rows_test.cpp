// RegionRows (stores/octree_splat/region_rows.h), the splat's candidate listing, against the
// octree's own leaf walk: a region's rows hold each of its voxels once, with the voxel's cell,
// normal and kernel point, each row in x order; and the slices for a box cover every voxel whose
// cell lies in the box (they may hold more of its rows, which the splat's box test drops), only
// from the box's rows, each voxel once. The scene mixes planes across all three axes (long rows
// along x, rows of one voxel) with a tilted one, at depth 6: regions 32 and 64 leaves wide, so
// rows both shorter and longer than kWholeRow occur.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <vector>

#include "stores/octree_splat/region_rows.h"
#include "tests/test_util.h"
#include "tracer/core/rng.h"

namespace octgi {
namespace {

Scene planes_across_axes() {
  Scene s;
  s.materials.push_back(Material{"w", Rgb(0.5f), Rgb(0.0f)});
  test::add_quad(s, vec3(-1, -0.3f, -1), vec3(1, -0.3f, -1), vec3(1, -0.3f, 1), vec3(-1, -0.3f, 1), 0);    // y = const
  test::add_quad(s, vec3(0.2f, -1, -1), vec3(0.2f, 1, -1), vec3(0.2f, 1, 1), vec3(0.2f, -1, 1), 0);        // x = const
  test::add_quad(s, vec3(-1, -1, 0.45f), vec3(1, -1, 0.45f), vec3(1, 1, 0.45f), vec3(-1, 1, 0.45f), 0);    // z = const
  test::add_quad(s, vec3(-1, -1, -1), vec3(1, -1, -0.2f), vec3(1, 1, 0.6f), vec3(-1, 1, -0.2f), 0);        // tilted
  s.finalize();
  return s;
}

struct LeafCell {
  std::uint32_t c[3];
};

// The region's voxels by the octree's walk: voxel -> its cell.
std::map<std::uint32_t, LeafCell> walk_region(const VoxelOctree& o, const std::uint32_t lo[3], std::uint32_t side) {
  std::map<std::uint32_t, LeafCell> out;
  const std::uint32_t hi[3] = {lo[0] + side - 1, lo[1] + side - 1, lo[2] + side - 1};
  o.for_each_leaf_in_range(lo, hi, [&](std::uint32_t first, std::uint32_t count, const std::uint32_t* c) {
    for (std::uint32_t v = first; v < first + count; ++v) out[v] = LeafCell{{c[0], c[1], c[2]}};
  });
  return out;
}

TEST(RegionRows, RowsHoldEachRegionVoxelOnceWithItsCellInXOrder) {
  const Scene scene = planes_across_axes();
  VoxelOctree o;
  o.build(scene, VoxelizeParams{6, false, 2});
  const vec3* points = o.surface_points().data();
  std::size_t long_rows = 0, regions_checked = 0;
  for (const std::uint32_t side : {32u, 64u}) {
    for (std::uint32_t r = 0; r < 64u / side * (64u / side) * (64u / side); ++r) {
      const std::uint32_t per = 64u / side;
      const std::uint32_t lo[3] = {r % per * side, r / per % per * side, r / (per * per) * side};
      const auto want = walk_region(o, lo, side);
      RegionRows rows;
      rows.build(o, points, lo, side);
      ASSERT_EQ(rows.size(), want.size());
      ASSERT_EQ(rows.row_start.size(), std::size_t{side} * side + 1);
      std::set<std::uint32_t> seen;
      for (std::size_t row = 0; row < std::size_t{side} * side; ++row) {
        const std::uint32_t b = rows.row_start[row], e = rows.row_start[row + 1];
        ASSERT_LE(b, e);
        long_rows += e - b > RegionRows::kWholeRow;
        for (std::uint32_t i = b; i < e; ++i) {
          const std::uint32_t v = rows.voxel[i];
          ASSERT_TRUE(want.count(v)) << v;
          ASSERT_TRUE(seen.insert(v).second) << v;
          const LeafCell& cell = want.at(v);
          EXPECT_EQ(rows.cx[i], cell.c[0]);
          EXPECT_EQ(rows.cy[i], cell.c[1]);
          EXPECT_EQ(rows.cz[i], cell.c[2]);
          EXPECT_EQ((cell.c[2] - lo[2]) * side + (cell.c[1] - lo[1]), row);
          EXPECT_EQ(rows.px[i], points[v].x);
          EXPECT_EQ(rows.nz[i], o.normals()[v].z);
          if (i > b) {
            EXPECT_LE(rows.cx[i - 1], rows.cx[i]) << "row " << row;
          }
        }
      }
      regions_checked += !want.empty();
    }
  }
  EXPECT_GT(regions_checked, 4u);
  EXPECT_GT(long_rows, 0u);  // the binary-search path has rows to cut
}

TEST(RegionRows, SlicesCoverEveryVoxelOfTheBoxOnceFromTheBoxRowsOnly) {
  const Scene scene = planes_across_axes();
  VoxelOctree o;
  o.build(scene, VoxelizeParams{6, false, 2});
  const std::uint32_t side = 32, lo[3] = {32, 0, 32};
  const auto all = walk_region(o, lo, side);
  ASSERT_FALSE(all.empty());
  RegionRows rows;
  rows.build(o, o.surface_points().data(), lo, side);
  Pcg32 rng(7, 1);
  std::size_t listed_total = 0, wanted_total = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::uint32_t blo[3], bhi[3];
    for (int a = 0; a < 3; ++a) {
      const std::uint32_t u = lo[a] + static_cast<std::uint32_t>(rng.uniform() * side);
      const std::uint32_t w = static_cast<std::uint32_t>(rng.uniform() * (trial % 2 ? 4 : 20));
      blo[a] = u, bhi[a] = std::min(u + w, lo[a] + side - 1);
    }
    std::set<std::uint32_t> listed;
    std::uint32_t last_end = 0;
    rows.for_each_slice(blo, bhi, [&](std::uint32_t b, std::uint32_t e) {
      ASSERT_LT(b, e);
      ASSERT_GE(b, last_end);  // disjoint, in order, and not touching (adjacent ones merge)
      EXPECT_TRUE(b > last_end || last_end == 0);
      last_end = e;
      for (std::uint32_t i = b; i < e; ++i) {
        EXPECT_TRUE(rows.cy[i] >= blo[1] && rows.cy[i] <= bhi[1] && rows.cz[i] >= blo[2] && rows.cz[i] <= bhi[2]);
        EXPECT_TRUE(listed.insert(rows.voxel[i]).second);
      }
    });
    for (const auto& [v, cell] : all) {
      const bool inside = cell.c[0] >= blo[0] && cell.c[0] <= bhi[0] && cell.c[1] >= blo[1] && cell.c[1] <= bhi[1] &&
                          cell.c[2] >= blo[2] && cell.c[2] <= bhi[2];
      if (inside) {
        EXPECT_TRUE(listed.count(v)) << "voxel " << v << " of the box not listed, trial " << trial;
      }
      wanted_total += inside;
    }
    listed_total += listed.size();
  }
  EXPECT_GT(wanted_total, 100u);
  // Short rows are taken whole, long ones cut: the superset stays within a small factor.
  EXPECT_LT(listed_total, 3 * wanted_total);
}

}  // namespace
}  // namespace octgi
