// octree_splat's occlusion = "planes": a splat is dropped when the segment from the photon to the
// voxel crosses another voxel's plane inside that voxel's cell. A floor with a wall 2 mm thick
// standing on it (voxels of 15.6 mm, kernel h = 3 voxels), photons on one side only: with the
// paper's splat the floor beyond the wall reads light that never reached it; with the planes it
// reads none, while the lit side away from the wall is bit-identical. The wall stands just short
// of the x = 1/2 border of the splat regions (2 threads) and the dark floor is read beyond it, so
// the blockers of a neighbouring region must count. A curved surface
// (an icosphere) must not block itself: its voxels' planes lie above its chords.
#include <gtest/gtest.h>

#include "experiments/lib/ray_sets.h"
#include "stores/octree_splat/octree_splat_store.h"
#include "tests/store_checks.h"

namespace octgi {
namespace {

struct WallScene {
  Scene scene;
  PhotonList photons;  // on the floor at x < 0.497 only, arriving from straight above
};

WallScene wall_scene() {
  WallScene w;
  w.scene.materials.push_back(Material{"w", Rgb(0.5f), Rgb(0.0f)});
  test::add_quad(w.scene, vec3(0, 0, 0), vec3(0, 0, 1), vec3(1, 0, 1), vec3(1, 0, 0), 0);  // floor, +y
  test::add_quad(w.scene, vec3(0.497f, 0, 0), vec3(0.497f, 0, 1), vec3(0.497f, 0.3f, 1), vec3(0.497f, 0.3f, 0), 0);  // -x
  test::add_quad(w.scene, vec3(0.499f, 0, 0), vec3(0.499f, 0.3f, 0), vec3(0.499f, 0.3f, 1), vec3(0.499f, 0, 1), 0);  // +x
  w.scene.finalize();
  Pcg32 rng(5, 6);
  for (int i = 0; i < 300000; ++i)
    w.photons.push_back(
        Photon{vec3(0.497f * rng.uniform(), 0.0f, rng.uniform()), vec3(0, 1, 0), vec3(0, 1, 0), Rgb(1e-4f), 0});
  return w;
}

OctreeSplatParams wall_params() {
  OctreeSplatParams p;
  p.depth = 6;
  p.filter_width = 0.08f;  // h = 0.048: 3 voxel sides of 1/64, 24 wall thicknesses
  return p;
}

TEST(OctreeOcclusion, NoLightThroughAWallThinnerThanTheKernel) {
  const WallScene w = wall_scene();
  ASSERT_LT(w.scene.normals[2].x, -0.9f);
  ASSERT_GT(w.scene.normals[4].x, 0.9f);
  OctreeSplatParams p = wall_params();
  OctreeSplatStore paper, planes;
  paper.build(w.scene, w.photons, p, BuildContext{2});
  p.occlusion = "planes";
  planes.build(w.scene, w.photons, p, BuildContext{2});
  const float voxel = paper.octree().voxel_side();
  ASSERT_GT(paper.filter_radius(), 20 * 0.002f);
  ASSERT_GT(voxel, 5 * 0.002f);
  const double lit = luminance(paper.irradiance(vec3(0.25f, 0.0f, 0.5f), vec3(0, 1, 0)));
  ASSERT_GT(lit, 0.0);
  // The dark side, within the kernel of the lit side's photons.
  double leak_paper = 0, leak_planes = 0;
  for (int i = 1; i < 20; ++i)
    for (float dx : {0.004f, 0.01f, 0.02f, 0.03f}) {
      const vec3 x(0.5f + dx, 0.0f, i / 20.0f);
      leak_paper += luminance(paper.irradiance(x, vec3(0, 1, 0)));
      leak_planes += luminance(planes.irradiance(x, vec3(0, 1, 0)));
    }
  std::printf("dark floor beyond the wall: paper %.4g, planes %.4g (lit floor %.4g)\n", leak_paper / 76,
              leak_planes / 76, lit);
  EXPECT_GT(leak_paper / 76, 0.1 * lit);  // the paper's splat leaks through the wall
  EXPECT_EQ(leak_planes, 0.0);
  // The lit side: away from the wall the same sums; next to it still lit (its own wall face
  // does not block it).
  for (int i = 1; i < 20; ++i) {
    const vec3 x(0.1f + 0.01f * i, 0.0f, i / 20.0f);
    EXPECT_EQ(paper.irradiance(x, vec3(0, 1, 0)), planes.irradiance(x, vec3(0, 1, 0))) << i;
  }
  EXPECT_GT(luminance(planes.irradiance(vec3(0.493f, 0.0f, 0.5f), vec3(0, 1, 0))), 0.4 * lit);
}

TEST(OctreeOcclusion, ACurvedSurfaceDoesNotBlockItself) {
  Scene scene;
  scene.materials.push_back(Material{"w", Rgb(0.5f), Rgb(0.0f)});
  test::add_icosphere(scene, vec3(0.5f), 0.3f, 3, 0);
  scene.finalize();
  PhotonList photons;
  for (const SurfaceSample& a : area_samples(scene, 300000, 9))
    photons.push_back(Photon{scene.point(a.prim, a.u, a.v), scene.normals[a.prim], scene.normals[a.prim], Rgb(1e-4f), 0});
  OctreeSplatParams p;
  p.depth = 6;
  p.filter_width = 0.06f;
  OctreeSplatStore paper, planes;
  paper.build(scene, photons, p);
  p.occlusion = "planes";
  planes.build(scene, photons, p);
  double diff = 0, sum = 0;
  for (const SurfaceSample& a : area_samples(scene, 2000, 10)) {
    const vec3 x = scene.point(a.prim, a.u, a.v), n = scene.normals[a.prim];
    const double e = luminance(paper.irradiance(x, n)), f = luminance(planes.irradiance(x, n));
    diff += std::abs(e - f);
    sum += e;
  }
  std::printf("icosphere: mean |planes - paper| / mean paper = %.5f\n", diff / sum);
  ASSERT_GT(sum, 0.0);
  EXPECT_LT(diff / sum, 1e-3);  // a convex surface loses no splat (without the 5% margin: 0.8%)
}

TEST(OctreeOcclusion, BatchEqualsSingleAndThreadCountsAgreeBitForBit) {
  const WallScene w = wall_scene();
  OctreeSplatParams p = wall_params();
  p.occlusion = "planes";
  p.filter = "adaptive";
  OctreeSplatStore one, two;
  one.build(w.scene, w.photons, p, BuildContext{1});
  two.build(w.scene, w.photons, p, BuildContext{2});
  std::vector<QueryPoint> q;
  Pcg32 rng(1, 2);
  for (int i = 0; i < 500; ++i) q.push_back(QueryPoint{vec3(rng.uniform(), 0.0f, rng.uniform()), vec3(0, 1, 0)});
  test::expect_batch_single_and_other_agree(one, two, q);
}

}  // namespace
}  // namespace octgi
