// Numerically hard cases for every tracer: shared edges and vertices of a closed mesh, geometry
// lying exactly on kd split planes, grazing rays, degenerate triangles, and extreme scene scales.
#include <gtest/gtest.h>

#include "experiments/lib/ray_sets.h"
#include "tests/test_util.h"
#include "tracer/core/rng.h"
#include "tracer/accel/tracer.h"

namespace octgi {
namespace {

Scene sphere_scene() {
  Scene s;
  s.materials.push_back(Material{"white", Rgb(0.5f), Rgb(0.0f)});
  test::add_icosphere(s, vec3(0.3f, -0.2f, 0.1f), 1.0f, 5, 0);
  s.finalize();
  return s;
}

// Rays from inside aimed exactly at every vertex and edge midpoint of the sphere mesh, plus
// random directions: a watertight tracer lets none escape.
struct Escapes {
  std::size_t vertex = 0, edge = 0, random = 0, total = 0;
};

template <class T>
Escapes escapes(const Scene& s, const T& tracer) {
  std::vector<vec3> origins = {vec3(0.3f, -0.2f, 0.1f), vec3(0.5f, 0.1f, -0.2f), vec3(-0.4f, -0.5f, 0.6f)};
  Escapes e;
  for (const vec3& o : origins) {
    for (const Triangle& t : s.triangles) {
      const vec3 targets[6] = {t.v0, t.v1, t.v2, 0.5f * (t.v0 + t.v1), 0.5f * (t.v1 + t.v2), 0.5f * (t.v2 + t.v0)};
      for (int j = 0; j < 6; ++j) {
        bool miss = !tracer.intersect(Ray{o, targets[j] - o, 0.0f, kInf}).found();
        (j < 3 ? e.vertex : e.edge) += miss;
        ++e.total;
      }
    }
  }
  for (const Ray& r : random_rays(s, 200000, 9)) {
    Ray q = r;
    q.origin = origins[0];
    e.random += !tracer.intersect(q).found();
    ++e.total;
  }
  return e;
}

TEST(TracerNumerics, NoRayEscapesAClosedSphereThroughEdgesOrVertices) {
  Scene s = sphere_scene();
  KdWaldTracer wald(s);
  KdMtTracer mt(s);
  EmbreeTracer robust(s, true), fast(s, false);
  Escapes ew = escapes(s, wald), em = escapes(s, mt), er = escapes(s, robust), ef = escapes(s, fast);
  for (auto [name, e] : {std::pair{"kd_wald", ew}, {"kd_mt", em}, {"embree robust", er}, {"embree default", ef}})
    std::printf("%-15s escapes of %zu rays: through vertices %zu, edges %zu, random %zu\n", name, e.total, e.vertex,
                e.edge, e.random);
  for (const Escapes& e : {ew, em})
    EXPECT_LE(static_cast<double>(e.vertex + e.edge + e.random) / e.total, 1e-6);
  // Embree's robust mode is watertight across edges; rays aimed exactly at a vertex shared by
  // five or six triangles still slip through it (measured, reported above, not asserted).
  EXPECT_EQ(er.edge + er.random, 0u);
}

// The Cornell walls are axis-aligned, so the kd-tree puts split planes exactly on them.
TEST(TracerNumerics, RaysInAndAlongWallPlanesOfTheCornellBoxAgreeWithEmbree) {
  Scene s = load_scene(test::scene_path("cornell"));
  KdWaldTracer wald(s);
  KdMtTracer mt(s);
  EmbreeTracer embree(s, true);
  std::size_t rays = 0, mismatch = 0;
  // Origins on the floor (y = 0) and on the right wall (x = 0), directions inside those planes
  // and at shallow angles to them.
  for (int i = 0; i < 2000; ++i) {
    Pcg32 rng(3, i);
    float a = 2.0f * kPi * rng.uniform();
    float lift = (i % 4) * 1e-3f;
    vec3 o_floor(50.0f + 450.0f * rng.uniform(), 0.0f, 50.0f + 450.0f * rng.uniform());
    vec3 o_wall(0.0f, 50.0f + 450.0f * rng.uniform(), 50.0f + 450.0f * rng.uniform());
    // tmin > 0: Embree's tnear is inclusive and would report the wall the ray starts on at t = 0.
    Ray r1{o_floor, vec3(std::cos(a), lift, std::sin(a)), 1e-3f, kInf};
    Ray r2{o_wall, vec3(lift, std::cos(a), std::sin(a)), 1e-3f, kInf};
    for (const Ray& r : {r1, r2}) {
      Hit he = embree.intersect(r), hw = wald.intersect(r), hm = mt.intersect(r);
      ++rays;
      if (he.found() && lift > 0) {
        // Only a ray leaving the plane has a well-defined answer: compare distances.
        mismatch += !hw.found() || std::abs(hw.t - he.t) > 1e-3f * he.t;
        mismatch += !hm.found() || std::abs(hm.t - he.t) > 1e-3f * he.t;
      }
      // A ray lying in a wall's plane must not report that wall at t ~ 0 (no self-hit).
      if (lift == 0) {
        mismatch += hw.found() && hw.t < 1e-3f;
        mismatch += hm.found() && hm.t < 1e-3f;
      }
    }
  }
  EXPECT_EQ(mismatch, 0u) << "of " << rays << " rays";
}

TEST(TracerNumerics, GrazingRaysHitTheFloorAtTheAnalyticDistance) {
  Scene s = load_scene(test::scene_path("cornell"));
  KdWaldTracer wald(s);
  KdMtTracer mt(s);
  std::size_t bad = 0;
  for (float angle : {1e-2f, 1e-3f, 1e-4f}) {
    for (int i = 0; i < 200; ++i) {
      // Start 1 unit above the floor at angle -> expected floor hit at distance 1 / sin(angle)
      // (only while that point stays inside the floor quad).
      vec3 o(520.0f, 1.0f, 20.0f + i);  // x = 520: clear of both blocks
      float height = angle >= 1e-2f ? 1.0f : 1e-3f * angle / 1e-4f;  // keep the hit on the floor
      o.y = height;
      vec3 d(0.0f, -std::sin(angle), std::cos(angle));
      float expect = height / std::sin(angle);
      if (o.z + expect * d.z > 540.0f) continue;
      Ray r{o, d, 0.0f, kInf};
      Hit hw = wald.intersect(r), hm = mt.intersect(r);
      bad += !hw.found() || std::abs(hw.t - expect) > 1e-3f * expect || s.normals[hw.prim].y < 0.99f;
      bad += !hm.found() || std::abs(hm.t - expect) > 1e-3f * expect;
    }
  }
  EXPECT_EQ(bad, 0u);
}

TEST(TracerNumerics, ZeroAreaAndNeedleTrianglesAreDroppedAndCounted) {
  Scene s;
  s.materials.push_back(Material{"white", Rgb(0.5f), Rgb(0.0f)});
  EXPECT_TRUE(s.add_triangle({vec3(0, 0, 0), vec3(1, 0, 0), vec3(0, 1, 0)}, 0));
  EXPECT_FALSE(s.add_triangle({vec3(0, 0, 0), vec3(1, 1, 1), vec3(2, 2, 2)}, 0));         // collinear
  EXPECT_FALSE(s.add_triangle({vec3(0, 0, 0), vec3(0, 0, 0), vec3(0, 1, 0)}, 0));         // repeated vertex
  EXPECT_FALSE(s.add_triangle({vec3(0, 0, 0), vec3(1000, 0, 0), vec3(500, 1e-7f, 0)}, 0)); // needle
  EXPECT_EQ(s.dropped_degenerate, 3u);
  ASSERT_EQ(s.normals.size(), 1u);
  EXPECT_TRUE(all_finite(s.normals[0]));
  s.finalize();
  KdWaldTracer wald(s);
  Hit h = wald.intersect(Ray{vec3(0.2f, 0.2f, 1.0f), vec3(0, 0, -1), 0.0f, kInf});
  ASSERT_TRUE(h.found());
  EXPECT_FLOAT_EQ(h.t, 1.0f);
}

}  // namespace
}  // namespace octgi
