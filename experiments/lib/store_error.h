// Store-level error: irradiance at sample points against a high-sample reference estimate
// (reference_irradiance, MIS path tracing, two independent halves so the reference's own noise
// is measured per point), reported separately for points near edges and corners. The points are
// either area-uniform on the surfaces (reference_points) or where the final gather queries the
// store (gather_hit_points: the hits of gather rays from the camera's first hits, so each
// surface weighs as much as the images ask of it). A point is "near an edge" when a probe ray
// along any of 8 tangent directions, lifted off the surface by 1e-4 of the scene diagonal, meets
// other geometry within 2% of the scene diagonal: a geometric test, the same for every store.
// The error itself has the one definition of experiments/lib/metrics.h; over photon seeds it
// splits into bias^2 and variance (experiments/lib/store_error_seeds.h).
// Cost: points x samples paths for the reference, one store query per point and run.
#pragma once
#include <vector>

#include "experiments/lib/metrics.h"
#include "experiments/lib/ray_sets.h"
#include "stores/irradiance_store.h"
#include "tracer/core/parallel.h"
#include "experiments/render/gather.h"
#include "experiments/render/path_tracer.h"

namespace octgi {

struct ReferencePoint {
  vec3 position, normal;
  Rgb irradiance;
  bool near_edge;
  float edge_distance = kInf;  // nearest other geometry along the 8 probes (kInf: none within reach)
  double variance = 0;         // of the reference's luminance, from its two halves
};

// How far the probes reach, as a share of the scene diagonal: near_edge within 2%; the
// distance itself is measured to 5%, for the bins in kernel radii.
inline constexpr float kEdgeProbeNear = 0.02f, kEdgeProbeReach = 0.05f;

// Distance bins in units of the store's kernel radius at the point: [0, 1), [1, 3), >= 3.
inline constexpr int kDistanceBins = 3;
inline const char* const kDistanceBinNames[kDistanceBins] = {"r0_1", "r1_3", "r3_"};

// The error definition of experiments/lib/metrics.h on luminance, over the reachable points
// (reference > 0). Points no light path reaches (a reference of exactly 0: behind a light quad,
// inside closed geometry) are counted and their estimates reported as a leak, never averaged
// as ratios.
struct StoreError {
  RelativeError reachable;
  double bias_interior = 0;  // mean relative error (E / E_ref - 1), interior points
  double bias_edges = 0;     // the same, points near edges and corners
  std::size_t interior = 0, edges = 0;
  std::size_t unreachable = 0;
  double leak = 0;           // mean estimate at unreachable points / mean reference of the reachable
  // The reachable points binned by edge_distance / the store's kernel radius there (one eps for
  // all bins); points whose distance the probes cannot place in a bin are left out of the bins.
  RelativeError bins[kDistanceBins];
};

// The reference at given points: two halves of samples/2 paths each (streams 2i and 2i + 1),
// their mean the reference and (a - b)^2 / 4 the variance of that mean.
template <Tracer T>
std::vector<ReferencePoint> reference_points_at(const Scene& scene, const T& tracer, const std::vector<QueryPoint>& pts,
                                                int samples, std::uint64_t seed, int threads) {
  std::vector<ReferencePoint> out(pts.size());
  const float diag = glm::length(scene.bounds.extent());
  const int half = std::max(1, samples / 2);
  parallel_for(pts.size(), threads, 4, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t i = b; i < e; ++i) {
      const vec3 n = pts[i].normal, x = pts[i].position;
      vec3 t, bt;
      orthonormal_basis(n, t, bt);
      float nearest = kInf;
      for (int k = 0; k < 8; ++k) {
        const float a = k * kPi / 4;
        const vec3 d = std::cos(a) * t + std::sin(a) * bt;
        const Hit h = tracer.intersect(Ray{x + n * (1e-4f * diag), d, 0.0f, kEdgeProbeReach * diag});
        if (h.found()) nearest = std::min(nearest, h.t * glm::length(d));
      }
      const Rgb ea = reference_irradiance(scene, tracer, x, n, half, seed, 2 * i);
      const Rgb eb = reference_irradiance(scene, tracer, x, n, half, seed, 2 * i + 1);
      const double d = luminance(ea) - luminance(eb);
      out[i] = ReferencePoint{x, n, (ea + eb) * 0.5f, nearest < kEdgeProbeNear * diag, nearest, d * d / 4};
    }
  });
  return out;
}

// Area-uniform points on the scene's surfaces (seeded), on each triangle's front side.
template <Tracer T>
std::vector<ReferencePoint> reference_points(const Scene& scene, const T& tracer, std::size_t count, int samples,
                                             std::uint64_t seed, int threads) {
  std::vector<QueryPoint> pts;
  for (const auto& a : area_samples(scene, count, seed ^ 0xe44))
    pts.push_back(QueryPoint{scene.point(a.prim, a.u, a.v), scene.normals[a.prim]});
  return reference_points_at(scene, tracer, pts, samples, seed, threads);
}

// A store that answers nothing: the gatherer run only for the points it queries.
struct NullStore {
  struct Params {
    template <class V>
    void visit(V&) {}
  };
  static constexpr std::string_view name = "null";
  BuildStats build(const Scene&, const PhotonList&, const Params&, const BuildContext& = {}) { return {}; }
  Rgb irradiance(const vec3&, const vec3&) const { return Rgb(0.0f); }
  std::size_t memory_bytes() const { return 0; }
};

// Where the final gather queries the store: 1 spp at width x height, 16 gather rays per pixel,
// every m-th hit recorded (m so that about 4 x count are), then count of those drawn without
// replacement (seeded). Fewer than count when the camera sees too little geometry.
template <Tracer T>
std::vector<QueryPoint> gather_hit_points(const Scene& scene, const T& tracer, int width, int height, std::size_t count,
                                          std::uint64_t seed, int threads) {
  GatherParams gp;
  gp.mode = RenderMode::final_gather;
  gp.width = width;
  gp.height = height;
  gp.gather_rays = 16;
  gp.direct_samples = 0;
  gp.seed = seed ^ 0x6a7e;
  gp.threads = threads;
  gp.progress = false;
  const std::size_t expected = static_cast<std::size_t>(width) * height * gp.gather_rays;
  gp.record_every = std::max<std::size_t>(1, expected / std::max<std::size_t>(1, 4 * count));
  std::vector<QueryPoint> hits;
  render_gather(scene, tracer, NullStore{}, gp, nullptr, &hits);
  Pcg32 rng(seed, 0x9a7e);
  const std::size_t n = std::min(count, hits.size());
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = i + std::min<std::size_t>(hits.size() - i - 1, static_cast<std::size_t>(rng.uniform() * (hits.size() - i)));
    std::swap(hits[i], hits[j]);
  }
  hits.resize(n);
  return hits;
}

// The kernel radius a store filters with at x: its own kernel_radius_at(x) where it has one,
// else fallback(x) (the harness's k-NN radius of the photons it was built from).
template <IrradianceStore S, class Fallback>
float kernel_radius_at(const S& store, const vec3& x, Fallback&& fallback) {
  if constexpr (requires { { store.kernel_radius_at(x) } -> std::convertible_to<float>; }) return store.kernel_radius_at(x);
  else return fallback(x);
}

// The distance bin of a point edge_distance away from other geometry, for a kernel radius h and
// probes that reached probe_reach: -1 when it cannot be placed (h <= 0, or no geometry found
// within a reach shorter than 3 radii).
inline int distance_bin(float edge_distance, float h, float probe_reach) {
  if (!(h > 0)) return -1;
  const float units = edge_distance < kInf ? edge_distance / h : (probe_reach >= 3 * h ? kInf : -1.0f);
  if (units < 0) return -1;
  return units < 1 ? 0 : units < 3 ? 1 : 2;
}

// A store's answers (luminance) at the points, and its kernel radius there (radius(x); <= 0:
// none, the point stays out of the bins).
struct StoreEstimates {
  std::vector<double> luminance;
  std::vector<float> radius;
};

template <IrradianceStore S, class Radius>
StoreEstimates store_estimates(const S& store, const std::vector<ReferencePoint>& pts, Radius&& radius) {
  StoreEstimates e;
  e.luminance.reserve(pts.size());
  e.radius.reserve(pts.size());
  for (const auto& p : pts) {
    e.luminance.push_back(luminance(store.irradiance(p.position, p.normal)));
    e.radius.push_back(radius(p.position));
  }
  return e;
}

// The error of one set of estimates (experiments/lib/store_error.cpp); probe_reach: how far the
// edge probes looked, in scene units.
StoreError store_error(const std::vector<ReferencePoint>& pts, const StoreEstimates& est, float probe_reach);

template <IrradianceStore S, class Radius>
StoreError store_error(const S& store, const std::vector<ReferencePoint>& pts, Radius&& radius, float probe_reach) {
  return store_error(pts, store_estimates(store, pts, radius), probe_reach);
}

// Without bins.
template <IrradianceStore S>
StoreError store_error(const S& store, const std::vector<ReferencePoint>& pts) {
  return store_error(store, pts, [](const vec3&) { return 0.0f; }, 0.0f);
}

}  // namespace octgi
