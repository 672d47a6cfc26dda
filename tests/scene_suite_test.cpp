// The scene suite (experiments/scenes/, written by scripts/make_scenes.py) is what its comments
// say: two_rooms' wall is thinner than a depth-9 voxel of its own scene, measured from the loaded
// triangles so a resize cannot quietly defeat the leak test, and its dark side is black in the
// reference; indirect_only's camera sees no directly lit surface; engine_room and bunny_hall load
// at the sizes they promise; the Cornell box keeps its published camera.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "experiments/render/lighting.h"
#include "experiments/render/path_tracer.h"
#include "tests/test_util.h"
#include "tracer/accel/tracer.h"

namespace octgi {
namespace {

float max_extent(const Scene& s) {
  const vec3 e = s.bounds.extent();
  return std::max({e.x, e.y, e.z});
}

TEST(SceneSuite, TwoRoomsWallIsThinnerThanADepthNineVoxel) {
  const Scene s = load_scene(test::scene_path("two_rooms"));
  EmbreeTracer tracer(s);
  // Through the wall between the rooms away from the door: from room A along +x, the wall's near
  // face, then (from just inside it) its far face.
  const Ray in{vec3(1.0f, 1.5f, 1.5f), vec3(1, 0, 0), 0.0f, kInf};
  const Hit near = tracer.intersect(in);
  ASSERT_TRUE(near.found());
  const float x_near = in.origin.x + near.t;
  const Hit far = tracer.intersect(Ray{vec3(x_near + 1e-5f, 1.5f, 1.5f), vec3(1, 0, 0), 0.0f, kInf});
  ASSERT_TRUE(far.found());
  const float thickness = far.t + 1e-5f;
  // The octree's cube is at least the scene's largest extent, so a depth-9 voxel is at least this.
  const float voxel9 = max_extent(s) / 512.0f;
  std::printf("two_rooms: wall at x = %.4f, %.4g thick; depth-9 voxel >= %.4g\n", x_near, thickness, voxel9);
  EXPECT_GT(x_near, 0.25f * s.bounds.hi.x);  // the inner wall, not the far outer one
  EXPECT_LT(x_near, 0.75f * s.bounds.hi.x);
  EXPECT_LT(thickness, 0.25f * voxel9);
}

TEST(SceneSuite, TwoRoomsClosetBehindTheWallIsBlackInTheReference) {
  const Scene s = load_scene(test::scene_path("two_rooms"));
  EmbreeTracer tracer(s);
  // The thin wall at x = 5 (faces at 4.999 and 5.001), the closet behind it: z in [0.5, 2.5].
  for (int i = 0; i < 6; ++i) {
    const vec3 dark(5.0015f, 0.3f + 0.45f * i, 0.7f + 0.3f * i);
    const vec3 lit(4.9985f, dark.y, dark.z);
    EXPECT_EQ(luminance(reference_irradiance(s, tracer, dark, vec3(1, 0, 0), 256, 1, i)), 0.0f) << i;
    EXPECT_GT(luminance(reference_irradiance(s, tracer, lit, vec3(-1, 0, 0), 256, 1, i)), 0.0f) << i;
  }
}

TEST(SceneSuite, IndirectOnlyCameraSeesNoDirectlyLitSurface) {
  const Scene s = load_scene(test::scene_path("indirect_only"));
  EmbreeTracer tracer(s);
  Camera cam = s.camera;
  cam.width = 64;
  cam.height = 48;
  cam.prepare();
  Pcg32 rng(1, 2);
  int seen = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const Ray r = cam.generate(x + 0.5f, y + 0.5f);
      const Hit h = tracer.intersect(r);
      ASSERT_TRUE(h.found());  // a closed room
      EXPECT_FALSE(s.material(h.prim).emissive());
      ++seen;
      EXPECT_EQ(luminance(direct_irradiance(s, tracer, surface_at(s, r, h), rng, 16)), 0.0f) << x << "," << y;
    }
  EXPECT_EQ(seen, 64 * 48);
}

TEST(SceneSuite, EngineRoomAndBunnyHallLoadAtTheirSizes) {
  const Scene engine = load_scene(test::scene_path("engine_room"));
  // The engine's instanced triangles + room (12) + light (2), some dropped as degenerate (counted).
  std::printf("engine_room: %zu triangles, %zu degenerate dropped\n", engine.triangles.size(), engine.dropped_degenerate);
  EXPECT_EQ(engine.triangles.size() + engine.dropped_degenerate, 121496u + 14u);
  EXPECT_LT(engine.dropped_degenerate, engine.triangles.size() / 5);
  EXPECT_GT(engine.materials.size(), 30u);
  const Scene hall = load_scene(test::scene_path("bunny_hall"));
  EXPECT_GE(hall.triangles.size(), 2000000u);
  EXPECT_GT(max_extent(hall), 900.0f * 2.0f);  // about 1000 bunny widths (a bunny is 2 units)
}

TEST(SceneSuite, CornellKeepsItsPublishedCamera) {
  const Scene s = load_scene(test::scene_path("cornell"));
  EXPECT_NEAR(s.camera.fov_deg, 2.0 * std::atan(12.5 / 35.0) * 180.0 / kPi, 1e-3);  // 35 mm lens, 25 mm film
}

}  // namespace
}  // namespace octgi
