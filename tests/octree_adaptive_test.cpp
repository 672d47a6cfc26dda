// octree_splat's adaptive filter (filter = "adaptive"): the kernel width comes from a pilot count
// of the photon density so a kernel holds about adaptive_k photons, as k-NN's disk does. Pinned
// here: on the furnace (uniform density) it is unbiased in the interior and as noisy as kd_knn
// with the same k (the default fixed filter at this photon count holds far fewer photons and is
// noisier); on the point light it follows the falloff; its widths shrink where photons are
// dense; the stream pipeline gives the list's answers; 1 and 2 threads are bit-identical.
// Tolerances: furnace interior, 2575 points, k = 50: |mean| < 2.5% (per-point noise ~19%, shared
// photons between neighbouring points widen the mean's spread); point light as
// octree_analytic_test (|mean| < 2%, mean |error| < 6%).
#include <gtest/gtest.h>

#include "stores/kd_knn/kd_knn_store.h"
#include "stores/octree_splat/octree_splat_store.h"
#include "tests/store_checks.h"

namespace octgi {
namespace {

OctreeSplatParams adaptive(int depth, int k = 50) {
  OctreeSplatParams p;
  p.depth = depth;
  p.filter = "adaptive";
  p.adaptive_k = k;
  return p;
}

TEST(OctreeAdaptive, FurnaceInteriorIsUnbiasedAndAsNoisyAsKnnWithTheSameK) {
  OctreeSplatStore fixed, adapt;
  OctreeSplatParams fp;
  fp.depth = 9;
  const auto ef = test::furnace_error(fixed, fp), ea = test::furnace_error(adapt, adaptive(9));
  KdKnnStore knn;
  const auto ek = test::furnace_error(knn, KdKnnParams{});
  test::report("furnace interior", "octree_splat/d9 fixed", ef.interior);
  test::report("furnace interior", "octree_splat/d9 adaptive", ea.interior);
  test::report("furnace interior", "kd_knn k=50", ek.interior);
  EXPECT_LT(std::abs(ea.interior.mean_signed), 0.025);
  // Mean |error| of a biweight estimate with k photons: ~0.8 x sqrt(9/5/k) = 15% at k = 50.
  EXPECT_LT(ea.interior.mean_abs, 1.3 * ek.interior.mean_abs);
  EXPECT_LT(ea.interior.mean_abs, ef.interior.mean_abs);
}

TEST(OctreeAdaptive, PointLightFollowsTheFalloffWithWidthsShrinkingWhereDense) {
  OctreeSplatStore s;
  const auto e = test::point_light_error(s, adaptive(9, 1000));
  test::report("point light", "octree_splat/d9 adaptive k=1000", e);
  EXPECT_LT(std::abs(e.mean_signed), 0.02);
  EXPECT_LT(e.mean_abs, 0.06);
  // Under the light the photons are ~8x denser than 2 units out: the width there is smaller.
  EXPECT_LT(s.kernel_radius_at(vec3(0, 0, 0)), 0.7f * s.kernel_radius_at(vec3(2, 0, 0)));
}

TEST(OctreeAdaptive, StreamEqualsListAndThreadsDoNotChangeTheAnswers) {
  test::Furnace f = test::furnace();
  const PhotonList& photons = test::furnace_photons();
  OctreeSplatStore list1, list2, stream;
  const OctreeSplatParams p = adaptive(7);
  list1.build(f.scene, photons, p, BuildContext{1});
  list2.build(f.scene, photons, p, BuildContext{2});
  stream.prepare(f.scene, p, BuildContext{2});
  const std::size_t half = photons.size() / 2;
  stream.add_photons(PhotonList(photons.begin(), photons.begin() + static_cast<std::ptrdiff_t>(half)));
  stream.add_photons(PhotonList(photons.begin() + static_cast<std::ptrdiff_t>(half), photons.end()));
  stream.finish();
  ASSERT_EQ(list1.voxel_count(), list2.voxel_count());
  for (std::size_t i = 0; i < list1.voxel_count(); ++i) {
    ASSERT_EQ(list1.voxel_irradiance(i), list2.voxel_irradiance(i)) << i;
    ASSERT_EQ(list1.voxel_irradiance(i), stream.voxel_irradiance(i)) << i;
  }
}

}  // namespace
}  // namespace octgi
