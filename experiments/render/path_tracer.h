// Reference path tracer: the ground truth for image error. At every vertex, area lights are
// sampled and the continuation ray (cosine-weighted) may also hit them; the two are combined by
// multiple importance sampling with the power heuristic (Veach 1997, ch. 9), which removes the
// unbounded 1/d^2 fireflies of pure light sampling near inner edges and corners. Point lights
// are sampled exactly. Russian roulette after `rr_depth` bounces with survival
// min(0.95, max albedo) and weight compensation, no depth cap: no energy is lost (pbrt, 14.5).
// Also: a reference irradiance estimate at a surface point (for store-level error).
// Cost per path: about 1 / (1 - albedo) bounces, each one intersect plus one shadow ray.
#pragma once
#include <chrono>

#include "experiments/render/image_io.h"
#include "experiments/render/lighting.h"
#include "experiments/render/sampling.h"
#include "tracer/core/parallel.h"
#include "tracer/core/progress.h"

namespace octgi {

// Bumped whenever this file changes what the path tracer computes: it is part of every
// reference's cache key (experiments/lib/reference_cache.h), so old references are not reused.
// 2: rank-1 lattice samples for every count (experiments/render/sampling.h).
inline constexpr int kPathTracerVersion = 2;

struct PathParams {
  int width = 0, height = 0;  //!< 0: the scene camera's resolution
  int spp = 64;               //!< stratified samples per pixel
  int rr_depth = 3;           //!< bounces before Russian roulette starts
  std::uint64_t seed = 1;
  int threads = 0;
  bool progress = true;
};

namespace detail {
inline float power_heuristic(float a, float b) { return a * a / (a * a + b * b); }

// Light-sampled reflected radiance at sp, area lights MIS-weighted against cosine sampling.
template <Tracer T>
Rgb light_sample_mis(const Scene& scene, const T& tracer, const SurfacePoint& sp, Pcg32& rng) {
  Rgb e(0.0f);
  const vec3 origin = offset_origin(sp.position, sp.normal);
  if (!scene.emitters.empty()) {
    // Draws in a stated order (a call's arguments are evaluated in an unspecified one): g++'s,
    // so its references are unchanged, and the same under clang.
    const float u2 = rng.uniform(), u1 = rng.uniform(), u_pick = rng.uniform();
    AreaLightSample ls = scene.sample_area_light(u_pick, u1, u2);
    vec3 to = ls.position - origin;
    float d2 = glm::dot(to, to), inv_d = 1.0f / std::sqrt(d2);
    float cos_x = glm::dot(sp.normal, to) * inv_d, cos_y = -glm::dot(ls.normal, to) * inv_d;
    if (d2 > 0.0f && cos_x > 0.0f && cos_y > 0.0f && !tracer.occluded(Ray{origin, to, 0.0f, 1.0f - 1e-4f})) {
      float pdf_light = ls.pdf_area * d2 / cos_y;  // per solid angle
      float w = power_heuristic(pdf_light, cos_x / kPi);
      e += ls.emission * (cos_x / pdf_light * w);
    }
  }
  for (const PointLight& l : scene.point_lights) {
    vec3 to = l.position - origin;
    float d2 = glm::dot(to, to), cos_x = glm::dot(sp.normal, to) / std::sqrt(d2);
    if (cos_x > 0.0f && !tracer.occluded(Ray{origin, to, 0.0f, 1.0f - 1e-4f})) e += l.intensity * (cos_x / d2);
  }
  return e;
}
}  // namespace detail

// Radiance along ray. first_pdf: 0 counts the first hit's emission in full (camera rays);
// otherwise the ray was cosine-sampled with that solid-angle pdf at a point whose lights were
// also sampled, and the first hit's emission gets its MIS weight.
template <Tracer T>
Rgb path_radiance(const Scene& scene, const T& tracer, Ray ray, Pcg32& rng, float first_pdf = 0.0f, int rr_depth = 3) {
  Rgb l(0.0f), beta(1.0f);
  float pdf_bsdf = first_pdf;  // solid-angle pdf of the ray that reached this vertex
  for (int depth = 0;; ++depth) {
    Hit hit = tracer.intersect(ray);
    if (!hit.found()) break;
    const SurfacePoint sp = surface_at(scene, ray, hit);
    const Material& m = scene.material(hit.prim);
    if (sp.front && m.emissive()) {
      if (pdf_bsdf == 0.0f) {
        l += beta * m.emission;
      } else {
        const float dist = hit.t * glm::length(ray.dir);
        const float cos_y = -glm::dot(scene.normals[hit.prim], glm::normalize(ray.dir));
        const float pdf_light = scene.emitter_pdf_area[hit.prim] * dist * dist / cos_y;
        l += beta * m.emission * detail::power_heuristic(pdf_bsdf, pdf_light);
      }
    }
    l += beta * (m.albedo / kPi) * detail::light_sample_mis(scene, tracer, sp, rng);
    if (depth >= rr_depth) {
      const float q = std::min(0.95f, max_component(m.albedo));
      if (!(rng.uniform() < q)) break;
      beta /= q;
    }
    beta *= m.albedo;  // BRDF albedo/pi times cos over the cosine pdf cos/pi
    if (max_component(beta) <= 0.0f) break;
    const float d2 = rng.uniform(), d1 = rng.uniform();  // g++'s order, stated
    const vec3 dir = cosine_direction(sp.normal, d1, d2);
    pdf_bsdf = glm::dot(dir, sp.normal) / kPi;
    ray = Ray{offset_origin(sp.position, sp.normal), dir, 0.0f, kInf};
  }
  return l;
}

// Irradiance at x (normal n facing the side of interest): `samples` pairs of one light sample
// and one cosine-weighted path, MIS-combined like the path tracer's vertices.
template <Tracer T>
Rgb reference_irradiance(const Scene& scene, const T& tracer, const vec3& x, const vec3& n, int samples,
                         std::uint64_t seed, std::uint64_t stream) {
  Pcg32 rng(seed, stream);
  SurfacePoint sp{x, n, true};
  Rgb e(0.0f);
  const vec3 origin = offset_origin(x, n);
  const float su = rng.uniform(), sv = rng.uniform();
  for (int s = 0; s < samples; ++s) {
    e += detail::light_sample_mis(scene, tracer, sp, rng);
    float u1, u2;
    detail::stratified_2d(s, samples, su, sv, u1, u2);
    const vec3 dir = cosine_direction(n, u1, u2);
    const float pdf = std::max(glm::dot(dir, n), 1e-8f) / kPi;
    e += kPi * path_radiance(scene, tracer, Ray{origin, dir, 0.0f, kInf}, rng, pdf);
  }
  return e / static_cast<float>(samples);
}

template <Tracer T>
Image render_path_traced(const Scene& scene, const T& tracer, const PathParams& p, double* seconds = nullptr) {
  scene.require_lights();
  Camera cam = scene.camera;
  if (p.width > 0) cam.width = p.width;
  if (p.height > 0) cam.height = p.height;
  cam.prepare();
  Image img(cam.width, cam.height);
  const int threads = p.threads > 0 ? p.threads : default_threads();
  Progress progress("path trace", static_cast<std::size_t>(cam.height), "rows");
  auto t0 = std::chrono::steady_clock::now();
  parallel_for(cam.height, threads, 1, [&](std::size_t yb, std::size_t ye, int) {
    for (std::size_t y = yb; y < ye; ++y) {
      for (int x = 0; x < cam.width; ++x) {
        Pcg32 rng(p.seed, y * cam.width + x);
        const float su = rng.uniform(), sv = rng.uniform();
        Rgb sum(0.0f);
        for (int s = 0; s < p.spp; ++s) {
          float ju, jv;
          detail::stratified_2d(s, p.spp, su, sv, ju, jv);
          sum += path_radiance(scene, tracer, cam.generate(x + ju, static_cast<float>(y) + jv), rng, 0.0f, p.rr_depth);
        }
        img.at(x, static_cast<int>(y)) = sum / static_cast<float>(p.spp);
      }
      if (p.progress) progress.add(1);
    }
  });
  if (p.progress) progress.finish();
  if (seconds) *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return img;
}

}  // namespace octgi
