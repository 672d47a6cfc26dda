// octree_splat lookup = "filtered": the analytic scenes within the paper lookup's tolerances,
// irradiance continuous across voxel boundaries (the nearest lookup's steps gone), an answer
// beside the surface where the nearest lookup is black, no answer for the wrong side, batch
// equal to single, 1 and 2 threads bit-identical. Tolerances as in octree_analytic_test.cpp.
#include <gtest/gtest.h>

#include "stores/octree_splat/octree_splat_store.h"
#include "tests/store_checks.h"

namespace octgi {
namespace {

OctreeSplatParams filtered_params(int depth, float width) {
  OctreeSplatParams p;
  p.depth = depth;
  p.filter_width = width;
  p.lookup = "filtered";
  return p;
}

TEST(OctreeFiltered, MatchesPointLightOverPlaneAndFurnaceInterior) {
  for (const char* filter : {"fixed", "adaptive"}) {
    OctreeSplatStore s;
    OctreeSplatParams p = filtered_params(9, 0.15f);
    p.filter = filter;
    p.adaptive_k = 1000;  // as many photons per estimate as the kd stores' analytic tests use
    p.crease = "plane";
    const test::ErrorSummary e = test::point_light_error(s, p);
    test::report("point light", (std::string("octree_splat/d9/filtered/") + filter).c_str(), e);
    EXPECT_LT(std::abs(e.mean_signed), 0.02) << filter;
    EXPECT_LT(e.mean_abs, 0.06) << filter;
    EXPECT_LT(e.max_abs, 0.35) << filter;
    OctreeSplatStore f;
    OctreeSplatParams pf = filtered_params(7, 0.05f);
    pf.filter = filter;
    pf.adaptive_k = 1000;
    const test::FurnaceError fe = test::furnace_error(f, pf);
    test::report("furnace interior", (std::string("octree_splat/d7/filtered/") + filter).c_str(), fe.interior);
    test::report("furnace edges", (std::string("octree_splat/d7/filtered/") + filter).c_str(), fe.edge);
    EXPECT_LT(std::abs(fe.interior.mean_signed), 0.025) << filter;
    EXPECT_LT(fe.interior.mean_abs, 0.08) << filter;
  }
}

// Along a line over the lit plane in steps of 1/50 voxel: the nearest lookup jumps at every voxel
// boundary (the gradient over a voxel plus two estimates' noise); the filtered one moves by about
// 1/50 of such a jump per step.
TEST(OctreeFiltered, IrradianceIsContinuousAcrossVoxelBoundaries) {
  const test::PointLightPlane scene = test::point_light_plane();
  double worst[2] = {0, 0};
  for (int filtered = 0; filtered < 2; ++filtered) {
    OctreeSplatStore s;
    OctreeSplatParams p = filtered_params(9, 0.15f);
    if (!filtered) p.lookup = "nearest";
    s.build(scene.scene, test::point_light_photons(), p);
    const float step = s.octree().voxel_side() / 50;
    double previous = -1;
    for (int i = 0; i < 1000; ++i) {
      const vec3 x(0.3f + step * i, 0.0f, 0.2f);
      const double e = luminance(s.irradiance(x, vec3(0, 1, 0)));
      ASSERT_GT(e, 0.0) << "black at " << x.x;
      if (previous > 0) worst[filtered] = std::max(worst[filtered], std::abs(e - previous) / previous);
      previous = e;
    }
  }
  std::printf("largest relative step over 20 voxels: nearest %.4f, filtered %.4f\n", worst[0], worst[1]);
  EXPECT_GT(worst[0], 0.01);  // the steps exist to be removed
  EXPECT_LT(worst[1], 0.2 * worst[0]);
}

// A quad lit from above, inside a larger domain: a query in the empty cell just past its edge.
TEST(OctreeFiltered, AnswersBesideTheSurfaceWhereNearestIsBlackButNeverTheWrongSide) {
  Scene scene;
  scene.materials.push_back(Material{"black", Rgb(0.0f), Rgb(0.0f)});
  const float y = 0.1234f;
  test::add_quad(scene, vec3(-1, y, -1), vec3(-1, y, 1), vec3(1, y, 1), vec3(1, y, -1), 0);
  for (float c : {-3.0f, 2.9f})  // two specks that widen the cube beyond the quad
    test::add_quad(scene, vec3(c, -1, c), vec3(c, -1, c + 0.1f), vec3(c + 0.1f, -1, c + 0.1f), vec3(c + 0.1f, -1, c), 0);
  scene.point_lights.push_back(PointLight{vec3(0, 2, 0), Rgb(10.0f)});
  scene.finalize();
  KdWaldTracer tracer(scene);
  PhotonParams pp;
  pp.emitted = 200000;
  pp.progress = false;
  const PhotonList photons = trace_photon_list(scene, tracer, pp);
  OctreeSplatStore nearest, filtered;
  OctreeSplatParams p = filtered_params(7, 0.0f);
  filtered.build(scene, photons, p);
  p.lookup = "nearest";
  nearest.build(scene, photons, p);
  const float side = filtered.octree().voxel_side(), ox = filtered.octree().origin().x;
  const float edge_cell = std::floor((1.0f - ox) / side);
  const vec3 beyond(ox + (edge_cell + 1.3f) * side, y, 0.0f), inside(1.0f - 0.5f * side, y, 0.0f);
  ASSERT_GT(beyond.x, 1.0f);
  EXPECT_EQ(luminance(nearest.irradiance(beyond, vec3(0, 1, 0))), 0.0f);
  const float near_edge = luminance(filtered.irradiance(inside, vec3(0, 1, 0)));
  const float answer = luminance(filtered.irradiance(beyond, vec3(0, 1, 0)));
  EXPECT_GT(answer, 0.5f * near_edge);
  EXPECT_LT(answer, 1.5f * near_edge);
  EXPECT_EQ(luminance(filtered.irradiance(inside, vec3(0, -1, 0))), 0.0f);  // the unlit, unvoxelized side
  EXPECT_EQ(luminance(filtered.irradiance(vec3(0, y + 3 * side, 0), vec3(0, 1, 0))), 0.0f);  // off the surface
  // A query normal 10 degrees off every voxel's with query_cos = cos 8 degrees (as where a cell's
  // average normal disagrees with its triangles): nearest is black, filtered takes the voxel
  // facing the query's side.
  const vec3 tilted(std::sin(glm::radians(10.0f)), std::cos(glm::radians(10.0f)), 0.0f);
  OctreeSplatStore strict_nearest, strict_filtered;
  p.query_cos = std::cos(glm::radians(8.0f));
  strict_nearest.build(scene, photons, p);
  p.lookup = "filtered";
  strict_filtered.build(scene, photons, p);
  EXPECT_EQ(luminance(strict_nearest.irradiance(inside, tilted)), 0.0f);
  EXPECT_GT(luminance(strict_filtered.irradiance(inside, tilted)), 0.5f * near_edge);
}

TEST(OctreeFiltered, BatchEqualsSingleAndThreadCountsAgreeBitForBit) {
  const test::Furnace f = test::furnace();
  OctreeSplatParams p = filtered_params(7, 0.05f);
  p.filter = "adaptive";
  OctreeSplatStore one, two;
  one.build(f.scene, test::furnace_photons(), p, BuildContext{1});
  two.build(f.scene, test::furnace_photons(), p, BuildContext{2});
  const auto points = test::furnace_points(500, 3);
  std::vector<QueryPoint> q;
  for (const auto& pt : points) q.push_back(QueryPoint{pt.position, pt.normal});
  test::expect_batch_single_and_other_agree(one, two, q);
}

}  // namespace
}  // namespace octgi
