// Image error against a reference, emitters masked out: RMSE, relMSE (epsilon 0.01, as in
// Rousselle et al. 2011), SMAPE (symmetric mean absolute percentage error, 0..2 per channel).
// All averaged over unmasked pixels and the three channels. O(pixels).
#pragma once
#include <vector>

#include "experiments/render/image_io.h"
#include "experiments/render/lighting.h"

namespace octgi {

struct ImageError {
  double rmse = 0, relmse = 0, smape = 0;
  std::size_t pixels = 0;  // unmasked pixels compared
};

// mask[i] != 0 excludes pixel i (empty mask: compare all). Sizes must match (else throws).
ImageError image_error(const Image& img, const Image& ref, const std::vector<std::uint8_t>& mask = {});

// Pixels that see an emitter's front side at their centre or any corner: pixels partly covered
// by a light carry its radiance (17 in the Cornell box) in proportion to a sampling pattern's
// coverage, which would swamp every metric with anti-aliasing noise.
template <Tracer T>
std::vector<std::uint8_t> emitter_mask(const Scene& scene, const T& tracer, int width, int height) {
  Camera cam = scene.camera;
  cam.width = width;
  cam.height = height;
  cam.prepare();
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(width) * height, 0);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float offsets[5][2] = {{0.5f, 0.5f}, {0.0f, 0.0f}, {1.0f, 0.0f}, {0.0f, 1.0f}, {1.0f, 1.0f}};
      for (const auto& o : offsets) {
        Ray r = cam.generate(x + o[0], y + o[1]);
        Hit h = tracer.intersect(r);
        if (h.found() && scene.material(h.prim).emissive() && glm::dot(scene.normals[h.prim], r.dir) < 0)
          mask[static_cast<std::size_t>(y) * width + x] = 1;
      }
    }
  return mask;
}

}  // namespace octgi
