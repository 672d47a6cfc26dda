// Reproducible ray sets for tracer benchmarks and agreement tests.
// primary: one ray per pixel centre of the scene camera at a given resolution; in blocks: the
// same rays in the gatherer's 4x4 pixel blocks (the packets of direct visualization).
// gather: area-weighted random surface points, cosine-weighted directions about the front
// (winding) normal, origins offset along it: the rays a final gather shoots.
// random: origins uniform in the scene box, directions uniform on the sphere.
#pragma once
#include <cstdint>
#include <vector>

#include "tracer/scene/scene.h"

namespace octgi {

std::vector<Ray> primary_rays(const Scene& scene, int width, int height);
struct RayBlocks {
  std::vector<Ray> rays;             // block after block
  std::vector<std::uint32_t> start;  // block b is rays[start[b], start[b + 1]), at most 16 rays
};
RayBlocks primary_ray_blocks(const Scene& scene, int width, int height);
std::vector<Ray> gather_rays(const Scene& scene, std::size_t count, std::uint64_t seed);
std::vector<Ray> random_rays(const Scene& scene, std::size_t count, std::uint64_t seed);

// Uniform random surface points by area: triangle ids and barycentrics.
struct SurfaceSample {
  std::uint32_t prim;
  float u, v;
};
std::vector<SurfaceSample> area_samples(const Scene& scene, std::size_t count, std::uint64_t seed);

}  // namespace octgi
