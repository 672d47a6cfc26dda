// PacketFrustum (packet_frustum.h): a triangle that any ray of a packet hits (by the tracer's
// own Wald test, edge slack included) is always a candidate, for rays aimed exactly at
// vertices and edges from near and far, narrow and wide packets, and rays that touch the
// triangle's enclosing sphere where they hit it; the cull does skip most of a
// primary block's leaf triangles (else it would cost without gaining); and packets wider than
// the frustum's limit or of several origins cull nothing.
#include <gtest/gtest.h>

#include "experiments/lib/ray_sets.h"
#include "tests/packet_test_util.h"
#include "tests/test_util.h"
#include "tracer/accel/kdtree.h"
#include "tracer/core/rng.h"

namespace octgi {
namespace {

using test::lanes_of;
using test::wald_hits;

// Random triangles (slivers, obtuse and acute, sizes 1e-3 to 10, up to 1e4 from the world
// origin) seen from distances 0.5 to
// 1e4 of their size; each packet's rays aim at a vertex, a point on an edge or inside, with a
// spread from none to 3 degrees. Counts the (packet, triangle) pairs where a ray hits a
// triangle the frustum drops; `hits` counts the packets where some ray hits.
std::size_t missed_hits(std::size_t packets, std::uint64_t seed, std::size_t& hits) {
  Pcg32 rng(seed, 1);
  auto uniform = [&](float lo, float hi) { return lo + (hi - lo) * rng.uniform(); };
  std::size_t missed = 0;
  hits = 0;
  for (std::size_t p = 0; p < packets; ++p) {
    const float size = std::pow(10.0f, uniform(-3.0f, 1.0f));
    const float far = p % 7 == 3 ? 1e4f : 100.0f;  // some far from the world origin
    const vec3 centre(uniform(-far, far), uniform(-far, far), uniform(-far, far));
    Triangle tri{centre, centre + size * vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)),
                 centre + size * vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1))};
    if (p % 4 == 0) tri.v2 = tri.v0 + (tri.v1 - tri.v0) * 0.5f + size * 1e-3f * vec3(0, 0, 1);  // a sliver
    const vec3 away = glm::normalize(vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)));
    vec3 eye = centre + away * size * std::pow(10.0f, uniform(-0.3f, 4.0f));
    // Every fifth packet looks straight down the normal at a vertex: its rays touch the
    // triangle's enclosing sphere there (the vertex's radius is perpendicular to the normal),
    // so any shrinking of the sphere or of the margin drops a triangle they hit.
    const bool tangent = p % 5 == 1;
    const vec3 vertex = p % 2 ? tri.v1 : tri.v2;
    if (tangent) eye = vertex + glm::normalize(glm::cross(tri.v1 - tri.v0, tri.v2 - tri.v0)) * size * std::pow(10.0f, uniform(-0.3f, 4.0f));
    const float spread = p % 3 == 0 || tangent ? 0.0f : std::pow(10.0f, uniform(-7.0f, -1.3f));
    Ray rays[kRayLanes];
    bool any = false;
    for (int l = 0; l < kRayLanes; ++l) {
      const vec3 point = test::edge_biased_point(rng, tri, l);  // some exactly on a vertex or an edge
      const vec3 target = tangent ? vertex : point;
      vec3 dir = glm::normalize(target - eye);
      dir = glm::normalize(dir + spread * vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)));
      rays[l] = Ray{eye, dir, 0.0f, kInf};
      any |= wald_hits(tri, rays[l]);
    }
    hits += any;
    float o[3][kRayLanes], d[3][kRayLanes];
    PacketFrustum frustum;
    if (!frustum.build(lanes_of(rays, kRayLanes, o, d), (1u << kRayLanes) - 1)) continue;
    const std::uint32_t prim = 0;
    const std::vector<Triangle> tris{tri};
    const TriangleSpheres spheres = TriangleSpheres::make(tris, &prim, 1);
    const bool candidate = (frustum.candidates(spheres) & 1u) != 0;
    missed += any && !candidate;
  }
  return missed;
}

TEST(PacketFrustum, NeverDropsATriangleARayOfThePacketHits) {
  std::size_t hits = 0;
  EXPECT_EQ(missed_hits(200000, 5, hits), 0u);
  EXPECT_GT(hits, 50000u);  // many packets hit their triangle, at vertices and edges
}

TEST(PacketFrustum, SkipsMostOfAPrimaryBlocksLeafTriangles) {  // measured: 28% kept (16-wide leaves), 41% (8-wide)
  const Scene scene = load_scene(test::scene_path("cornell_bunnies"));
  const RayBlocks blocks = primary_ray_blocks(scene, 256, 256);
  const KdWaldTracer kd(scene);
  std::size_t present = 0, kept = 0;
  for (std::size_t b = 0; b + 1 < blocks.start.size(); b += 7) {
    // The block's first vector packet, as intersect_packet cuts it.
    const int n = std::min(kRayLanes, static_cast<int>(blocks.start[b + 1] - blocks.start[b]));
    float o[3][kRayLanes], d[3][kRayLanes];
    PacketFrustum frustum;
    ASSERT_TRUE(frustum.build(lanes_of(blocks.rays.data() + blocks.start[b], n, o, d), (1u << n) - 1));
    // The triangles the block's first ray meets in its leaves.
    kd.for_each_tested(blocks.rays[blocks.start[b]], [&](const WaldPacket& rec) {
      std::vector<Triangle> tris;
      std::vector<std::uint32_t> ids;
      for (int j = 0; j < kPacketLanes && rec.prim[j] != kNoPrim; ++j) tris.push_back(scene.triangles[rec.prim[j]]), ids.push_back(static_cast<std::uint32_t>(j));
      const TriangleSpheres s = TriangleSpheres::make(tris, ids.data(), static_cast<int>(ids.size()));
      present += static_cast<std::size_t>(__builtin_popcount(PacketFrustum::present(s)));
      kept += static_cast<std::size_t>(__builtin_popcount(frustum.candidates(s)));
    });
  }
  EXPECT_GT(present, 10000u);
  EXPECT_LT(kept, present / 2) << kept << " of " << present;
}

TEST(PacketFrustum, NoFrustumForSeveralOriginsOrWideSpreads) {
  Ray rays[kRayLanes];
  for (int l = 0; l < kRayLanes; ++l) rays[l] = Ray{vec3(0.0f), glm::normalize(vec3(0.01f * l, 0.0f, 1.0f)), 0.0f, kInf};
  float o[3][kRayLanes], d[3][kRayLanes];
  PacketFrustum f;
  const unsigned all = (1u << kRayLanes) - 1;
  EXPECT_TRUE(f.build(lanes_of(rays, kRayLanes, o, d), all));
  rays[1].origin.x = 1e-6f;
  EXPECT_FALSE(f.build(lanes_of(rays, kRayLanes, o, d), all));
  EXPECT_TRUE(f.build(lanes_of(rays, kRayLanes, o, d), all & ~(1u << 1)));  // that lane not in the packet
  rays[1].origin.x = 0.0f;
  rays[kRayLanes - 1].dir = glm::normalize(vec3(1.0f, 0.0f, 0.2f));  // 79 degrees off the others
  EXPECT_FALSE(f.build(lanes_of(rays, kRayLanes, o, d), all));
}

}  // namespace
}  // namespace octgi
