// octree_splat's index = "hash" (stores/common/leaf_hash.h) finds the same leaf as the octree's
// descent for every point: on the Cornell box with traced photons, the answers of both indices
// are bit-identical at random points in the cube (inside and outside the surfaces' leaves) and
// at points on the surfaces, single and batched, for 1 and 2 build threads.
#include <gtest/gtest.h>

#include "experiments/lib/ray_sets.h"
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
    photons = trace_photon_list(scene, tracer, pp);
    Pcg32 rng(5, 6);
    const vec3 lo = scene.bounds.lo - 0.05f * scene.bounds.extent(), ext = 1.1f * scene.bounds.extent();
    for (int i = 0; i < 4000; ++i) {  // anywhere in and around the box, any normal
      const vec3 x = lo + vec3(rng.uniform(), rng.uniform(), rng.uniform()) * ext;
      points.push_back(QueryPoint{x, glm::normalize(vec3(rng.uniform() - 0.5f, rng.uniform() - 0.5f, rng.uniform() - 0.5f))});
    }
    for (const auto& a : area_samples(scene, 4000, 9))  // on the surfaces, their normals
      points.push_back(QueryPoint{scene.point(a.prim, a.u, a.v), scene.normals[a.prim]});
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

}  // namespace
}  // namespace octgi
