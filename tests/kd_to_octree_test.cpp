// kd_to_octree's descent against a brute-force reference built from its parts: the octree's own
// leaf voxels (normals, surface points) and a kd_knn store with the same parameters, whose
// estimate at a voxel's surface point is that voxel's fill. On the Cornell box with traced
// photons and a short k-NN reach (many voxels stay unfilled), at points on the surfaces with
// their normals and with random ones:
// * mip_fallback off: the answer is the first voxel of the query's leaf whose normal passes the
//   test and whose estimate is not zero, bit for bit, else black. An unfilled voxel never
//   answers, even where it is the first whose normal passes.
// * mip_fallback on: the same answer wherever the leaf has such a voxel; where its only matching
//   voxels are unfilled, an ancestor level answers (lit), never the unfilled voxel's black.
#include <gtest/gtest.h>

#include "experiments/lib/ray_sets.h"
#include "stores/kd_to_octree/kd_to_octree_store.h"
#include "tests/store_checks.h"
#include "tracer/photons/photon_tracer.h"

namespace octgi {
namespace {

struct Reference {
  enum Kind { kNoLeaf, kNoMatch, kOnlyUnfilledMatch, kFilledMatch };
  Kind kind = kNoLeaf;
  Rgb answer{0.0f};
  bool unfilled_before = false;  // an unfilled matching voxel comes before the answering one
};

// The store's descent spelled out: the leaf's voxels in order, each voxel's fill recomputed.
Reference reference(const VoxelOctree& octree, const KdKnnStore& knn, const QueryPoint& q, float query_cos) {
  Reference r;
  const std::uint32_t entry = octree.leaf_entry(q.position);
  if (entry == 0) return r;
  r.kind = Reference::kNoMatch;
  for (std::uint32_t i = VoxelOctree::first_voxel(entry), e = i + VoxelOctree::voxel_run(entry); i < e; ++i) {
    if (!(glm::dot(octree.normals()[i], q.normal) > query_cos)) continue;
    const Rgb fill = knn.irradiance(octree.surface_points()[i], octree.normals()[i]);
    if (!(max_component(fill) > 0)) {
      r.kind = Reference::kOnlyUnfilledMatch;
      r.unfilled_before = true;
      continue;
    }
    r.kind = Reference::kFilledMatch;
    r.answer = fill;
    return r;
  }
  return r;
}

struct Fixture {
  Scene scene = load_scene(test::scene_path("cornell"));
  PhotonList photons;
  std::vector<QueryPoint> points;
  Fixture() {
    KdWaldTracer tracer(scene);
    PhotonParams pp;
    pp.emitted = 30000;
    pp.seed = 7;
    pp.progress = false;
    photons = trace_photon_list(scene, tracer, pp);
    Pcg32 rng(11, 12);
    for (const auto& a : area_samples(scene, 6000, 13)) {
      const vec3 x = scene.point(a.prim, a.u, a.v);
      points.push_back(QueryPoint{x, scene.normals[a.prim]});
      points.push_back(QueryPoint{x, glm::normalize(scene.normals[a.prim] +
                                                    vec3(rng.uniform() - 0.5f, rng.uniform() - 0.5f, rng.uniform() - 0.5f))});
    }
  }
};

KdToOctreeParams short_reach_params(bool mip_fallback) {
  KdToOctreeParams p;
  p.depth = 8;
  p.knn.k = 20;
  p.knn.max_radius = 12.0f;  // short reach: many voxels get no estimate
  p.mip_fallback = mip_fallback;
  return p;
}

TEST(KdToOctree, DescentAnswersTheLeafsFirstFilledMatchingVoxelElseBlack) {
  Fixture f;
  KdKnnStore knn;
  knn.build(f.scene, f.photons, short_reach_params(false).knn, BuildContext{1});
  std::size_t skipped_total = 0;
  // query_cos = -0.9 lets nearly every voxel of a leaf pass the normal test, so leaves on edges
  // and corners have an unfilled voxel before a filled one.
  for (float query_cos : {0.7f, -0.9f}) {
    SCOPED_TRACE(query_cos);
    KdToOctreeParams p = short_reach_params(false);
    p.query_cos = query_cos;
    KdToOctreeStore store;
    store.build(f.scene, f.photons, p, BuildContext{2});
    std::size_t counts[4] = {}, skipped = 0;
    for (const QueryPoint& q : f.points) {
      const Reference r = reference(store.octree(), knn, q, p.query_cos);
      ++counts[r.kind];
      skipped += r.kind == Reference::kFilledMatch && r.unfilled_before;
      ASSERT_EQ(store.irradiance(q.position, q.normal), r.answer) << "kind " << r.kind;
    }
    std::printf("query_cos %.1f, points %zu: no leaf %zu, no matching voxel %zu, only unfilled matches %zu, filled "
                "match %zu (%zu past an unfilled match)\n",
                query_cos, f.points.size(), counts[0], counts[1], counts[2], counts[3], skipped);
    EXPECT_GT(counts[Reference::kFilledMatch], f.points.size() / 4);  // the comparison covers lit surfaces
    EXPECT_GT(counts[Reference::kOnlyUnfilledMatch], 50u);            // and unlit ones
    skipped_total += skipped;
  }
  EXPECT_GT(skipped_total, 0u);  // and answers found past an unfilled voxel
}

TEST(KdToOctree, MipFallbackAnswersWhereTheLeafsOnlyMatchesAreUnfilled) {
  Fixture f;
  const KdToOctreeParams p = short_reach_params(true);
  KdToOctreeStore with, without;
  with.build(f.scene, f.photons, p, BuildContext{2});
  without.build(f.scene, f.photons, short_reach_params(false), BuildContext{1});
  KdKnnStore knn;
  knn.build(f.scene, f.photons, p.knn, BuildContext{1});
  std::size_t only_unfilled = 0, answered_by_ancestor = 0;
  for (const QueryPoint& q : f.points) {
    const Rgb a = with.irradiance(q.position, q.normal);
    const Reference r = reference(with.octree(), knn, q, p.query_cos);
    if (r.kind == Reference::kFilledMatch) {
      ASSERT_EQ(a, r.answer);
      ASSERT_EQ(a, without.irradiance(q.position, q.normal));
    }
    if (r.kind == Reference::kOnlyUnfilledMatch) {
      ++only_unfilled;
      answered_by_ancestor += max_component(a) > 0;
    }
  }
  std::printf("only unfilled matches: %zu, answered by an ancestor level: %zu\n", only_unfilled, answered_by_ancestor);
  EXPECT_GT(only_unfilled, 50u);
  EXPECT_GT(answered_by_ancestor, only_unfilled / 2);
}

}  // namespace
}  // namespace octgi
