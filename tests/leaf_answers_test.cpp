// LeafAnswers (stores/common/leaf_answers.h) on its own, against a brute-force walk of the
// octree's voxel lists: for every leaf cell and for each voxel's normal (and its opposite), find
// answers with the first voxel of the cell, in leaf order, whose stored normal passes the test
// (with keep_unlit = false, the first lit one), with its irradiance exactly (integers below 2048
// are exact in half precision), and fails where no voxel passes and outside the cube.
// The scene is a fan of planes through the cube's centre (three vertical, one horizontal, two-
// sided), so central cells hold the most voxels a cell may (8) and every probe path runs: at
// depth 1-2 the table has more lines than cells (homes spread out, tags empty) and a cell's eight
// voxels spill out of its home line; at depth 4-6 tags carry the cell's low product bits.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <vector>
#include <limits>

#include "stores/common/leaf_answers.h"
#include "tests/test_util.h"

namespace octgi {
namespace {

Scene fan_of_planes() {
  Scene s;
  s.materials.push_back(Material{"w", Rgb(0.5f), Rgb(0.0f)});
  const float r = 1.0f;
  for (int k = 0; k < 3; ++k) {  // vertical planes through the z axis, 60 degrees apart
    const float a = 1.0472f * static_cast<float>(k);
    const vec3 u(std::cos(a) * r, std::sin(a) * r, 0.0f), w(0.0f, 0.0f, r);
    test::add_quad(s, -u - w, u - w, u + w, -u + w, 0);
  }
  test::add_quad(s, vec3(-r, -r, 0.1f), vec3(r, -r, 0.1f), vec3(r, r, 0.1f), vec3(-r, r, 0.1f), 0);
  s.finalize();
  return s;
}

// Voxel i's irradiance in the test: an integer, zero for every third voxel (unlit).
Rgb test_irradiance(std::size_t i) {
  const float v = i % 3 == 0 ? 0.0f : static_cast<float>(i % 2000 + 1);
  return Rgb(v, 0.5f * v, 0.25f * v);
}

// The answer find must give, from the octree's own voxel list and the same quantization.
bool brute_force(const VoxelOctree& o, const std::uint32_t c[3], const vec3& n, float min_cos,
                 bool skip_unlit, Rgb& out) {
  const std::uint32_t e = o.leaf_entry_at(c);
  if (e == 0) return false;
  for (std::uint32_t v = VoxelOctree::first_voxel(e), end = v + VoxelOctree::voxel_run(e); v < end; ++v) {
    if (!(glm::dot(LeafAnswers::stored_normal(o.normals()[v]), n) > min_cos)) continue;
    const Rgb e_v = test_irradiance(v);
    if (skip_unlit && e_v.r == 0.0f) continue;
    out = e_v;
    return true;
  }
  return false;
}

TEST(LeafAnswers, FindAnswersAsTheLeafListWalkAtEveryDepthAndProbePath) {
  const Scene scene = fan_of_planes();
  for (int depth : {1, 2, 4, 6}) {
    VoxelOctree o;
    o.build(scene, VoxelizeParams{depth, true, 2});
    LeafAnswers answers, lit_answers;
    answers.build(o, [&](std::size_t i) { return std::pair<vec3, Rgb>(o.normals()[i], test_irradiance(i)); });
    lit_answers.build(o, [&](std::size_t i) { return std::pair<vec3, Rgb>(o.normals()[i], test_irradiance(i)); }, false);
    const float min_cos = 0.7f;  // the fan's dot products are 0, +-0.5 and +-1: none near it
    std::size_t queries = 0, found = 0, full_cells = 0;
    const std::uint32_t top = (1u << depth) - 1, lo[3] = {0, 0, 0}, hi[3] = {top, top, top};
    o.for_each_leaf_in_range(lo, hi, [&](std::uint32_t first, std::uint32_t count, const std::uint32_t* c) {
      full_cells += count == VoxelOctree::kMaxVoxelsPerCell;
      const vec3 centre = o.origin() + (vec3(c[0], c[1], c[2]) + 0.5f) * o.voxel_side();
      const LeafAnswers::Address a = answers.address_at(centre), lit_a = lit_answers.address_at(centre);
      for (std::uint32_t k = 0; k < count; ++k)
        for (float sign : {1.0f, -1.0f}) {
          const vec3 n = sign * o.normals()[first + k];
          for (bool skip : {false, true}) {
            Rgb want(-1.0f), got(-1.0f);
            const bool expect = brute_force(o, c, n, min_cos, skip, want);
            const bool has = skip ? lit_answers.find(lit_a, n, min_cos, got)
                                  : answers.find(a, n, min_cos, got);
            ASSERT_EQ(has, expect) << "depth " << depth << " cell " << c[0] << "," << c[1] << "," << c[2];
            if (expect) {
              ASSERT_EQ(got, want) << "depth " << depth << " cell " << c[0] << "," << c[1] << "," << c[2];
            }
            ++queries;
            found += has;
          }
        }
    });
    EXPECT_GT(full_cells, 0u) << depth;  // cells with eight voxels: the spill path ran
    EXPECT_GT(found, queries / 4) << depth;
    EXPECT_LT(found, queries) << depth;  // opposite normals and unlit voxels fail
    EXPECT_LE(answers.memory_bytes(), 64 * o.voxel_count() + 256) << depth;
    Rgb out;
    const float any = -2.0f;  // every normal passes
    for (const vec3 outside : {o.origin() - vec3(0.5f * o.voxel_side()), o.origin() + vec3(o.cube_side() * 1.01f),
                               vec3(std::numeric_limits<float>::quiet_NaN()), vec3(std::numeric_limits<float>::infinity())})
      EXPECT_FALSE(answers.find(answers.address_at(outside), vec3(0, 0, 1), any, out)) << depth;
  }
}

TEST(LeafAnswers, EmptyCellsFindNothing) {
  const Scene scene = fan_of_planes();
  VoxelOctree o;
  o.build(scene, VoxelizeParams{6, true, 2});
  LeafAnswers answers;
  answers.build(o, [&](std::size_t i) { return std::pair<vec3, Rgb>(o.normals()[i], Rgb(1.0f)); });
  const float min_cos = -2.0f;  // every normal passes
  std::size_t empty = 0;
  const std::uint32_t side = 1u << 6;
  for (std::uint32_t z = 0; z < side; ++z)
    for (std::uint32_t y = 0; y < side; ++y)
      for (std::uint32_t x = 0; x < side; ++x) {
        const std::uint32_t c[3] = {x, y, z};
        Rgb out;
        const bool has = answers.find(answers.address_of(c), vec3(0, 0, 1), min_cos, out);
        ASSERT_EQ(has, o.leaf_entry_at(c) != 0) << x << "," << y << "," << z;
        empty += !has;
      }
  EXPECT_GT(empty, side * side * side / 2);  // most of the cube is empty: the early exit ran
}

TEST(LeafAnswers, VectorHalvesEqualTheScalarConversionValueForValue) {
  // Edge values (zeros, NaN, infinities, the half range's ends, the subnormal and rounding ties)
  // and 2^20 random bit patterns, as irradiance and as signed normal components.
  std::vector<float> values = {0.0f, -0.0f, std::numeric_limits<float>::quiet_NaN(), -std::numeric_limits<float>::quiet_NaN(),
                               std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(), 65504.0f,
                               65519.0f, 65520.0f, 1e30f, std::ldexp(1.0f, -24), std::ldexp(1.0f, -25), std::ldexp(1.5f, -25),
                               std::ldexp(1.0f, -26), std::ldexp(1.0f, -14), std::ldexp(1.0f, -15), 1.0f + std::ldexp(1.0f, -11),
                               1.0f + std::ldexp(3.0f, -11), -1.0f, 0.7071f, std::numeric_limits<float>::denorm_min()};
  Pcg32 rng(5, 1);
  for (int i = 0; i < (1 << 20); ++i) values.push_back(std::bit_cast<float>(rng.next_u32()));
  for (std::size_t i = 0; i + 4 <= values.size(); i += 4) {
    for (int shift = 0; shift < 4 && i + shift + 4 <= values.size(); shift += 3) {  // every value in a lane 0 and 3
      const float* in = values.data() + i + shift;
      std::uint16_t e[4], n[4];
      LeafAnswers::to_halves(in, e, false);
      LeafAnswers::to_halves(in, n, true);
      for (int k = 0; k < 4; ++k) {
        ASSERT_EQ(e[k], LeafAnswers::float_to_half(in[k])) << in[k];
        ASSERT_EQ(n[k], LeafAnswers::signed_half(in[k])) << in[k];
      }
    }
  }
}

}  // namespace
}  // namespace octgi
