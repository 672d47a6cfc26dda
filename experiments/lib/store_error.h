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
};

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
      bool near = false;
      for (int k = 0; k < 8 && !near; ++k) {
        const float a = k * kPi / 4;
        const vec3 d = std::cos(a) * t + std::sin(a) * bt;
        near = tracer.occluded(Ray{x + n * (1e-4f * diag), d, 0.0f, 0.02f * diag});
      }
      out[i] = ReferencePoint{x, n, reference_irradiance(scene, tracer, x, n, samples, seed, i), near};
    }
  });
  return out;
}

template <IrradianceStore S>
StoreError store_error(const S& store, const std::vector<ReferencePoint>& pts) {
  StoreError e;
  std::vector<double> est, ref;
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
  }
  e.reachable = relative_error(est.data(), ref.data(), est.size());
  double mean_ref = 0;
  for (double r : ref) mean_ref += r;
  if (!ref.empty()) mean_ref /= static_cast<double>(ref.size());
  if (e.unreachable && mean_ref > 0) e.leak = leaked / static_cast<double>(e.unreachable) / mean_ref;
  if (e.interior) e.bias_interior /= e.interior;
  if (e.edges) e.bias_edges /= e.edges;
  return e;
}

}  // namespace octgi
