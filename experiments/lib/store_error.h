// Store-level error: irradiance at fixed random surface points (area-uniform, seeded) against a
// high-sample reference estimate (reference_irradiance, MIS path tracing), reported separately
// for points near edges and corners. A point is "near an edge" when a probe ray along any of 8
// tangent directions, lifted off the surface by 1e-4 of the scene diagonal, meets other
// geometry within 2% of the scene diagonal: a geometric test, the same for every store.
// The error itself has the one definition of experiments/lib/metrics.h.
#pragma once
#include <vector>

#include "experiments/lib/metrics.h"
#include "experiments/lib/ray_sets.h"
#include "stores/irradiance_store.h"
#include "tracer/core/parallel.h"
#include "experiments/render/path_tracer.h"

namespace octgi {

struct ReferencePoint {
  vec3 position, normal;
  Rgb irradiance;
  bool near_edge;
  float edge_distance = kInf;  // nearest other geometry along the 8 probes (kInf: none within reach)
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

template <Tracer T>
std::vector<ReferencePoint> reference_points(const Scene& scene, const T& tracer, std::size_t count, int samples,
                                             std::uint64_t seed, int threads) {
  auto pts = area_samples(scene, count, seed ^ 0xe44);
  std::vector<ReferencePoint> out(pts.size());
  const float diag = glm::length(scene.bounds.extent());
  parallel_for(pts.size(), threads, 4, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t i = b; i < e; ++i) {
      const vec3 n = scene.normals[pts[i].prim];
      const vec3 x = scene.point(pts[i].prim, pts[i].u, pts[i].v);
      vec3 t, bt;
      orthonormal_basis(n, t, bt);
      float nearest = kInf;
      for (int k = 0; k < 8; ++k) {
        const float a = k * kPi / 4;
        const vec3 d = std::cos(a) * t + std::sin(a) * bt;
        const Hit h = tracer.intersect(Ray{x + n * (1e-4f * diag), d, 0.0f, kEdgeProbeReach * diag});
        if (h.found()) nearest = std::min(nearest, h.t * glm::length(d));
      }
      out[i] = ReferencePoint{x, n, reference_irradiance(scene, tracer, x, n, samples, seed, i),
                              nearest < kEdgeProbeNear * diag, nearest};
    }
  });
  return out;
}

// The kernel radius a store filters with at x: its own kernel_radius_at(x) where it has one,
// else fallback(x) (the harness's k-NN radius of the photons it was built from).
template <IrradianceStore S, class Fallback>
float kernel_radius_at(const S& store, const vec3& x, Fallback&& fallback) {
  if constexpr (requires { { store.kernel_radius_at(x) } -> std::convertible_to<float>; }) return store.kernel_radius_at(x);
  else return fallback(x);
}

// radius(x): the kernel radius for the bins (returning <= 0 leaves the point out of them);
// probe_reach: how far the edge probes looked, in scene units.
template <IrradianceStore S, class Radius>
StoreError store_error(const S& store, const std::vector<ReferencePoint>& pts, Radius&& radius, float probe_reach) {
  StoreError e;
  std::vector<double> est, ref, bin_est[kDistanceBins], bin_ref[kDistanceBins];
  double leaked = 0;
  for (const auto& p : pts) {
    const double r = luminance(p.irradiance), x = luminance(store.irradiance(p.position, p.normal));
    if (!(r > 0)) {
      ++e.unreachable;
      leaked += x;
      continue;
    }
    est.push_back(x);
    ref.push_back(r);
    (p.near_edge ? e.bias_edges : e.bias_interior) += x / r - 1.0;
    ++(p.near_edge ? e.edges : e.interior);
    const float h = radius(p.position);
    if (!(h > 0)) continue;
    // No geometry within the probes' reach: beyond 3 radii only if the reach covers 3 radii.
    const float units = p.edge_distance < kInf ? p.edge_distance / h : (probe_reach >= 3 * h ? kInf : -1.0f);
    if (units < 0) continue;
    const int bin = units < 1 ? 0 : units < 3 ? 1 : 2;
    bin_est[bin].push_back(x);
    bin_ref[bin].push_back(r);
  }
  e.reachable = relative_error(est.data(), ref.data(), est.size());
  double mean_ref = 0;
  for (double r : ref) mean_ref += r;
  if (!ref.empty()) mean_ref /= static_cast<double>(ref.size());
  for (int b = 0; b < kDistanceBins; ++b) e.bins[b] = relative_error(bin_est[b].data(), bin_ref[b].data(), bin_est[b].size(), mean_ref);
  if (e.unreachable && mean_ref > 0) e.leak = leaked / static_cast<double>(e.unreachable) / mean_ref;
  if (e.interior) e.bias_interior /= e.interior;
  if (e.edges) e.bias_edges /= e.edges;
  return e;
}

// Without bins.
template <IrradianceStore S>
StoreError store_error(const S& store, const std::vector<ReferencePoint>& pts) {
  return store_error(store, pts, [](const vec3&) { return 0.0f; }, 0.0f);
}

}  // namespace octgi
