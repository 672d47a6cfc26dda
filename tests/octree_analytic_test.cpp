// octree_splat and kd_to_octree against the analytic scenes, and the splat kernel's
// normalization. Tolerances (stated):
//   point light (depth 9, filter width 0.15, h = 0.095: ~2200 photons per disk under the light,
//     ~200 at the farthest points, so noise 3%..10%): |mean| < 2%, mean |error| < 6%, max < 35%;
//   furnace interior (depth 7, filter width 0.05): |mean| < 2.5%, mean |error| < 8%.
// Edge bias is printed beside the kd-tree stores' (see kd_stores_analytic_test).
#include <gtest/gtest.h>

#include "stores/kd_to_octree/kd_to_octree_store.h"
#include "stores/octree_splat/octree_splat_store.h"
#include "tests/store_checks.h"

namespace octgi {
namespace {

void expect_point_light(const test::ErrorSummary& e) {
  EXPECT_LT(std::abs(e.mean_signed), 0.02);
  EXPECT_LT(e.mean_abs, 0.06);
  EXPECT_LT(e.max_abs, 0.35);
}

TEST(OctreeAnalytic, OctreeSplatMatchesPointLightOverPlane) {
  for (const char* index : {"octree", "packed"}) {
    OctreeSplatStore s;
    OctreeSplatParams p;
    p.depth = 9;
    p.filter_width = 0.15f;
    p.index = index;
    auto e = test::point_light_error(s, p);
    test::report("point light", (std::string("octree_splat/d9/") + index).c_str(), e);
    expect_point_light(e);
  }
}

TEST(OctreeAnalytic, CellCentreDistanceBiasesIrradianceLow) {
  // The paper measures the kernel distance to the voxel centre, up to half a voxel off the
  // surface; the kernel then integrates to (1 - a^2)^3 < 1 over the disk (a = offset / h).
  // Here the plane lies on cell faces, the worst case (a = 1/3, -30%). Reported, and the reason
  // "surface" is the default.
  OctreeSplatStore s;
  OctreeSplatParams p;
  p.depth = 9;
  p.distance = "center";
  auto e = test::point_light_error(s, p);
  test::report("point light", "octree_splat/d9/center", e);
  EXPECT_LT(e.mean_signed, -0.2);
  EXPECT_GT(e.mean_signed, -0.4);
}

TEST(OctreeAnalytic, KdToOctreeMatchesPointLightOverPlane) {
  for (const char* index : {"octree", "packed"}) {
    KdToOctreeStore s;
    KdToOctreeParams p;
    p.depth = 9;
    p.knn.k = 1000;
    p.index = index;
    auto e = test::point_light_error(s, p);
    test::report("point light", (std::string("kd_to_octree/d9/") + index).c_str(), e);
    expect_point_light(e);
  }
}

TEST(OctreeAnalytic, OctreeStoresMatchFurnaceInteriorAndReportEdgeBias) {
  {
    OctreeSplatStore s;
    OctreeSplatParams p;
    p.depth = 7;
    p.filter_width = 0.05f;
    auto e = test::furnace_error(s, p);
    test::report("furnace interior", "octree_splat/d7", e.interior);
    test::report("furnace edges", "octree_splat/d7", e.edge);
    EXPECT_LT(std::abs(e.interior.mean_signed), 0.025);
    EXPECT_LT(e.interior.mean_abs, 0.08);
  }
  {
    KdToOctreeStore s;
    KdToOctreeParams p;
    p.depth = 7;
    p.knn.k = 1000;
    auto e = test::furnace_error(s, p);
    test::report("furnace interior", "kd_to_octree/d7", e.interior);
    test::report("furnace edges", "kd_to_octree/d7", e.edge);
    EXPECT_LT(std::abs(e.interior.mean_signed), 0.025);
    EXPECT_LT(e.interior.mean_abs, 0.08);
  }
}

// A dense regular grid of equal photons on a plane: the splat at any voxel is the kernel-weighted
// density; since K integrates to one over the disk, it equals density * power (discretization of
// the grid aside), and it equals a brute-force double sum over the photons to float accuracy.
TEST(OctreeAnalytic, SplatOfUniformDensityEqualsKernelWeightedDensity) {
  Scene scene;
  scene.materials.push_back(Material{"w", Rgb(0.5f), Rgb(0.0f)});
  test::add_quad(scene, vec3(0, 0, 0), vec3(0, 0, 1), vec3(1, 0, 1), vec3(1, 0, 0), 0);  // normal +y
  scene.finalize();
  PhotonList photons;
  const int grid = 400;
  const float power = 1e-3f;
  for (int i = 0; i < grid; ++i)
    for (int j = 0; j < grid; ++j)
      photons.push_back(Photon{vec3((i + 0.5f) / grid, 0.0f, (j + 0.5f) / grid), vec3(0, 1, 0), vec3(0, 1, 0), Rgb(power), 0});
  OctreeSplatStore s;
  OctreeSplatParams p;
  p.depth = 6;
  s.build(scene, photons, p);
  const double density_power = static_cast<double>(grid) * grid * power;  // per unit area
  const double h = s.filter_radius();
  std::size_t checked = 0;
  for (const vec3 q : {vec3(0.5f, 0.0f, 0.5f), vec3(0.3f, 0.0f, 0.62f), vec3(0.71f, 0.0f, 0.28f)}) {
    Rgb e = s.irradiance(q, vec3(0, 1, 0));
    EXPECT_NEAR(e.r, density_power, 0.01 * density_power);
    ++checked;
  }
  // Against the brute-force sum at each voxel's surface point.
  const auto& pts = s.octree().surface_points();
  for (std::size_t v = 0; v < s.voxel_count(); v += 97) {
    const vec3 c = pts[v];
    if (c.x < 0.2f || c.x > 0.8f || c.z < 0.2f || c.z > 0.8f) continue;
    double sum = 0;
    for (const Photon& ph : photons) {
      const double d2 = glm::dot(ph.position - c, ph.position - c) / (h * h);
      if (d2 < 1) sum += ph.power.r * 3.0 / (kPi * h * h) * (1 - d2) * (1 - d2);
    }
    EXPECT_NEAR(s.voxel_irradiance(v).r, sum, 2e-6 * sum);
    ++checked;
  }
  EXPECT_GT(checked, 10u);
}

// A tilted plane (its voxels span every x, y and z layer of the group boxes), random photons:
// every voxel's sum equals the brute-force kernel sum over all photons to float accuracy, on 1
// and 2 threads. A photon scans only the candidates of its own z layers (splat_pass.cpp), so a
// layer it skipped that held a voxel it reaches would leave that voxel short here.
TEST(OctreeAnalytic, SplatOnTiltedPlaneEqualsBruteForceAtEveryVoxel) {
  Scene scene;
  scene.materials.push_back(Material{"w", Rgb(0.5f), Rgb(0.0f)});
  test::add_quad(scene, vec3(0, 0, 0), vec3(0, 0.4f, 1), vec3(1, 0.7f, 1), vec3(1, 0.3f, 0), 0);
  scene.finalize();
  const vec3 normal = scene.normals[0];
  ASSERT_GT(normal.y, 0.5f);
  Pcg32 rng(11, 0);
  PhotonList photons;
  for (int i = 0; i < 20000; ++i) {
    const float x = rng.uniform(), z = rng.uniform();
    photons.push_back(Photon{vec3(x, 0.3f * x + 0.4f * z, z), normal, normal, Rgb(1e-3f * (0.5f + rng.uniform())), 0});
  }
  OctreeSplatParams p;
  p.depth = 6;
  p.filter_width = 0.08f;
  for (int threads : {1, 2}) {
    OctreeSplatStore s;
    s.build(scene, photons, p, BuildContext{threads});
    const double h = s.filter_radius();
    const auto& pts = s.octree().surface_points();
    ASSERT_GT(s.voxel_count(), 500u);
    std::size_t reached = 0;
    for (std::size_t v = 0; v < s.voxel_count(); ++v) {
      const vec3 c = pts[v];
      double sum = 0;
      for (const Photon& ph : photons) {
        const double d2 = glm::dot(ph.position - c, ph.position - c) / (h * h);
        if (d2 < 1) sum += ph.power.r * 3.0 / (kPi * h * h) * (1 - d2) * (1 - d2);
      }
      reached += sum > 0;
      EXPECT_NEAR(s.voxel_irradiance(v).r, sum, 2e-6 * sum + 1e-9) << "voxel " << v << ", threads " << threads;
    }
    EXPECT_EQ(reached, s.voxel_count());
  }
}

}  // namespace
}  // namespace octgi
