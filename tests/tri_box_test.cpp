// triangle_boxes_overlap (stores/common/tri_box.h), the voxelizer's 8-children test, against the
// scalar triangle_box_overlap it stands in for: every lane's answer must be the scalar one, bit
// for bit, or the octree's voxels would change. Triangles of every size near an octree cell's
// eight children, and the hard cases of a voxelizer: triangles in the plane of the children's
// faces (walls on cell boundaries), vertices on box corners, slivers, degenerate triangles.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "stores/common/tri_box.h"
#include "tracer/core/rng.h"

namespace octgi {
namespace {

struct Children {
  tribox::f8 cx, cy, cz;
  vec3 centre[8];
  vec3 half;
};

// The 8 children of the cell of side 2 * side at `corner`, centred as the voxelizer centres them.
Children children_of(const vec3& corner, float side) {
  Children c;
  float fx[8], fy[8], fz[8];
  for (int o = 0; o < 8; ++o) {
    const vec3 centre = corner + (vec3(o & 1, (o >> 1) & 1, o >> 2) + 0.5f) * side;
    c.centre[o] = centre;
    fx[o] = centre.x, fy[o] = centre.y, fz[o] = centre.z;
  }
  std::memcpy(&c.cx, fx, sizeof fx), std::memcpy(&c.cy, fy, sizeof fy), std::memcpy(&c.cz, fz, sizeof fz);
  c.half = vec3(side * (0.5f + 1e-5f));
  return c;
}

void expect_same(const Children& c, const vec3& a, const vec3& b, const vec3& d, std::size_t& hits, std::size_t& misses) {
  const unsigned got = triangle_boxes_overlap(c.cx, c.cy, c.cz, c.half, a, b, d);
  for (int o = 0; o < 8; ++o) {
    const bool want = triangle_box_overlap(c.centre[o], c.half, a, b, d);
    ASSERT_EQ((got >> o) & 1u, want ? 1u : 0u) << "child " << o << " triangle (" << a.x << "," << a.y << "," << a.z
                                                << ") (" << b.x << "," << b.y << "," << b.z << ") (" << d.x << ","
                                                << d.y << "," << d.z << ")";
    hits += want, misses += !want;
  }
}

TEST(TriangleBoxes, EveryChildAnswersAsTheScalarTestOnRandomTriangles) {
  Pcg32 rng(11, 3);
  std::size_t hits = 0, misses = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const float side = trial % 3 == 0 ? 0.01f : 1.0f;
    const vec3 corner(rng.uniform() * 4 - 2, rng.uniform() * 4 - 2, rng.uniform() * 4 - 2);
    const Children c = children_of(corner, side);
    const float size = side * (trial % 4 == 0 ? 0.05f : trial % 4 == 1 ? 1.0f : trial % 4 == 2 ? 4.0f : 40.0f);
    const vec3 mid = corner + vec3(side) + (vec3(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5f) * 3.0f * side;
    auto vertex = [&] { return mid + (vec3(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5f) * size; };
    expect_same(c, vertex(), vertex(), vertex(), hits, misses);
  }
  EXPECT_GT(hits, 10000u);
  EXPECT_GT(misses, 20000u);
}

TEST(TriangleBoxes, TrianglesOnTheChildrensFacesCornersAndDegenerateOnesAnswerAsTheScalarTest) {
  Pcg32 rng(5, 9);
  std::size_t hits = 0, misses = 0;
  const vec3 corner(0.25f, -1.5f, 3.0f);
  const float side = 0.125f;
  const Children c = children_of(corner, side);
  // Grid planes of the children (the cell's faces and its mid planes) and just beside them.
  for (int trial = 0; trial < 6000; ++trial) {
    const int axis = trial % 3, plane = (trial / 3) % 3;
    const float eps = (trial / 9) % 3 == 0 ? 0.0f : ((trial / 9) % 3 == 1 ? 1e-6f : -1e-6f);
    vec3 v[3];
    for (vec3& p : v) {
      p = corner + vec3(rng.uniform(), rng.uniform(), rng.uniform()) * (2.0f * side) * 1.5f - vec3(0.5f * side);
      p[axis] = corner[axis] + static_cast<float>(plane) * side + eps;
    }
    expect_same(c, v[0], v[1], v[2], hits, misses);
  }
  // Vertices on the children's corners; slivers and points (all three vertices equal).
  for (int trial = 0; trial < 3000; ++trial) {
    auto grid_point = [&] {
      return corner + vec3(static_cast<float>(rng.next_u32() % 3), static_cast<float>(rng.next_u32() % 3),
                           static_cast<float>(rng.next_u32() % 3)) * side;
    };
    const vec3 a = grid_point(), b = trial % 3 == 0 ? a : grid_point(), d = trial % 5 == 0 ? a : grid_point();
    expect_same(c, a, b, d, hits, misses);
  }
  EXPECT_GT(hits, 3000u);
  EXPECT_GT(misses, 3000u);
}

// Where rounding decides: a triangle slid out of a child box by bisection until one float step
// of the slide separates overlap from none, then tested at both sides and their neighbours, so
// the face, plane and edge-axis tests each sit on their boundary (a lane computing one of them in
// another order, or with > for >=, answers differently there).
TEST(TriangleBoxes, TrianglesSlidToTheEdgeOfOverlapAnswerAsTheScalarTest) {
  Pcg32 rng(3, 17);
  std::size_t hits = 0, misses = 0, boundaries = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const float side = trial % 2 ? 0.5f : 0.0625f;
    const vec3 corner(rng.uniform() * 8 - 4, rng.uniform() * 8 - 4, rng.uniform() * 8 - 4);
    const Children c = children_of(corner, side);
    const int o = static_cast<int>(rng.next_u32() % 8);
    const float size = side * (trial % 3 == 0 ? 0.3f : trial % 3 == 1 ? 1.5f : 6.0f);
    vec3 v[3];
    for (vec3& p : v) p = c.centre[o] + (vec3(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5f) * size;
    vec3 dir = vec3(rng.uniform(), rng.uniform(), rng.uniform()) - 0.5f;
    if (trial % 4 == 0) dir = vec3(0.0f), dir[trial % 3] = 1.0f;  // along a face normal
    auto moved = [&](float t, int k) { return v[k] + t * dir; };
    auto overlaps = [&](float t) { return triangle_box_overlap(c.centre[o], c.half, moved(t, 0), moved(t, 1), moved(t, 2)); };
    float t_in = 0.0f, t_out = 8.0f * (side + size);
    if (!overlaps(t_in) || overlaps(t_out)) continue;
    for (int step = 0; step < 200; ++step) {
      const float mid = 0.5f * (t_in + t_out);
      if (mid == t_in || mid == t_out) break;
      (overlaps(mid) ? t_in : t_out) = mid;
    }
    ++boundaries;
    for (float t : {t_in, t_out, std::nextafter(t_in, 0.0f), std::nextafter(t_out, 1e30f)})
      expect_same(c, moved(t, 0), moved(t, 1), moved(t, 2), hits, misses);
  }
  EXPECT_GT(boundaries, 2000u);
  EXPECT_GT(hits, 4000u);
  EXPECT_GT(misses, 4000u);
}

}  // namespace
}  // namespace octgi
