// octree_splat's crease = "plane": a photon reaches a voxel only within half a voxel side of the
// voxel's plane. Two faces meet at an edge (top y = 1, normal +y; front z = 1, normal +z); only
// the top face receives photons, arriving from above and in front so that both faces' voxels
// pass the facing test. With the paper's splat the front face reads light near the edge that
// never reached it (the crease leak); with the plane test only the top-face photons within half
// a voxel of the edge still reach it (the edge belongs to both faces), so the leak falls by the
// share of photons in that strip (measured: 4.60 -> 1.74 at 1.5 voxels below the edge, h = 3
// voxels), while the top face reads exactly the same.
#include <gtest/gtest.h>

#include "stores/octree_splat/octree_splat_store.h"
#include "tests/store_checks.h"

namespace octgi {
namespace {

TEST(OctreeCrease, PlaneTestStopsTheTopFaceLightingTheFrontFace) {
  Scene scene;
  scene.materials.push_back(Material{"w", Rgb(0.5f), Rgb(0.0f)});
  test::add_quad(scene, vec3(0, 1, 0), vec3(0, 1, 1), vec3(1, 1, 1), vec3(1, 1, 0), 0);  // top, normal +y
  test::add_quad(scene, vec3(0, 0, 1), vec3(1, 0, 1), vec3(1, 1, 1), vec3(0, 1, 1), 0);  // front, normal +z
  scene.finalize();
  ASSERT_GT(scene.normals[0].y, 0.9f);
  ASSERT_GT(scene.normals[2].z, 0.9f);
  PhotonList photons;
  Pcg32 rng(3, 4);
  const vec3 incident = glm::normalize(vec3(0, 1, 1));
  for (int i = 0; i < 200000; ++i)
    photons.push_back(Photon{vec3(rng.uniform(), 1.0f, rng.uniform()), vec3(0, 1, 0), incident, Rgb(1e-4f), 0});
  OctreeSplatParams p;
  p.depth = 6;
  p.filter_width = 0.08f;  // h = 0.048, 3 voxel sides of 1/64
  OctreeSplatStore paper, plane;
  paper.build(scene, photons, p);
  p.crease = "plane";
  p.crease_coverage = false;  // the plane test alone (the coverage's boost is pinned below)
  plane.build(scene, photons, p);
  const float voxel = paper.octree().voxel_side();
  ASSERT_GT(paper.filter_radius(), 2.5f * voxel);
  // The front face, 1.5 voxels below the edge (within the kernel of the top face's photons).
  double leak_paper = 0, leak_plane = 0;
  for (int i = 1; i < 20; ++i) {
    const vec3 x(i / 20.0f, 1.0f - 1.5f * voxel, 1.0f);
    leak_paper += luminance(paper.irradiance(x, vec3(0, 0, 1)));
    leak_plane += luminance(plane.irradiance(x, vec3(0, 0, 1)));
  }
  // The top face, away from the edge: the same irradiance either way.
  for (int i = 1; i < 20; ++i) {
    const vec3 x(i / 20.0f, 1.0f, 0.5f);
    EXPECT_EQ(paper.irradiance(x, vec3(0, 1, 0)), plane.irradiance(x, vec3(0, 1, 0))) << i;
  }
  const double top = luminance(paper.irradiance(vec3(0.5f, 1.0f, 0.5f), vec3(0, 1, 0)));
  std::printf("front face 1.5 voxels below the edge: paper %.4g, plane %.4g (top face %.4g)\n", leak_paper / 19,
              leak_plane / 19, top);
  EXPECT_GT(leak_paper / 19, 0.05 * top);  // the paper's splat leaks
  EXPECT_LT(leak_plane, 0.5 * leak_paper);
}

// One face lit uniformly; near its free edge a kernel disk lies partly off the surface, so the
// splat reads low there by the disk's missing share (about half at the edge itself). crease_coverage
// divides by that share: within one kernel radius of the edge the irradiance reads as the
// interior's, while the interior stays bit-identical.
TEST(OctreeCrease, CoverageRenormalizationMakesAnEdgeReadAsTheInterior) {
  Scene scene;
  scene.materials.push_back(Material{"w", Rgb(0.5f), Rgb(0.0f)});
  test::add_quad(scene, vec3(0, 1, 0), vec3(0, 1, 1), vec3(1, 1, 1), vec3(1, 1, 0), 0);  // normal +y
  scene.finalize();
  PhotonList photons;
  Pcg32 rng(7, 8);
  for (int i = 0; i < 400000; ++i)
    photons.push_back(Photon{vec3(rng.uniform(), 1.0f, rng.uniform()), vec3(0, 1, 0), vec3(0, 1, 0), Rgb(1e-4f), 0});
  // h = 3 voxels (every column a node) and h = 12 voxels (every third column: wide kernels
  // sample the columns).
  for (float width : {0.08f, 0.36f}) {
    OctreeSplatParams p;
    p.depth = 6;
    p.filter_width = width;
    p.crease = "plane";
    p.crease_coverage = false;
    OctreeSplatStore cut, covered;
    cut.build(scene, photons, p);
    p.crease_coverage = true;
    covered.build(scene, photons, p);
    const float voxel = cut.octree().voxel_side(), h = cut.filter_radius();
    double interior = 0;
    for (int i = 0; i < 10; ++i) interior += luminance(cut.irradiance(vec3(0.3f + 0.04f * i, 1.0f, 0.5f), vec3(0, 1, 0))) / 10;
    for (int i = 0; i < 10; ++i) {  // the interior: untouched
      const vec3 x(0.3f + 0.04f * i, 1.0f, 0.5f);
      EXPECT_EQ(cut.irradiance(x, vec3(0, 1, 0)), covered.irradiance(x, vec3(0, 1, 0)));
    }
    // Rows of voxel centres at 0.5, 1.5 and 2.5 kernel-thirds from the edge z = 1 (within h).
    for (float from_edge : {0.5f, 1.5f, 2.5f}) {
      const float voxels = from_edge * h / voxel / 3.0f;
      double low = 0, fixed = 0;
      const int m = 30;
      for (int i = 0; i < m; ++i) {
        const vec3 x(0.3f + 0.4f * i / m, 1.0f, 1.0f - (std::floor(voxels) + 0.5f) * voxel);
        low += luminance(cut.irradiance(x, vec3(0, 1, 0))) / m;
        fixed += luminance(covered.irradiance(x, vec3(0, 1, 0))) / m;
      }
      std::printf("%.1f voxels from the edge (h = %.1f voxels): cut disk %.3f, renormalized %.3f of the interior\n",
                  std::floor(voxels) + 0.5f, h / voxel, low / interior, fixed / interior);
      if (from_edge < 1.0f) {
        EXPECT_LT(low / interior, 0.8);  // the bias being fixed
      }
      EXPECT_NEAR(fixed / interior, 1.0, 0.06);
    }
  }
}

TEST(OctreeCrease, PlaneNeedsTheSurfaceDistance) {
  OctreeSplatParams p;
  p.crease = "plane";
  p.distance = "center";
  EXPECT_THROW(validate_params(p), ParamError);
}

}  // namespace
}  // namespace octgi
