// The reference path tracer converges to the analytic scenes, and its Cornell image carries the
// same energy as a final gather over a dense photon map. Also: the gatherer is deterministic.
#include <gtest/gtest.h>

#include <cstring>

#include "stores/kd_knn/kd_knn_store.h"
#include "stores/octree_splat/octree_splat_store.h"
#include "tests/store_checks.h"
#include "experiments/render/gather.h"
#include "experiments/lib/metrics.h"
#include "experiments/render/path_tracer.h"

namespace octgi {
namespace {

// The scene's photon list from `emitted` paths (seed 1), without a progress line.
PhotonList quiet_photons(const Scene& scene, const KdWaldTracer& tracer, std::size_t emitted) {
  PhotonParams php;
  php.emitted = emitted;
  php.progress = false;
  return trace_photon_list(scene, tracer, php);
}

double mean_luminance(const Image& img) {
  double s = 0;
  for (const Rgb& p : img.pixels) s += luminance(p);
  return s / static_cast<double>(img.pixels.size());
}

TEST(PathTracer, IrradianceOverPlaneUnderPointLightIsExact) {
  test::PointLightPlane p = test::point_light_plane();
  KdWaldTracer tracer(p.scene);
  for (int i = 0; i < 20; ++i) {
    vec3 x(0.1f * i, 0.0f, -0.05f * i);
    Rgb e = reference_irradiance(p.scene, tracer, x, vec3(0, 1, 0), 4, 1, i);
    EXPECT_NEAR(e.r, p.exact(x), 1e-3 * p.exact(x));
  }
}

TEST(PathTracer, FurnaceIrradianceIsPiLeOverOneMinusRho) {
  test::Furnace f = test::furnace();
  KdWaldTracer tracer(f.scene);
  double sum = 0;
  auto pts = test::furnace_points(64, 3);
  for (std::size_t i = 0; i < pts.size(); ++i)
    sum += luminance(reference_irradiance(f.scene, tracer, pts[i].position, pts[i].normal, 256, 2, i));
  // 64 points x 256 MIS samples: standard error well under 0.5%; tolerance 1%.
  std::printf("furnace reference irradiance %.4f, exact %.4f\n", sum / pts.size(), f.exact());
  EXPECT_NEAR(sum / pts.size(), f.exact(), 0.01 * f.exact());
}

TEST(PathTracer, FurnaceImageIsLeOverOneMinusRhoEverywhere) {
  test::Furnace f = test::furnace(1.0f, 0.5f);
  KdWaldTracer tracer(f.scene);
  PathParams pp;
  pp.width = pp.height = 32;
  pp.spp = 64;
  pp.progress = false;
  Image img = render_path_traced(f.scene, tracer, pp);
  const double expect = f.le / (1.0 - f.rho);  // Le + rho/pi * pi Le / (1 - rho)
  EXPECT_NEAR(mean_luminance(img), expect, 0.005 * expect);  // MIS: no corner fireflies
}

TEST(PathTracer, CornellEnergyMatchesFinalGatherOverDensePhotonMap) {
  Scene scene = load_scene(test::scene_path("cornell"));
  KdWaldTracer tracer(scene);
  PathParams pp;
  pp.width = pp.height = 64;
  pp.spp = 256;
  pp.progress = false;
  Image ref = render_path_traced(scene, tracer, pp);
  auto photons = quiet_photons(scene, tracer, 400000);
  KdKnnStore store;
  KdKnnParams kp;
  kp.k = 100;
  store.build(scene, photons, kp);
  GatherParams gp;
  gp.width = gp.height = 64;
  gp.spp = 4;
  gp.gather_rays = 64;
  gp.progress = false;
  Image fg = render_gather(scene, tracer, store, gp);
  auto mask = emitter_mask(scene, tracer, 64, 64);
  double a = 0, b = 0;
  for (std::size_t i = 0; i < ref.pixels.size(); ++i)
    if (!mask[i]) a += luminance(ref.pixels[i]), b += luminance(fg.pixels[i]);
  ImageError err = image_error(fg, ref, mask);
  std::printf("cornell 64x64: path traced mean %.4f, final gather mean %.4f (%.2f%%), relMSE %.4f, SMAPE %.4f\n",
              a / ref.pixels.size(), b / ref.pixels.size(), 100 * (b / a - 1), err.relmse, err.smape);
  EXPECT_NEAR(b / a, 1.0, 0.04);  // "within a few percent": 4%
}

TEST(Gatherer, ImagesAreBitIdenticalForOneAndTwoThreads) {
  Scene scene = load_scene(test::scene_path("cornell"));
  KdWaldTracer tracer(scene);
  auto photons = quiet_photons(scene, tracer, 50000);
  KdKnnStore store;
  store.build(scene, photons, KdKnnParams{});
  for (RenderMode mode : {RenderMode::direct_visualization, RenderMode::final_gather}) {
    GatherParams gp;
    gp.mode = mode;
    gp.width = gp.height = 40;
    gp.gather_rays = 16;
    gp.progress = false;
    gp.threads = 1;
    GatherStats s1, s2;
    Image one = render_gather(scene, tracer, store, gp, &s1);
    gp.threads = 2;
    Image two = render_gather(scene, tracer, store, gp, &s2);
    EXPECT_EQ(0, std::memcmp(one.pixels.data(), two.pixels.data(), one.pixels.size() * sizeof(Rgb)));
    EXPECT_EQ(s1.queries, s2.queries);
    EXPECT_GT(s1.queries, 0u);
    EXPECT_GT(mean_luminance(one), 0.0);
  }
}

// The tracer without its packet path: the gatherer then traces one ray at a time.
struct OneRayAtATime {
  const KdWaldTracer& tracer;
  Hit intersect(const Ray& r) const { return tracer.intersect(r); }
  bool occluded(const Ray& r) const { return tracer.occluded(r); }
  double build_seconds() const { return 0; }
  std::size_t memory_bytes() const { return 0; }
};
static_assert(Tracer<OneRayAtATime> && !PacketTracer<OneRayAtATime> && PacketTracer<KdWaldTracer>);

TEST(Gatherer, DirectVisualizationInPacketsEqualsOneRayAtATime) {
  Scene scene = load_scene(test::scene_path("cornell"));
  KdWaldTracer tracer(scene);
  KdKnnStore store;
  store.build(scene, quiet_photons(scene, tracer, 50000), KdKnnParams{});
  GatherParams gp;
  gp.mode = RenderMode::direct_visualization;
  gp.width = 37;  // partial 4x4 blocks and 16x16 tiles at the right and bottom
  gp.height = 29;
  gp.spp = 3;
  gp.progress = false;
  GatherStats sp, ss;
  Image packets = render_gather(scene, tracer, store, gp, &sp);
  Image single = render_gather(scene, OneRayAtATime{tracer}, store, gp, &ss);
  EXPECT_EQ(0, std::memcmp(packets.pixels.data(), single.pixels.data(), packets.pixels.size() * sizeof(Rgb)));
  EXPECT_EQ(sp.queries, ss.queries);
  EXPECT_GT(mean_luminance(packets), 0.0);
}

// The visualization traces a tile's blocks as packets and queries the tile's hits as one batch;
// each pixel must still be Le + albedo/pi E of its own ray, with E the store's single answer, bit
// for bit (a batching store, octree_splat packed, and a looping one, kd_knn).
TEST(Gatherer, DirectVisualizationEqualsEachPixelsOwnRayAndSingleQuery) {
  Scene scene = load_scene(test::scene_path("cornell"));
  KdWaldTracer tracer(scene);
  const PhotonList photons = quiet_photons(scene, tracer, 50000);
  KdKnnStore knn;
  knn.build(scene, photons, KdKnnParams{});
  OctreeSplatStore octree;
  OctreeSplatParams op;
  op.depth = 7;
  op.index = "packed";
  octree.build(scene, photons, op);
  GatherParams gp;
  gp.mode = RenderMode::direct_visualization;
  gp.width = 45;  // partial blocks and tiles
  gp.height = 38;
  gp.spp = 2;
  gp.seed = 5;
  gp.progress = false;
  Camera cam = scene.camera;
  cam.width = gp.width, cam.height = gp.height;
  cam.prepare();
  auto expect_per_pixel = [&](const auto& store) {
    GatherStats stats;
    const Image img = render_gather(scene, tracer, store, gp, &stats);
    // Queries counted exactly, and timed (one batch a tile: 9 tiles, tile 0's batch at least).
    EXPECT_GT(stats.queries, static_cast<std::size_t>(gp.width * gp.height));
    EXPECT_GT(stats.query_s, 0.0);
    std::size_t lit = 0;
    for (int y = 0; y < gp.height; ++y)
      for (int x = 0; x < gp.width; ++x) {
        Pcg32 rng(gp.seed, static_cast<std::uint64_t>(y) * gp.width + x);
        Rgb sum(0.0f);
        for (int s = 0; s < gp.spp; ++s) {
          const float jitter_v = rng.uniform(), jitter_u = rng.uniform();
          float ju, jv;
          detail::stratified_2d(s, gp.spp, jitter_u, jitter_v, ju, jv);
          const Ray ray = cam.generate(static_cast<float>(x) + ju, static_cast<float>(y) + jv);
          const Hit hit = tracer.intersect(ray);
          if (!hit.found()) continue;
          const SurfacePoint sp = surface_at(scene, ray, hit);
          const Material& m = scene.material(hit.prim);
          sum += (sp.front ? m.emission : Rgb(0.0f)) + m.albedo / kPi * store.irradiance(sp.position, sp.normal);
        }
        const Rgb want = sum / static_cast<float>(gp.spp), got = img.at(x, y);
        lit += luminance(want) > 0;
        ASSERT_EQ(0, std::memcmp(&want, &got, sizeof(Rgb))) << "pixel " << x << "," << y;
      }
    EXPECT_GT(lit, static_cast<std::size_t>(gp.width * gp.height / 2));
  };
  expect_per_pixel(knn);
  expect_per_pixel(octree);
}

TEST(Gatherer, RecordsGatherHitQueryPointsInTileOrder) {
  Scene scene = load_scene(test::scene_path("cornell"));
  KdWaldTracer tracer(scene);
  KdKnnStore store;
  store.build(scene, {}, KdKnnParams{});
  GatherParams gp;
  gp.width = gp.height = 32;
  gp.gather_rays = 8;
  gp.record_every = 4;
  gp.progress = false;
  GatherStats st;
  std::vector<QueryPoint> pts;
  render_gather(scene, tracer, store, gp, &st, &pts);
  // Every 4th query of each tile (4 tiles of 16x16).
  EXPECT_NEAR(static_cast<double>(pts.size()), st.queries / 4.0, 4.0);
  for (const QueryPoint& q : pts) EXPECT_NEAR(glm::length(q.normal), 1.0f, 1e-4f);
}

}  // namespace
}  // namespace octgi
