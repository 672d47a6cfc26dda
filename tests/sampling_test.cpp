// Gather-ray sampling has no structure artefact. At 400 fixed points of the Cornell box the
// indirect irradiance is integrated as the gatherer does (cosine-weighted directions from
// stratified_2d with a per-point random shift, the store at each hit), against a 4096-ray
// estimate at the same points, so only the sampling pattern's error is measured. Its relMSE
// must fall with every step of the ray count from 8 to 128, square counts included (the
// regular grid once used for squares, with one shared shift, made 16 and 64 noisier than 15 and
// 63); a step passes when it is lower or within the spread of two seeds.
#include <gtest/gtest.h>

#include "experiments/lib/metrics.h"
#include "experiments/lib/ray_sets.h"
#include "experiments/render/sampling.h"
#include "stores/kd_knn/kd_knn_store.h"
#include "tests/test_util.h"
#include "tracer/photons/photon_tracer.h"

namespace octgi {
namespace {

// The gatherer's indirect estimate at (x, n) with `rays` directions: (1/N) sum albedo E.
template <class S>
double gathered(const Scene& scene, const KdWaldTracer& tracer, const S& store, const vec3& x, const vec3& n, int rays,
                Pcg32& rng) {
  const float su = rng.uniform(), sv = rng.uniform();
  const vec3 origin = offset_origin(x, n);
  Rgb sum(0.0f);
  for (int g = 0; g < rays; ++g) {
    float u1, u2;
    detail::stratified_2d(g, rays, su, sv, u1, u2);
    const Ray ray{origin, cosine_direction(n, u1, u2), 0.0f, kInf};
    const Hit h = tracer.intersect(ray);
    if (!h.found()) continue;
    vec3 hn = scene.normals[h.prim];
    if (glm::dot(hn, ray.dir) > 0) hn = -hn;
    sum += scene.material(h.prim).albedo * store.irradiance(scene.point(h.prim, h.u, h.v), hn);
  }
  return luminance(sum) / rays;
}

TEST(Sampling, GatherErrorFallsWithEveryRayCountSquaresIncluded) {
  const Scene scene = load_scene(test::scene_path("cornell"));
  const KdWaldTracer tracer(scene);
  PhotonParams pp;
  pp.emitted = 100000;
  pp.progress = false;
  const PhotonList photons = trace_photon_list(scene, tracer, pp);
  KdKnnStore store;
  store.build(scene, photons, KdKnnParams{});
  std::vector<vec3> xs, ns;
  for (const SurfaceSample& s : area_samples(scene, 400, 5)) {
    xs.push_back(scene.point(s.prim, s.u, s.v));
    ns.push_back(scene.normals[s.prim]);  // the side the mesh faces: the box's inside
  }
  std::vector<double> converged(xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    Pcg32 rng(1000, i);
    converged[i] = gathered(scene, tracer, store, xs[i], ns[i], 4096, rng);
  }
  double previous = 0, previous_spread = 0;
  int previous_n = 0;
  for (int rays : {8, 15, 16, 17, 24, 32, 48, 63, 64, 65, 96, 128}) {
    double sum = 0, lo = 1e30, hi = 0;
    for (std::uint64_t seed : {1, 2}) {
      std::vector<double> est(xs.size());
      for (std::size_t i = 0; i < xs.size(); ++i) {
        Pcg32 rng(seed, i);
        est[i] = gathered(scene, tracer, store, xs[i], ns[i], rays, rng);
      }
      const double e = relative_error(est.data(), converged.data(), est.size()).relmse;
      sum += e, lo = std::min(lo, e), hi = std::max(hi, e);
    }
    const double mean = sum / 2, spread = hi - lo;
    std::printf("gather rays %3d: relMSE %.6f (seeds %.6f .. %.6f)\n", rays, mean, lo, hi);
    if (previous_n) {
      EXPECT_LT(mean, previous + std::max(spread, previous_spread)) << rays << " rays after " << previous_n;
    }
    previous = mean, previous_spread = spread, previous_n = rays;
  }
}

}  // namespace
}  // namespace octgi
