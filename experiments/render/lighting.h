// Direct irradiance by light sampling (next-event estimation), shared by the final gatherer and
// the reference path tracer. Area lights: one point per sample, chosen by power then uniformly
// by area (pdf from Scene::sample_area_light), one-sided emission; point lights: exact.
// E(x) = sum over samples of Le cos_x cos_y / (d^2 pdf_area), visibility by a shadow ray.
// Cost: `samples` shadow rays plus one per point light.
#pragma once
#include "tracer/core/rng.h"
#include "tracer/scene/scene.h"
#include "tracer/accel/tracer.h"

namespace octgi {

// Shading frame at a hit: the geometric normal flipped toward the viewer (surfaces are
// two-sided Lambertian; only emission is one-sided).
struct SurfacePoint {
  vec3 position;
  vec3 normal;       // faces the incoming ray
  bool front = true; // hit on the winding (emitting) side
};

inline SurfacePoint surface_at(const Scene& scene, const Ray& ray, const Hit& hit) {
  vec3 n = scene.normals[hit.prim];
  bool front = glm::dot(n, ray.dir) < 0.0f;
  return SurfacePoint{scene.point(hit.prim, hit.u, hit.v), front ? n : -n, front};
}

template <Tracer T>
Rgb direct_irradiance(const Scene& scene, const T& tracer, const SurfacePoint& sp, Pcg32& rng,
                      int samples) {
  Rgb e(0.0f);
  const vec3 origin = offset_origin(sp.position, sp.normal);
  if (!scene.emitters.empty() && samples > 0) {
    Rgb acc(0.0f);
    for (int s = 0; s < samples; ++s) {
      float u0 = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
      AreaLightSample ls = scene.sample_area_light(u0, u1, u2);
      vec3 to = ls.position - origin;
      float d2 = glm::dot(to, to);
      if (!(d2 > 0.0f)) continue;
      float inv_d = 1.0f / std::sqrt(d2);
      float cos_x = glm::dot(sp.normal, to) * inv_d;
      float cos_y = -glm::dot(ls.normal, to) * inv_d;
      if (cos_x <= 0.0f || cos_y <= 0.0f) continue;
      if (tracer.occluded(Ray{origin, to, 0.0f, 1.0f - 1e-4f})) continue;
      acc += ls.emission * (cos_x * cos_y / (d2 * ls.pdf_area));
    }
    e += acc / static_cast<float>(samples);
  }
  for (const PointLight& l : scene.point_lights) {
    vec3 to = l.position - origin;
    float d2 = glm::dot(to, to);
    float cos_x = glm::dot(sp.normal, to) / std::sqrt(d2);
    if (cos_x <= 0.0f) continue;
    if (tracer.occluded(Ray{origin, to, 0.0f, 1.0f - 1e-4f})) continue;
    e += l.intensity * (cos_x / d2);
  }
  return e;
}

}  // namespace octgi
