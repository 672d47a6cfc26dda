// Store-level error: irradiance at fixed random surface points (area-uniform, seeded) against a
// high-sample reference estimate (reference_irradiance, MIS path tracing), reported separately
// for points near edges and corners. A point is "near an edge" when a probe ray along any of 8
// tangent directions, lifted off the surface by 1e-4 of the scene diagonal, meets other
// geometry within 2% of the scene diagonal: a geometric test, the same for every store.
#pragma once
#include <vector>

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

struct StoreError {
  double relmse = 0;         // mean over points of (E - E_ref)^2 / (E_ref^2 + 0.01 mean(E_ref)^2)
  double bias_interior = 0;  // mean relative error (E / E_ref - 1), interior points
  double bias_edges = 0;     // the same, points near edges and corners
  std::size_t interior = 0, edges = 0;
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
  double mean_ref = 0;
  for (const auto& p : pts) mean_ref += luminance(p.irradiance);
  mean_ref /= std::max<std::size_t>(1, pts.size());
  for (const auto& p : pts) {
    const double ref = luminance(p.irradiance), est = luminance(store.irradiance(p.position, p.normal));
    e.relmse += (est - ref) * (est - ref) / (ref * ref + 0.01 * mean_ref * mean_ref);
    if (ref <= 0) continue;
    (p.near_edge ? e.bias_edges : e.bias_interior) += est / ref - 1.0;
    ++(p.near_edge ? e.edges : e.interior);
  }
  e.relmse /= std::max<std::size_t>(1, pts.size());
  if (e.interior) e.bias_interior /= e.interior;
  if (e.edges) e.bias_edges /= e.edges;
  return e;
}

}  // namespace octgi
