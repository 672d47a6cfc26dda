// The octree stores' leaf indices answer as the octree's descent, on the Cornell box with traced
// photons, at random points in and around the box with random normals and at points on the
// surfaces with theirs:
// * index = "hash" (stores/common/leaf_hash.h): bit-identical answers, single and batched, for 1
//   and 2 build threads.
// * index = "packed" (stores/common/leaf_answers.h), for octree_splat and kd_to_octree (with its
//   MIP fallback): every lit answer within 2^-10 per channel of the descent's (half precision;
//   plus 2^-39 of the largest value, where halves go subnormal), black exactly where the descent
//   is black except where the normal test sits within 0.005 of query_cos (half-precision normals).
//   Batched answers equal single answers, 1 and 2 build threads give identical answers, memory
//   stays within 64 B per voxel, and the parameters it cannot serve are refused.
#include <gtest/gtest.h>

#include <cstdio>

#include "experiments/lib/ray_sets.h"
#include "stores/kd_to_octree/kd_to_octree_store.h"
#include "stores/octree_splat/octree_splat_store.h"
#include "tests/store_checks.h"
#include "tracer/photons/photon_tracer.h"

namespace octgi {
namespace {

struct Fixture {
  Scene scene = load_scene(test::scene_path("cornell"));
  PhotonList photons;
  std::vector<QueryPoint> points;
  Fixture() {
    KdWaldTracer tracer(scene);
    PhotonParams pp;
    pp.emitted = 50000;
    pp.seed = 3;
    pp.progress = false;
    photons = trace_photon_list(scene, tracer, pp);
    Pcg32 rng(5, 6);
    const vec3 lo = scene.bounds.lo - 0.05f * scene.bounds.extent(), ext = 1.1f * scene.bounds.extent();
    for (int i = 0; i < 4000; ++i) {
      const vec3 x = lo + vec3(rng.uniform(), rng.uniform(), rng.uniform()) * ext;
      points.push_back(QueryPoint{x, glm::normalize(vec3(rng.uniform() - 0.5f, rng.uniform() - 0.5f, rng.uniform() - 0.5f))});
    }
    for (const auto& a : area_samples(scene, 4000, 9)) points.push_back(QueryPoint{scene.point(a.prim, a.u, a.v), scene.normals[a.prim]});
  }
};

TEST(LeafHash, HashIndexAnswersExactlyAsTheOctreeDescent) {
  Fixture f;
  for (int depth : {6, 9, 10}) {
    OctreeSplatParams p;
    p.depth = depth;
    OctreeSplatStore tree, hash;
    tree.build(f.scene, f.photons, p, BuildContext{1});
    p.index = "hash";
    hash.build(f.scene, f.photons, p, BuildContext{2});
    std::vector<Rgb> batch(f.points.size());
    hash.irradiance_batch(f.points.data(), batch.data(), batch.size());
    std::size_t lit = 0;
    for (std::size_t i = 0; i < f.points.size(); ++i) {
      const Rgb a = tree.irradiance(f.points[i].position, f.points[i].normal);
      const Rgb b = hash.irradiance(f.points[i].position, f.points[i].normal);
      ASSERT_EQ(a, b) << "depth " << depth << " point " << i;
      ASSERT_EQ(a, batch[i]) << "depth " << depth << " point " << i;
      lit += luminance(a) > 0;
    }
    EXPECT_GT(lit, 50u) << depth;  // the comparison covers lit leaves, not only empty ones
    EXPECT_GT(hash.memory_bytes(), tree.memory_bytes());
    EXPECT_LT(hash.memory_bytes(), tree.memory_bytes() + 64 * hash.voxel_count() + 4096);  // bounded by the voxels
  }
}

// Some voxel of the point's cell has its normal within 0.005 of min_cos: half-precision normals may
// decide its normal test either way.
bool near_threshold(const VoxelOctree& oct, const QueryPoint& q, float min_cos) {
  const std::uint32_t e = oct.leaf_entry(q.position);
  if (e == 0) return false;
  for (std::uint32_t v = VoxelOctree::first_voxel(e), end = v + VoxelOctree::voxel_run(e); v < end; ++v)
    if (std::abs(glm::dot(oct.normals()[v], q.normal) - min_cos) < 0.005f) return true;
  return false;
}

// Counts of how the packed answers relate to the descent's.
struct Agreement {
  std::size_t lit = 0, boundary = 0;
};

// `near_boundary(i)`: the normal test of point i is within the quantization's reach of query_cos.
// `largest`: the store's largest irradiance channel; halves keep 11 bits down to 2^-29 of it and
// an absolute 2^-40 of it below.
template <class S, class NearBoundary>
Agreement expect_packed_matches_descent(const S& descent, const S& packed, const std::vector<QueryPoint>& points,
                                        float largest, NearBoundary&& near_boundary) {
  Agreement a;
  std::vector<Rgb> batch(points.size());
  packed.irradiance_batch(points.data(), batch.data(), batch.size());
  const std::vector<Rgb> looped = test::single_lookup_answers(packed, points);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Rgb want = descent.irradiance(points[i].position, points[i].normal);
    const Rgb got = packed.irradiance(points[i].position, points[i].normal);
    EXPECT_EQ(got, batch[i]) << "point " << i;
    EXPECT_EQ(got, looped[i]) << "point " << i;
    const bool want_lit = luminance(want) > 0, got_lit = luminance(got) > 0;
    if (want_lit != got_lit || (want_lit && std::abs(luminance(got) - luminance(want)) > 0.01f * luminance(want))) {
      // Not the same voxel: only a normal test at the threshold may flip.
      EXPECT_TRUE(near_boundary(i)) << "point " << i << " descent " << luminance(want) << " packed " << luminance(got);
      ++a.boundary;
      continue;
    }
    a.lit += want_lit;
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(got[c], want[c], std::ldexp(want[c], -10) + std::ldexp(largest, -39)) << "point " << i;
  }
  std::printf("packed vs descent: %zu points, %zu lit and equal within the packing, %zu at the normal threshold\n",
              points.size(), a.lit, a.boundary);
  return a;
}

TEST(LeafAnswers, PackedOctreeSplatAnswersAsTheDescentWithinHalfPrecision) {
  Fixture f;
  for (int depth : {6, 9}) {  // the top table is the whole tree at 6, three levels below it at 9
    SCOPED_TRACE(depth);
    OctreeSplatParams p;
    p.depth = depth;
    OctreeSplatStore descent, packed, packed2;
    descent.build(f.scene, f.photons, p, BuildContext{1});
    p.index = "packed";
    packed.build(f.scene, f.photons, p, BuildContext{2});
    packed2.build(f.scene, f.photons, p, BuildContext{1});
    auto near_boundary = [&](std::size_t i) { return near_threshold(descent.octree(), f.points[i], p.query_cos); };
    float largest = 0;
    for (std::size_t v = 0; v < descent.voxel_count(); ++v) largest = std::max(largest, max_component(descent.voxel_irradiance(v)));
    const Agreement a = expect_packed_matches_descent(descent, packed, f.points, largest, near_boundary);
    EXPECT_GT(a.lit, 300u);             // the comparison covers the surfaces, not only empty cells
    EXPECT_LT(a.boundary, a.lit / 200);  // and the threshold cases are rare
    for (const QueryPoint& q : f.points)
      ASSERT_EQ(packed.irradiance(q.position, q.normal), packed2.irradiance(q.position, q.normal));
    EXPECT_LT(packed.memory_bytes(), descent.memory_bytes() + 64 * packed.voxel_count() + 4096);
  }
}

TEST(LeafAnswers, PackedKdToOctreeAnswersAsTheDescentIncludingTheMipFallback) {
  Fixture f;
  KdToOctreeParams p;
  p.depth = 8;
  p.knn.k = 20;
  p.knn.max_radius = 6.0f;  // short reach: many voxels stay unfilled, so the fallback is exercised
  KdToOctreeStore descent, packed;
  descent.build(f.scene, f.photons, p, BuildContext{2});
  p.index = "packed";
  packed.build(f.scene, f.photons, p, BuildContext{1});
  auto near_boundary = [&](std::size_t i) { return near_threshold(descent.octree(), f.points[i], p.query_cos); };
  // kd_to_octree's voxels are k-NN estimates: bounded by the brightest the test points see, and a
  // tolerance from that bound only loosens the tiny values'.
  float largest = 0;
  for (const QueryPoint& q : f.points) largest = std::max(largest, max_component(descent.irradiance(q.position, q.normal)));
  const Agreement a = expect_packed_matches_descent(descent, packed, f.points, 4 * largest, near_boundary);
  EXPECT_GT(a.lit, 1000u);
  EXPECT_LT(a.boundary, a.lit / 200);
}

TEST(LeafAnswers, ParametersThePackedIndexCannotServeAreRefused) {
  OctreeSplatParams p;
  p.index = "packed";
  p.depth = LeafAnswers::kMaxDepth + 1;
  EXPECT_THROW(validate_params(p), ParamError);
  p.depth = 9;
  EXPECT_NO_THROW(validate_params(p));
  p.lookup = "filtered";  // the filtered lookup reads the octree's neighbours, not the hash
  EXPECT_THROW(validate_params(p), ParamError);
  KdToOctreeParams k;
  k.index = "packed";
  k.depth = LeafAnswers::kMaxDepth + 1;
  EXPECT_THROW(validate_params(k), ParamError);
}

}  // namespace
}  // namespace octgi
