// kd_wald and kd_mt against Embree on the same rays: hit/miss agreement and hit distance.
#include <gtest/gtest.h>

#include "experiments/lib/ray_sets.h"
#include "tests/test_util.h"
#include "tracer/core/parallel.h"
#include "tracer/core/rng.h"
#include "tracer/accel/tracer.h"

namespace octgi {
namespace {

struct Agreement {
  std::size_t rays = 0, hitmiss_mismatch = 0, t_mismatch = 0, prim_differs_at_tie = 0;
};

template <class A, class B>
Agreement compare(const A& a, const B& b, const std::vector<Ray>& rays) {
  Agreement g;
  g.rays = rays.size();
  std::vector<Agreement> parts(2);
  std::mutex m;
  parallel_for(rays.size(), 2, 8192, [&](std::size_t lo, std::size_t hi, int) {
    Agreement local;
    for (std::size_t i = lo; i < hi; ++i) {
      Hit ha = a.intersect(rays[i]), hb = b.intersect(rays[i]);
      if (ha.found() != hb.found()) {
        ++local.hitmiss_mismatch;
      } else if (ha.found()) {
        // 1e-4 relative, floored at the float resolution of the hit coordinates (a few ulps):
        // at t = 0.01 in a 500-unit scene no float tracer can do better than about 3e-3.
        const Ray& r = rays[i];
        vec3 p = r.origin + hb.t * r.dir;
        float coord = std::max(max_component(glm::abs(p)), max_component(glm::abs(r.origin)));
        float floor_t = 8.0f * coord * std::numeric_limits<float>::epsilon() / glm::length(r.dir);
        if (std::abs(ha.t - hb.t) > std::max(1e-4f * hb.t, floor_t)) ++local.t_mismatch;
        else if (ha.prim != hb.prim) ++local.prim_differs_at_tie;
      }
    }
    std::lock_guard<std::mutex> lock(m);
    g.hitmiss_mismatch += local.hitmiss_mismatch;
    g.t_mismatch += local.t_mismatch;
    g.prim_differs_at_tie += local.prim_differs_at_tie;
  });
  return g;
}

class TracerAgreement : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new Scene(load_scene(test::scene_path("cornell_bunnies")));
    embree_ = new EmbreeTracer(*scene_);
    wald_ = new KdWaldTracer(*scene_);
    mt_ = new KdMtTracer(*scene_);
  }
  static void TearDownTestSuite() {
    delete mt_;
    delete wald_;
    delete embree_;
    delete scene_;
  }
  static Scene* scene_;
  static EmbreeTracer* embree_;
  static KdWaldTracer* wald_;
  static KdMtTracer* mt_;
};
Scene* TracerAgreement::scene_ = nullptr;
EmbreeTracer* TracerAgreement::embree_ = nullptr;
KdWaldTracer* TracerAgreement::wald_ = nullptr;
KdMtTracer* TracerAgreement::mt_ = nullptr;

TEST_F(TracerAgreement, KdTreesMatchEmbreeOnAMillionRandomRays) {
  auto rays = random_rays(*scene_, 1000000, 11);
  for (int which = 0; which < 2; ++which) {
    Agreement g = which == 0 ? compare(*wald_, *embree_, rays) : compare(*mt_, *embree_, rays);
    const char* name = which == 0 ? "kd_wald" : "kd_mt";
    std::printf("%s vs embree: %zu rays, hit/miss mismatches %zu, t mismatches %zu, ties with other prim %zu\n",
                name, g.rays, g.hitmiss_mismatch, g.t_mismatch, g.prim_differs_at_tie);
    EXPECT_LE(g.hitmiss_mismatch, g.rays / 100000) << name;  // >= 99.999% agreement
    EXPECT_LE(g.t_mismatch, g.rays / 100000) << name;
  }
}

TEST_F(TracerAgreement, KdTreesMatchEmbreeOnGatherRays) {
  auto rays = gather_rays(*scene_, 300000, 3);
  Agreement g = compare(*wald_, *embree_, rays);
  EXPECT_LE(g.hitmiss_mismatch, g.rays / 100000);
  EXPECT_LE(g.t_mismatch, g.rays / 100000);
}

TEST_F(TracerAgreement, RayLeavingASurfaceNeverHitsItsOwnTriangle) {
  auto pts = area_samples(*scene_, 200000, 5);
  auto rays = gather_rays(*scene_, 200000, 5);  // same points: gather_rays samples area_samples(seed)
  std::size_t self = 0, wrong_side = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    Hit h = wald_->intersect(rays[i]);
    self += h.found() && h.prim == pts[i].prim;
    Hit e = embree_->intersect(rays[i]);
    wrong_side += e.found() && e.prim == pts[i].prim;
  }
  EXPECT_EQ(self, 0u);
  EXPECT_EQ(wrong_side, 0u);
}

TEST_F(TracerAgreement, OccludedAgreesWithIntersect) {
  auto rays = random_rays(*scene_, 100000, 17);
  std::size_t mismatch = 0;
  for (Ray r : rays) {
    r.tmax = 100.0f;
    bool hit = wald_->intersect(r).found();
    mismatch += hit != wald_->occluded(r);
    mismatch += mt_->intersect(r).found() != mt_->occluded(r);
  }
  EXPECT_EQ(mismatch, 0u);
}

// The packet leaves (16 or 8 triangles per test) against the scalar tests over a scalar tree,
// hit by hit: same hit or miss, same distance to float rounding, barycentrics within 1e-4.
TEST_F(TracerAgreement, PacketLeavesGiveTheScalarTestsHits) {
  KdWaldScalarTracer wald_scalar(*scene_);
  KdMtScalarTracer mt_scalar(*scene_);
  auto rays = random_rays(*scene_, 200000, 23);
  for (int which = 0; which < 2; ++which) {
    Agreement g = which == 0 ? compare(*wald_, wald_scalar, rays) : compare(*mt_, mt_scalar, rays);
    EXPECT_EQ(g.hitmiss_mismatch, 0u) << which;
    EXPECT_EQ(g.t_mismatch, 0u) << which;
  }
  std::size_t bary_off = 0;
  for (const Ray& r : rays) {
    Hit a = wald_->intersect(r), b = wald_scalar.intersect(r);
    if (a.found() && a.prim == b.prim) bary_off += std::abs(a.u - b.u) > 1e-4f || std::abs(a.v - b.v) > 1e-4f;
  }
  EXPECT_EQ(bary_off, 0u);
}

// The packet hit path reads accepted lanes as a bit mask (one instruction on AVX-512 and AVX):
// bit i must be lane i, for every pattern, including all lanes and none.
TEST(TrianglePackets, LaneMaskHasBitIForTrueLaneI) {
  Pcg32 rng(5, 0);
  for (int trial = 0; trial < 1000; ++trial) {
    const unsigned pattern = trial == 0 ? 0u : trial == 1 ? (1u << kPacketLanes) - 1 : rng.next_u32() & ((1u << kPacketLanes) - 1);
    vint m{};
    for (int i = 0; i < kPacketLanes; ++i) m[i] = (pattern >> i & 1u) ? -1 : 0;
    ASSERT_EQ(packet::lane_mask(m), pattern) << trial;
  }
}

}  // namespace
}  // namespace octgi
