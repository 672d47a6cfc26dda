// EyeWindows (eye_windows.h): a triangle that a ray of a packet from the eye hits (by the
// tracer's own Wald test, edge slack included) always has a window that overlaps the packet's,
// for triangles far and near, thin, reaching behind the eye plane and seen edge-on; the windows
// drop most of the triangles the spheres keep on a primary block (else they would cost without
// gaining); packets from another origin or too wide are not windowed; and primary packets traced
// with the windows hit exactly what single rays hit.
#include <gtest/gtest.h>

#include <cstring>

#include "experiments/lib/ray_sets.h"
#include "tests/packet_test_util.h"
#include "tests/test_util.h"
#include "tracer/accel/kdtree.h"
#include "tracer/core/rng.h"

namespace octgi {
namespace {

using test::lanes_of;
using test::wald_hits;

// Random triangles (slivers, sizes 1e-3 to 10, up to 1e4 from the world origin, some crossing
// the eye plane) seen from 0.5 to 1e4 of their size along a random view axis; each packet's
// rays aim at a vertex, an edge or inside, with a spread from none to 3 degrees, or all at one
// vertex. Counts the
// (packet, triangle) pairs where a ray hits a triangle whose window misses the packet's;
// `hits` counts the packets where some ray hits, `windowed` those that got a window.
std::size_t missed_hits(std::size_t packets, std::uint64_t seed, std::size_t& hits, std::size_t& windowed) {
  Pcg32 rng(seed, 1);
  auto uniform = [&](float lo, float hi) { return lo + (hi - lo) * rng.uniform(); };
  auto unit = [&] { return glm::normalize(vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1))); };
  std::size_t missed = 0;
  hits = windowed = 0;
  for (std::size_t p = 0; p < packets; ++p) {
    const float size = std::pow(10.0f, uniform(-3.0f, 1.0f));
    const float far = p % 7 == 3 ? 1e4f : 100.0f;
    const vec3 centre(uniform(-far, far), uniform(-far, far), uniform(-far, far));
    Triangle tri{centre, centre + size * unit(), centre + size * unit()};
    if (p % 4 == 0) tri.v2 = tri.v0 + (tri.v1 - tri.v0) * 0.5f + size * 1e-3f * vec3(0, 0, 1);  // a sliver
    const vec3 away = unit();
    const vec3 eye = centre + away * size * std::pow(10.0f, uniform(-0.3f, 4.0f));
    // The view axis: toward the triangle, or (every third packet) off it by up to 50 degrees, so
    // some triangles reach toward or behind the eye plane.
    vec3 forward = -away;
    if (p % 3 == 2) forward = glm::normalize(forward + 1.2f * uniform(0.0f, 1.0f) * unit());
    const vec3 right = glm::normalize(glm::cross(forward, std::abs(forward.y) < 0.9f ? vec3(0, 1, 0) : vec3(1, 0, 0)));
    const vec3 down = glm::cross(forward, right);
    // Every fifth packet aims all its rays at one vertex (an extreme of the triangle's window in
    // x or y, most often): the packet's window is a point there, so any shrinking of either
    // margin drops a triangle its rays hit.
    const bool at_vertex = p % 5 == 1;
    const float spread = p % 3 == 0 || at_vertex ? 0.0f : std::pow(10.0f, uniform(-7.0f, -1.3f));
    Ray rays[kRayLanes];
    bool any = false;
    for (int l = 0; l < kRayLanes; ++l) {
      const vec3 point = test::edge_biased_point(rng, tri, l);
      const vec3 target = at_vertex ? tri.v1 : point;
      const vec3 dir = glm::normalize(glm::normalize(target - eye) + spread * unit());
      rays[l] = Ray{eye, dir, 0.0f, kInf};
      any |= wald_hits(tri, rays[l]);
    }
    hits += any;
    const std::vector<Triangle> tris{tri};
    const EyeWindows eye_windows(tris, 1, [](std::size_t, int j) { return j == 0 ? 0u : kNoPrim; }, eye, forward, right, down, 1);
    float o[3][kRayLanes], d[3][kRayLanes];
    PacketWindow window;
    if (!eye_windows.packet_window(lanes_of(rays, kRayLanes, o, d), (1u << kRayLanes) - 1, window)) continue;
    ++windowed;
    missed += any && (window.candidates(eye_windows[0]) & 1u) == 0;
  }
  return missed;
}

TEST(EyeWindows, NeverDropATriangleARayOfThePacketHits) {
  std::size_t hits = 0, windowed = 0;
  EXPECT_EQ(missed_hits(200000, 9, hits, windowed), 0u);
  EXPECT_GT(hits, 50000u);       // many packets hit their triangle, at vertices and edges
  EXPECT_GT(windowed, 150000u);  // and most of them were judged by the windows
}

TEST(EyeWindows, UnusedLanesAreNeverCandidatesAndTrianglesBehindTheEyeAlways) {
  const std::vector<Triangle> tris{Triangle{vec3(-1, -1, 5), vec3(1, -1, 5), vec3(0, 1, 5)},
                                   Triangle{vec3(-1, -1, -1), vec3(1, -1, 1), vec3(0, 1, 1)}};  // crosses z = 0
  const EyeWindows eye(tris, 1, [](std::size_t, int j) { return j < 2 ? static_cast<std::uint32_t>(j) : kNoPrim; }, vec3(0.0f),
                       vec3(0, 0, 1), vec3(1, 0, 0), vec3(0, 1, 0), 1);
  Ray rays[kRayLanes];
  for (int l = 0; l < kRayLanes; ++l) rays[l] = Ray{vec3(0.0f), glm::normalize(vec3(2.0f + 0.01f * l, 0.0f, 5.0f)), 0.0f, kInf};
  float o[3][kRayLanes], d[3][kRayLanes];
  PacketWindow w;
  ASSERT_TRUE(eye.packet_window(lanes_of(rays, kRayLanes, o, d), (1u << kRayLanes) - 1, w));
  EXPECT_EQ(w.candidates(eye[0]), 2u);  // the first triangle lies left of these rays; the second may reach them
}

TEST(EyeWindows, NoWindowForAnotherOriginOrWideSpreads) {
  const std::vector<Triangle> tris{Triangle{vec3(-1, -1, 5), vec3(1, -1, 5), vec3(0, 1, 5)}};
  const EyeWindows eye(tris, 1, [](std::size_t, int j) { return j == 0 ? 0u : kNoPrim; }, vec3(0.0f), vec3(0, 0, 1),
                       vec3(1, 0, 0), vec3(0, 1, 0), 1);
  Ray rays[kRayLanes];
  for (int l = 0; l < kRayLanes; ++l) rays[l] = Ray{vec3(0.0f), glm::normalize(vec3(0.01f * l, 0.0f, 1.0f)), 0.0f, kInf};
  float o[3][kRayLanes], d[3][kRayLanes];
  PacketWindow w;
  const unsigned all = (1u << kRayLanes) - 1;
  EXPECT_TRUE(eye.packet_window(lanes_of(rays, kRayLanes, o, d), all, w));
  rays[1].origin.x = 1e-6f;
  EXPECT_FALSE(eye.packet_window(lanes_of(rays, kRayLanes, o, d), all, w));
  EXPECT_TRUE(eye.packet_window(lanes_of(rays, kRayLanes, o, d), all & ~(1u << 1), w));  // that lane not in the packet
  rays[1].origin.x = 0.0f;
  rays[kRayLanes - 1].dir = glm::normalize(vec3(1.0f, 0.0f, 0.3f));  // 73 degrees off the view axis
  EXPECT_FALSE(eye.packet_window(lanes_of(rays, kRayLanes, o, d), all, w));
}

bool same_bits(const Hit& a, const Hit& b) {
  return std::memcmp(&a.t, &b.t, sizeof a.t) == 0 && a.prim == b.prim && std::memcmp(&a.u, &b.u, sizeof a.u) == 0 &&
         std::memcmp(&a.v, &b.v, sizeof a.v) == 0;
}

TEST(EyeWindows, PrimaryPacketsWithWindowsHitWhatSingleRaysHitAndTestFewerTriangles) {
  const Scene scene = load_scene(test::scene_path("cornell_bunnies"));
  const KdWaldTracer kd(scene);
  Camera cam = scene.camera;
  cam.width = 250, cam.height = 190;  // not multiples of 4: partial blocks
  cam.prepare();
  const EyeWindows eye = kd.eye_windows(scene.triangles, cam, 2);
  const RayBlocks blocks = primary_ray_blocks(scene, cam.width, cam.height);
  std::size_t bad = 0, hits = 0;
  Hit out[kRayPacket];
  for (std::size_t b = 0; b + 1 < blocks.start.size(); ++b) {
    const Ray* r = blocks.rays.data() + blocks.start[b];
    const int n = static_cast<int>(blocks.start[b + 1] - blocks.start[b]);
    kd.intersect_packet(r, out, n, &eye);
    for (int l = 0; l < n; ++l) {
      const Hit single = kd.intersect(r[l]);
      bad += !same_bits(out[l], single);
      hits += single.found();
    }
  }
  EXPECT_EQ(bad, 0u);
  EXPECT_GT(hits, blocks.rays.size() / 2);
  // The triangles a block's first ray meets in its leaves: the windows keep fewer than the
  // spheres (measured on Figure 1's blocks: 15.4 of 25.4 with both; windows alone, fewer tests).
  std::size_t by_sphere = 0, by_window = 0;
  for (std::size_t b = 0; b + 1 < blocks.start.size(); b += 5) {
    const int n = std::min(kRayLanes, static_cast<int>(blocks.start[b + 1] - blocks.start[b]));
    float o[3][kRayLanes], d[3][kRayLanes];
    const RayLanes lanes = lanes_of(blocks.rays.data() + blocks.start[b], n, o, d);
    PacketFrustum frustum;
    PacketWindow window;
    ASSERT_TRUE(frustum.build(lanes, (1u << n) - 1));
    ASSERT_TRUE(eye.packet_window(lanes, (1u << n) - 1, window));
    kd.for_each_tested(blocks.rays[blocks.start[b]], [&](const WaldPacket& rec) {
      const std::size_t i = static_cast<std::size_t>(&rec - kd.records().data());
      std::vector<std::uint32_t> lanes_used;
      for (int j = 0; j < kPacketLanes && rec.prim[j] != kNoPrim; ++j) lanes_used.push_back(rec.prim[j]);
      const TriangleSpheres s = TriangleSpheres::make(scene.triangles, lanes_used.data(), static_cast<int>(lanes_used.size()));
      by_sphere += static_cast<std::size_t>(__builtin_popcount(frustum.candidates(s)));
      by_window += static_cast<std::size_t>(__builtin_popcount(window.candidates(eye[i])));
    });
  }
  EXPECT_GT(by_sphere, 1000u);
  EXPECT_LT(by_window, by_sphere * 3 / 4) << by_window << " of " << by_sphere;
}

}  // namespace
}  // namespace octgi
