// KdTree::intersect_packet (kdtree_packets.h): every ray's hit equals intersect()'s bit for bit,
// for coherent primary blocks, packets of mixed origins (the lanes that leave the packet),
// partial packets, limited segments and directions with zero components (split distances of
// 0 * inf), on both kd-tree flavours (kd_wald's per-triangle ray test, kd_mt's per-lane test).
#include <gtest/gtest.h>

#include <cstring>

#include "experiments/lib/ray_sets.h"
#include "tests/test_util.h"
#include "tracer/accel/tracer.h"
#include "tracer/core/rng.h"

namespace octgi {
namespace {

bool same_bits(const Hit& a, const Hit& b) {
  return std::memcmp(&a.t, &b.t, sizeof a.t) == 0 && a.prim == b.prim && std::memcmp(&a.u, &b.u, sizeof a.u) == 0 &&
         std::memcmp(&a.v, &b.v, sizeof a.v) == 0;
}

// Traces rays in packets of `width` (the last one partial) and counts the rays whose packet hit
// differs from the single-ray hit in any bit; also counts the hits, so a test can require some.
template <class T>
std::size_t packet_mismatches(const T& tracer, const std::vector<Ray>& rays, int width, std::size_t* found = nullptr) {
  std::size_t bad = 0, hits = 0;
  Hit out[kRayPacket];
  for (std::size_t b = 0; b < rays.size(); b += width) {
    const int n = static_cast<int>(std::min<std::size_t>(width, rays.size() - b));
    tracer.intersect_packet(rays.data() + b, out, n);
    for (int l = 0; l < n; ++l) {
      const Hit single = tracer.intersect(rays[b + l]);
      bad += !same_bits(out[l], single);
      hits += single.found();
    }
  }
  if (found) *found = hits;
  return bad;
}

class RayPacket : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new Scene(load_scene(test::scene_path("cornell_bunnies")));
    wald_ = new KdWaldTracer(*scene_);
    mt_ = new KdMtTracer(*scene_);
  }
  static void TearDownTestSuite() {
    delete mt_;
    delete wald_;
    delete scene_;
  }
  static Scene* scene_;
  static KdWaldTracer* wald_;
  static KdMtTracer* mt_;
};
Scene* RayPacket::scene_ = nullptr;
KdWaldTracer* RayPacket::wald_ = nullptr;
KdMtTracer* RayPacket::mt_ = nullptr;

TEST_F(RayPacket, PrimaryBlockHitsEqualSingleRayHitsBitForBit) {
  const RayBlocks blocks = primary_ray_blocks(*scene_, 250, 190);  // not multiples of 4: partial blocks
  std::size_t bad_wald = 0, bad_mt = 0, hits = 0, partial = 0;
  Hit out[kRayPacket];
  for (std::size_t b = 0; b + 1 < blocks.start.size(); ++b) {
    const Ray* r = blocks.rays.data() + blocks.start[b];
    const int n = static_cast<int>(blocks.start[b + 1] - blocks.start[b]);
    partial += n < kRayPacket;
    wald_->intersect_packet(r, out, n);
    for (int l = 0; l < n; ++l) {
      const Hit single = wald_->intersect(r[l]);
      bad_wald += !same_bits(out[l], single);
      hits += single.found();
    }
    mt_->intersect_packet(r, out, n);
    for (int l = 0; l < n; ++l) bad_mt += !same_bits(out[l], mt_->intersect(r[l]));
  }
  EXPECT_EQ(bad_wald, 0u);
  EXPECT_EQ(bad_mt, 0u);
  EXPECT_GT(partial, 0u);
  EXPECT_GT(hits, blocks.rays.size() / 2);
}

TEST_F(RayPacket, PacketsOfUnrelatedRaysEqualSingleRays) {
  // Random origins: lanes disagree on the near-far order at most nodes and leave the packet.
  const std::vector<Ray> random = random_rays(*scene_, 20000, 11);
  const std::vector<Ray> gather = gather_rays(*scene_, 20000, 12);
  std::size_t found = 0;
  EXPECT_EQ(packet_mismatches(*wald_, random, kRayPacket, &found), 0u);
  EXPECT_GT(found, 1000u);
  EXPECT_EQ(packet_mismatches(*wald_, gather, kRayPacket), 0u);
  EXPECT_EQ(packet_mismatches(*mt_, gather, kRayPacket), 0u);
  for (int width : {1, 3, 7, 15}) EXPECT_EQ(packet_mismatches(*wald_, gather, width), 0u) << width;
}

TEST_F(RayPacket, LimitedSegmentsAndAxisAlignedDirectionsEqualSingleRays) {
  // One origin inside the box, directions with zero components (inverse direction infinite,
  // split distances 0 * inf = NaN where the origin lies on a split plane) and segments cut short
  // or starting late, so lanes stop at different depths.
  const Aabb& box = scene_->bounds;
  const vec3 eye = box.lo + 0.5f * (box.hi - box.lo);
  Pcg32 rng(3, 4);
  std::vector<Ray> rays;
  for (int i = 0; i < 4096; ++i) {
    vec3 d(rng.uniform() - 0.5f, rng.uniform() - 0.5f, rng.uniform() - 0.5f);
    const int zero = i % 4;  // 0-2: that component exactly 0; 3: none
    if (zero < 3) d[zero] = 0.0f;
    if (i % 16 == 5) d = vec3(0.0f, 0.0f, i % 32 < 16 ? 1.0f : -1.0f);
    const float diag = glm::length(box.hi - box.lo);
    const float tmax = i % 3 == 0 ? kInf : diag * rng.uniform() * 0.3f / std::max(1e-3f, glm::length(d));
    const float tmin = i % 5 == 0 ? 0.1f * tmax * rng.uniform() : 0.0f;
    rays.push_back(Ray{eye, d, std::isinf(tmax) ? 0.0f : tmin, tmax});
  }
  std::size_t found = 0;
  EXPECT_EQ(packet_mismatches(*wald_, rays, kRayPacket, &found), 0u);
  EXPECT_GT(found, 500u);
  EXPECT_LT(found, rays.size());  // some segments end before any surface
  EXPECT_EQ(packet_mismatches(*mt_, rays, kRayPacket), 0u);
}

}  // namespace
}  // namespace octgi
