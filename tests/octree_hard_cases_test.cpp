// Hard cases of the octree stores: photons on cell boundaries, queries outside the cube, thin
// walls, creases and corners, huge accumulations, extreme depths, and determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "stores/kd_knn/kd_knn_store.h"
#include "stores/kd_precomputed/kd_precomputed_store.h"
#include "stores/kd_to_octree/kd_to_octree_store.h"
#include "stores/octree_splat/octree_splat_store.h"
#include "tests/store_checks.h"
#include "tracer/core/rng.h"

namespace octgi {
namespace {

Scene plane_scene(float size = 1.0f) {
  Scene s;
  s.materials.push_back(Material{"w", Rgb(0.5f), Rgb(0.0f)});
  test::add_quad(s, vec3(0, 0, 0), vec3(0, 0, size), vec3(size, 0, size), vec3(size, 0, 0), 0);  // normal +y
  s.finalize();
  return s;
}

double brute_force(const PhotonList& photons, const vec3& c, double h) {
  double sum = 0;
  for (const Photon& p : photons) {
    const double d2 = glm::dot(dvec3(p.position) - dvec3(c), dvec3(p.position) - dvec3(c)) / (h * h);
    if (d2 < 1 && glm::dot(p.incident, vec3(0, 1, 0)) > 0) sum += p.power.r * 3.0 / (kPi * h * h) * (1 - d2) * (1 - d2);
  }
  return sum;
}

TEST(OctreeHardCases, PhotonsExactlyOnCellFacesEdgesAndCornersSplatLikeAnyOther) {
  Scene scene = plane_scene();
  OctreeSplatStore s;
  OctreeSplatParams p;
  p.depth = 5;
  s.prepare(scene, p);
  const vec3 o = s.octree().origin();
  const float side = s.octree().voxel_side();
  PhotonList photons;
  for (int i = 4; i < 28; ++i)
    for (int j = 4; j < 28; ++j) {
      // Exactly on cell corners (both coordinates on grid lines), and on faces/edges.
      const float x = o.x + i * side, z = o.z + j * side;
      photons.push_back(Photon{vec3(x, 0.0f, z), vec3(0, 1, 0), vec3(0, 1, 0), Rgb(1.0f), 0});
      photons.push_back(Photon{vec3(x + 0.5f * side, 0.0f, z), vec3(0, 1, 0), vec3(0, 1, 0), Rgb(1.0f), 0});
    }
  s.add_photons(photons);
  s.finish();
  EXPECT_EQ(s.lost_photons(), 0u);
  const auto& pts = s.octree().surface_points();
  std::size_t checked = 0;
  for (std::size_t v = 0; v < s.voxel_count(); ++v) {
    Rgb e = s.voxel_irradiance(v);
    ASSERT_TRUE(all_finite(e));
    double want = brute_force(photons, pts[v], s.filter_radius());
    EXPECT_NEAR(e.r, want, 1e-5 * std::max(want, 1.0));
    ++checked;
  }
  EXPECT_GT(checked, 100u);
}

// The vector forms (AVX-512 compress, AVX2 table) against the plain definition, for every
// length up to 70 (whole vectors and tails), signs mixed at random, with zeros, negative zeros
// and NaNs (never kept).
TEST(OctreeHardCases, CompactAcceptedKeepsTheNonNegativeIndicesInOrder) {
  Pcg32 rng(11, 3);
  std::vector<float> out;
  std::vector<std::uint32_t> hit, expected;
  for (std::size_t m = 0; m <= 70; ++m) {
    for (int trial = 0; trial < 20; ++trial) {
      out.assign(m, 0.0f);
      expected.clear();
      for (std::size_t j = 0; j < m; ++j) {
        const std::uint32_t kind = rng.next_u32() % 6;
        const float magnitude = rng.uniform();
        out[j] = kind == 0 ? 0.0f : kind == 1 ? -0.0f : kind == 2 ? kNaN : kind == 3 ? -1.0f - magnitude : magnitude;
        if (out[j] >= 0.0f) expected.push_back(static_cast<std::uint32_t>(j));
      }
      hit.assign(m + 16, ~0u);
      const std::size_t k = OctreeSplatStore::compact_accepted(out.data(), m, hit.data());
      ASSERT_EQ(k, expected.size()) << "m " << m;
      EXPECT_TRUE(std::equal(expected.begin(), expected.end(), hit.begin())) << "m " << m;
    }
  }
}

TEST(OctreeHardCases, QueryOutsideTheRootCubeIsBlack) {
  Scene scene = plane_scene();
  PhotonList photons(1000, Photon{vec3(0.5f, 0, 0.5f), vec3(0, 1, 0), vec3(0, 1, 0), Rgb(1.0f), 0});
  OctreeSplatStore a;
  a.build(scene, photons, OctreeSplatParams{});
  KdToOctreeStore b;
  b.build(scene, photons, KdToOctreeParams{});
  for (const vec3 q : {vec3(5, 0, 0.5f), vec3(-1e30f, 0, 0), vec3(0.5f, 1e-3f + 2.0f, 0.5f), vec3(NAN, 0, 0)}) {
    EXPECT_EQ(a.irradiance(q, vec3(0, 1, 0)), Rgb(0.0f));
    EXPECT_EQ(b.irradiance(q, vec3(0, 1, 0)), Rgb(0.0f));
  }
  EXPECT_GT(a.irradiance(vec3(0.5f, 0, 0.5f), vec3(0, 1, 0)).r, 0.0f);
}

// Two rooms split by a wall of two opposite faces 0.1 mm apart; a point light in the left room.
struct TwoRooms {
  Scene scene;
  static TwoRooms make() {
    TwoRooms t;
    Scene& s = t.scene;
    s.materials.push_back(Material{"w", Rgb(0.6f), Rgb(0.0f)});
    test::add_inward_box(s, vec3(0, 0, 0), vec3(2, 1, 1), 0);
    const float x = 1.0f, gap = 1e-4f;
    // Left face (normal -x, faces the lit room) and right face (normal +x, the dark room).
    test::add_quad(s, vec3(x - gap, 0, 0), vec3(x - gap, 0, 1), vec3(x - gap, 1, 1), vec3(x - gap, 1, 0), 0);
    test::add_quad(s, vec3(x + gap, 0, 0), vec3(x + gap, 1, 0), vec3(x + gap, 1, 1), vec3(x + gap, 0, 1), 0);
    s.point_lights.push_back(PointLight{vec3(0.5f, 0.5f, 0.5f), Rgb(1.0f)});
    s.camera.eye = vec3(0.5f, 0.5f, 0.1f);
    s.camera.look_at = vec3(0.5f, 0.5f, 1.0f);
    s.finalize();
    return t;
  }
};

TEST(OctreeHardCases, ThinWallKeepsTheDarkRoomDark) {
  TwoRooms rooms = TwoRooms::make();
  KdWaldTracer tracer(rooms.scene);
  PhotonParams pp;
  pp.emitted = 300000;
  pp.progress = false;
  auto photons = trace_photon_list(rooms.scene, tracer, pp);
  double dark_photons = 0;
  for (const Photon& p : photons) dark_photons += p.position.x > 1.0f;
  EXPECT_EQ(dark_photons, 0) << "the tracer itself leaked";
  auto leak = [&](const auto& store) {
    double lit = 0, dark = 0;
    for (int i = 0; i < 400; ++i) {
      Pcg32 rng(4, i);
      const float y = 0.1f + 0.8f * rng.uniform(), z = 0.1f + 0.8f * rng.uniform();
      lit += luminance(store.irradiance(vec3(1.0f - 1e-4f, y, z), vec3(-1, 0, 0)));
      dark += luminance(store.irradiance(vec3(1.0f + 1e-4f, y, z), vec3(1, 0, 0)));
    }
    EXPECT_GT(lit, 0.0);
    return lit > 0 ? dark / lit : 1.0;
  };
  OctreeSplatStore oct;
  OctreeSplatParams op;
  op.depth = 7;
  oct.build(rooms.scene, photons, op);
  KdToOctreeStore k2o;
  KdToOctreeParams kp;
  kp.depth = 7;
  k2o.build(rooms.scene, photons, kp);
  KdKnnStore knn;
  knn.build(rooms.scene, photons, KdKnnParams{});
  KdPrecomputedStore pre;
  pre.build(rooms.scene, photons, KdPrecomputedParams{});
  const double l_oct = leak(oct), l_k2o = leak(k2o), l_knn = leak(knn), l_pre = leak(pre);
  std::printf("thin wall leak (dark / lit): octree_splat %.5f, kd_to_octree %.5f, kd_knn %.5f, kd_precomputed %.5f\n",
              l_oct, l_k2o, l_knn, l_pre);
  EXPECT_LT(l_oct, 0.01);
}

TEST(OctreeHardCases, CreaseAndCornerGetOneVoxelPerFace) {
  Scene s;
  s.materials.push_back(Material{"w", Rgb(0.5f), Rgb(0.0f)});
  // Three faces of the unit cube's corner at the origin, normals +x, +y, +z (inward).
  test::add_quad(s, vec3(0, 0, 0), vec3(0, 1, 0), vec3(0, 1, 1), vec3(0, 0, 1), 0);  // x = 0
  test::add_quad(s, vec3(0, 0, 0), vec3(0, 0, 1), vec3(1, 0, 1), vec3(1, 0, 0), 0);  // y = 0
  test::add_quad(s, vec3(0, 0, 0), vec3(1, 0, 0), vec3(1, 1, 0), vec3(0, 1, 0), 0);  // z = 0
  s.finalize();
  VoxelOctree o;
  o.build(s, VoxelizeParams{6, false, 2});
  auto run_at = [&](vec3 p) {
    std::uint32_t e = o.leaf_entry(p);
    return e ? VoxelOctree::voxel_run(e) : 0u;
  };
  const float v = o.voxel_side();
  EXPECT_EQ(run_at(vec3(0.25f * v)), 3u);                   // corner cell
  EXPECT_EQ(run_at(vec3(0.25f * v, 0.25f * v, 0.5f)), 2u);  // crease x = 0, y = 0
  EXPECT_EQ(run_at(vec3(0.25f * v, 0.5f, 0.5f)), 1u);       // flat face
  std::uint32_t e = o.leaf_entry(vec3(0.25f * v));
  int axes = 0;
  for (std::uint32_t i = VoxelOctree::first_voxel(e); i < VoxelOctree::first_voxel(e) + 3; ++i) {
    const vec3 n = o.normals()[i];
    axes += (n.x > 0.999f) + (n.y > 0.999f) * 2 + (n.z > 0.999f) * 4;
  }
  EXPECT_EQ(axes, 7);  // one voxel each for +x, +y and +z
}

TEST(OctreeHardCases, MillionsOfPhotonsInOneVoxelMatchDoublePrecision) {
  Scene scene = plane_scene();
  OctreeSplatStore s;
  OctreeSplatParams p;
  p.depth = 4;
  s.prepare(scene, p);
  const vec3 target(0.5f, 0.0f, 0.5f);
  PhotonList batch;
  double want = 0;
  const double h = s.filter_radius();
  for (int k = 0; k < 4; ++k) {
    batch.clear();
    for (int i = 0; i < 1000000; ++i) {
      Pcg32 rng(k, i);
      const vec3 pos = target + vec3(rng.uniform() - 0.5f, 0.0f, rng.uniform() - 0.5f) * 0.02f;
      batch.push_back(Photon{pos, vec3(0, 1, 0), vec3(0, 1, 0), Rgb(1e-6f * (1 + i % 7)), 0});
    }
    s.add_photons(batch);
  }
  s.finish();
  std::uint32_t e = s.octree().leaf_entry(target);
  ASSERT_NE(e, 0u);
  const std::uint32_t v = VoxelOctree::first_voxel(e);
  const vec3 c = s.octree().surface_points()[v];
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < 1000000; ++i) {
      Pcg32 rng(k, i);
      const vec3 pos = target + vec3(rng.uniform() - 0.5f, 0.0f, rng.uniform() - 0.5f) * 0.02f;
      const double d2 = glm::dot(dvec3(pos) - dvec3(c), dvec3(pos) - dvec3(c)) / (h * h);
      if (d2 < 1) want += static_cast<double>(1e-6f * (1 + i % 7)) * 3.0 / (kPi * h * h) * (1 - d2) * (1 - d2);
    }
  EXPECT_NEAR(s.voxel_irradiance(v).r, want, 1e-6 * want);  // float storage of a double sum
}

TEST(OctreeHardCases, DepthOneAndTheDeepestDepthWork) {
  Scene scene = load_scene(test::scene_path("cornell"));
  KdWaldTracer tracer(scene);
  PhotonParams pp;
  pp.emitted = 20000;
  pp.progress = false;
  auto photons = trace_photon_list(scene, tracer, pp);
  OctreeSplatStore shallow;
  OctreeSplatParams p;
  p.depth = 1;
  shallow.build(scene, photons, p);
  Rgb e = shallow.irradiance(vec3(278, 0, 279), vec3(0, 1, 0));
  EXPECT_TRUE(all_finite(e));
  EXPECT_GT(e.r, 0.0f);
  // Depth 20 (the layout's limit) on two tiny triangles at opposite corners of a unit cube:
  // few voxels even at 2^20 cells per axis. 21 is refused, and so is a depth whose voxels would
  // not fit in memory (a plane filling the cube at depth 20: 10^12 voxels).
  Scene tiny;
  tiny.materials.push_back(Material{"w", Rgb(0.5f), Rgb(0.0f)});
  tiny.add_triangle({vec3(0, 0, 0), vec3(0, 0, 4e-6f), vec3(4e-6f, 0, 0)}, 0);
  tiny.add_triangle({vec3(1, 1, 1), vec3(1, 1, 1 - 4e-6f), vec3(1 - 4e-6f, 1, 1)}, 0);
  tiny.finalize();
  OctreeSplatStore deep;
  p.depth = VoxelOctree::kMaxDepth;
  PhotonList one(1, Photon{vec3(1e-6f, 0, 1e-6f), vec3(0, 1, 0), vec3(0, 1, 0), Rgb(1.0f), 0});
  BuildStats b = deep.build(tiny, one, p);
  EXPECT_GT(b.memory_bytes, 0u);
  EXPECT_LT(deep.voxel_count(), 100u);
  EXPECT_GT(deep.irradiance(vec3(1e-6f, 0, 1e-6f), vec3(0, 1, 0)).r, 0.0f);
  p.depth = VoxelOctree::kMaxDepth + 1;
  OctreeSplatStore too_deep;
  EXPECT_THROW(too_deep.build(tiny, one, p), std::invalid_argument);
  p.depth = VoxelOctree::kMaxDepth;
  OctreeSplatStore too_big;
  EXPECT_THROW(too_big.build(plane_scene(), one, p), std::length_error);
}

TEST(OctreeHardCases, SplatsAreBitIdenticalForOneAndTwoThreadsAndBothPipelinesAgree) {
  Scene scene = load_scene(test::scene_path("cornell"));
  KdWaldTracer tracer(scene);
  PhotonParams pp;
  pp.emitted = 400000;  // about 1M stored: the stream splats them in two passes (checked below)
  pp.chunk = 4000;
  pp.progress = false;
  auto photons = trace_photon_list(scene, tracer, pp);
  for (const char* occlusion : {"off", "planes"}) {
  SCOPED_TRACE(occlusion);
  OctreeSplatParams p;
  p.depth = 7;
  p.occlusion = occlusion;
  OctreeSplatStore a, b, streamed;
  a.build(scene, photons, p, BuildContext{1});
  b.build(scene, photons, p, BuildContext{2});
  ASSERT_EQ(a.voxel_count(), b.voxel_count());
  for (std::size_t v = 0; v < a.voxel_count(); ++v) ASSERT_EQ(a.voxel_irradiance(v), b.voxel_irradiance(v)) << v;
  // The paper's pipeline: splat chunk by chunk while tracing, no photon list.
  streamed.prepare(scene, p, BuildContext{2});
  PhotonList seen;
  trace_photons(scene, tracer, pp, [&](PhotonList& chunk) {
    streamed.add_photons(chunk);
    seen.insert(seen.end(), chunk.begin(), chunk.end());
  });
  ASSERT_EQ(seen.size(), photons.size());
  EXPECT_EQ(0, std::memcmp(seen.data(), photons.data(), seen.size() * sizeof(Photon)));
  const std::string detail = streamed.finish().detail;
  // The stream splats in more than one pass (so the passes' seams are what is compared).
  const std::size_t at = detail.find("splat_passes=");
  ASSERT_NE(at, std::string::npos) << detail;
  EXPECT_GE(std::stoul(detail.substr(at + 13)), 2u) << detail;
  for (std::size_t v = 0; v < a.voxel_count(); ++v) {
    const Rgb x = a.voxel_irradiance(v), y = streamed.voxel_irradiance(v);
    ASSERT_NEAR(x.r, y.r, 1e-6f * std::max(x.r, 1e-6f));  // only the summation order differs
  }
  }
}


// The batch path keeps many descents in flight and refills slots as queries finish; any batch
// size, empty cells, points outside the cube and NaN must give exactly the single answers, and
// so must a loop of single queries through with_single_lookup.
TEST(OctreeHardCases, BatchAndLoopedQueriesAnswerExactlyLikeSingleQueriesForAnyBatchSize) {
  Scene scene = load_scene(test::scene_path("cornell"));
  KdWaldTracer tracer(scene);
  PhotonParams pp;
  pp.emitted = 20000;
  pp.progress = false;
  auto photons = trace_photon_list(scene, tracer, pp);
  std::vector<QueryPoint> q;
  Pcg32 rng(5, 0);
  auto coord = [&] { return rng.uniform() * 700.0f - 70.0f; };
  for (std::size_t i = 0; i < photons.size(); i += 3) q.push_back({photons[i].position, photons[i].normal});
  for (int i = 0; i < 2000; ++i) {  // mostly empty cells, some outside the cube
    const float x = coord(), y = coord(), z = coord();
    q.push_back({vec3(x, y, z), i % 2 ? vec3(0, 1, 0) : vec3(0, 0, -1)});
  }
  q.push_back({vec3(NAN, 0, 0), vec3(0, 1, 0)});
  q.push_back({vec3(1e30f, 0, 0), vec3(0, 1, 0)});
  for (std::size_t i = 0; i + 1 < q.size(); i += 97) std::swap(q[i], q[q.size() - 1 - i / 97]);  // mix them
  for (int depth : {4, 8})  // top table is the whole tree at 4; three sparse levels below it at 8
  for (const char* index : {"octree", "hash", "packed"}) {
    SCOPED_TRACE(index);
    OctreeSplatParams p;
    p.depth = depth;
    p.index = index;
    OctreeSplatStore s;
    s.build(scene, photons, p);
    std::vector<Rgb> single(q.size());
    std::size_t lit = 0;
    for (std::size_t i = 0; i < q.size(); ++i) lit += (single[i] = s.irradiance(q[i].position, q[i].normal)).r > 0.0f;
    EXPECT_GT(lit, q.size() / 4);
    const std::vector<Rgb> looped = test::single_lookup_answers(s, q);
    for (std::size_t i = 0; i < q.size(); ++i) ASSERT_EQ(looped[i], single[i]) << "depth " << depth << " looped query " << i;
    for (std::size_t batch : {std::size_t{1}, std::size_t{7}, std::size_t{32}, std::size_t{33}, std::size_t{64}, q.size()}) {
      std::vector<Rgb> out(q.size(), Rgb(-1.0f));
      for (std::size_t i = 0; i < q.size(); i += batch) s.irradiance_batch(q.data() + i, out.data() + i, std::min(batch, q.size() - i));
      for (std::size_t i = 0; i < q.size(); ++i) ASSERT_EQ(out[i], single[i]) << "depth " << depth << " batch " << batch << " query " << i;
    }
  }
}

}  // namespace
}  // namespace octgi
