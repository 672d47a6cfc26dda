// VoxelOctree::build (stores/common/voxel_octree.cpp) gives the same octree on any thread count:
// its set-up runs on all threads and its regions go out in chunks (four per thread) to whichever
// thread is free, so the chunk a region lands in, and the thread that voxelizes it, change with
// the thread count and the timing; the voxels, their order and the node blocks must not. The
// scene mixes a closed box (large triangles in many regions) with thousands of small random
// triangles spread over the cube (a few leaves each), so that the chunks are uneven.
#include <gtest/gtest.h>

#include <cstring>

#include "stores/common/voxel_octree.h"
#include "tests/test_util.h"
#include "tracer/core/rng.h"

namespace octgi {
namespace {

Scene box_and_random_triangles() {
  Scene s;
  s.materials.push_back(Material{"w", Rgb(0.5f), Rgb(0.0f)});
  test::add_inward_box(s, vec3(-1.0f), vec3(1.0f), 0);
  Pcg32 rng(11, 3);
  auto coordinate = [&] { return -0.9f + 1.8f * rng.uniform(); };
  for (int i = 0; i < 4000; ++i) {
    const vec3 a(coordinate(), coordinate(), coordinate());
    const vec3 b = a + 0.05f * vec3(rng.uniform(), rng.uniform(), rng.uniform() - 0.5f);
    const vec3 c = a + 0.05f * vec3(rng.uniform() - 0.5f, rng.uniform(), rng.uniform());
    s.add_triangle({a, b, c}, 0);
  }
  s.finalize();
  return s;
}

template <class V>
bool same_bytes(const V& a, const V& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0;
}

TEST(VoxelOctree, BuildGivesTheSameVoxelsAndNodesOnAnyThreadCount) {
  const Scene scene = box_and_random_triangles();
  for (int depth : {5, 7}) {
    VoxelOctree one;
    const VoxelizeStats s1 = one.build(scene, VoxelizeParams{depth, false, 1});
    ASSERT_GT(s1.voxels, 4000u);
    for (int threads : {2, 3, 5}) {
      VoxelOctree many;
      const VoxelizeStats s = many.build(scene, VoxelizeParams{depth, false, threads});
      EXPECT_EQ(s.pairs, s1.pairs) << depth << " " << threads;
      EXPECT_EQ(s.leaves, s1.leaves) << depth << " " << threads;
      EXPECT_TRUE(same_bytes(many.normals(), one.normals())) << depth << " " << threads;
      EXPECT_TRUE(same_bytes(many.surface_points(), one.surface_points())) << depth << " " << threads;
      EXPECT_TRUE(same_bytes(many.nodes(), one.nodes())) << depth << " " << threads;
    }
  }
}

}  // namespace
}  // namespace octgi
