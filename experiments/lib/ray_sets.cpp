// Ray sets; see ray_sets.h.
#include "experiments/lib/ray_sets.h"

#include <algorithm>

#include "tracer/core/rng.h"

namespace octgi {

std::vector<Ray> primary_rays(const Scene& scene, int width, int height) {
  Camera cam = scene.camera;
  cam.width = width;
  cam.height = height;
  cam.prepare();
  std::vector<Ray> rays;
  rays.reserve(static_cast<std::size_t>(width) * height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) rays.push_back(cam.generate(x + 0.5f, y + 0.5f));
  return rays;
}

RayBlocks primary_ray_blocks(const Scene& scene, int width, int height) {
  Camera cam = scene.camera;
  cam.width = width;
  cam.height = height;
  cam.prepare();
  RayBlocks b;
  b.rays.reserve(static_cast<std::size_t>(width) * height);
  for (int by = 0; by < height; by += 4)
    for (int bx = 0; bx < width; bx += 4) {
      b.start.push_back(static_cast<std::uint32_t>(b.rays.size()));
      for (int y = by; y < std::min(by + 4, height); ++y)
        for (int x = bx; x < std::min(bx + 4, width); ++x) b.rays.push_back(cam.generate(x + 0.5f, y + 0.5f));
    }
  b.start.push_back(static_cast<std::uint32_t>(b.rays.size()));
  return b;
}

std::vector<SurfaceSample> area_samples(const Scene& scene, std::size_t count, std::uint64_t seed) {
  std::vector<double> cdf(scene.triangles.size());
  double acc = 0;
  for (std::uint32_t i = 0; i < scene.triangles.size(); ++i) cdf[i] = acc += scene.triangle_area(i);
  std::vector<SurfaceSample> out(count);
  for (std::size_t i = 0; i < count; ++i) {
    Pcg32 rng(seed, i);
    double pick = rng.uniform() * acc;
    auto k = std::min<std::size_t>(std::upper_bound(cdf.begin(), cdf.end(), pick) - cdf.begin(), cdf.size() - 1);
    float b1, b2;
    // Draws in a stated order, not as a call's arguments (evaluated in an unspecified order):
    // g++'s, so the ray sets are unchanged, and the same under clang.
    const float r2 = rng.uniform(), r1 = rng.uniform();
    uniform_triangle(r1, r2, b1, b2);
    out[i] = SurfaceSample{static_cast<std::uint32_t>(k), b1, b2};
  }
  return out;
}

std::vector<Ray> gather_rays(const Scene& scene, std::size_t count, std::uint64_t seed) {
  std::vector<SurfaceSample> pts = area_samples(scene, count, seed);
  std::vector<Ray> rays(count);
  for (std::size_t i = 0; i < count; ++i) {
    Pcg32 rng(seed ^ 0x5eed, i);
    const vec3 n = scene.normals[pts[i].prim];
    const vec3 p = scene.point(pts[i].prim, pts[i].u, pts[i].v);
    const float d2 = rng.uniform(), d1 = rng.uniform();
    rays[i] = Ray{offset_origin(p, n), cosine_direction(n, d1, d2), 0.0f, kInf};
  }
  return rays;
}

std::vector<Ray> random_rays(const Scene& scene, std::size_t count, std::uint64_t seed) {
  std::vector<Ray> rays(count);
  const vec3 lo = scene.bounds.lo, ext = scene.bounds.extent();
  for (std::size_t i = 0; i < count; ++i) {
    Pcg32 rng(seed, i);
    const float uz = rng.uniform(), uy = rng.uniform(), ux = rng.uniform();
    vec3 o = lo + ext * vec3(ux, uy, uz);
    float z = 1.0f - 2.0f * rng.uniform(), phi = 2.0f * kPi * rng.uniform();
    float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
    rays[i] = Ray{o, vec3(r * std::cos(phi), r * std::sin(phi), z), 0.0f, kInf};
  }
  return rays;
}

}  // namespace octgi
