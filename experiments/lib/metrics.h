// The project's one error definition, for images and store-level error alike (results/README.md):
//   relMSE = mean_i (x_i - r_i)^2 / (r_i^2 + eps),   eps = 1e-2 mean(r)^2,
// over the compared samples i (unmasked pixels x channels, or query points), mean(r) the
// reference's mean over the same samples. Scale-free: scaling image and reference together
// leaves it unchanged (the absolute eps = 0.01 used before weighted a sample of value 0.1 as
// 100x its MSE and one of value 10 as its MSE), and eps caps a dark sample's weight at
// 100 / mean(r)^2 where a pure relative error would divide by zero.
//   relmse_trimmed: the same mean without the largest 0.1% of the per-sample terms (one
//     firefly pixel then cannot decide a comparison);
//   bias: mean(x - r) / mean(r), the signed relative bias of the whole;
//   rmse and smape (symmetric mean absolute percentage error, 0..2) as before.
// Emitters are masked in images (emitter_mask): a pixel partly covered by a light carries its
// radiance in proportion to the sampling pattern's coverage, which would swamp every metric.
// Cost: O(samples log samples) (the trim sorts the terms).
#pragma once
#include <vector>

#include "experiments/render/image_io.h"
#include "experiments/render/lighting.h"

namespace octgi {

// The eps of the relMSE for a reference mean: the one place the definition's 1e-2 lives.
inline double relmse_eps(double mean_ref) { return 1e-2 * mean_ref * mean_ref; }
// One sample's relMSE term, (x - r)^2 / (r^2 + eps). With a black reference (eps = 0) a sample
// that is also black contributes nothing, one that is not counts fully: never 0/0.
inline double relmse_term(double x, double r, double eps) {
  const double d = x - r, denom = r * r + eps;
  return denom > 0 ? d * d / denom : (d == 0 ? 0.0 : 1.0);
}

struct RelativeError {
  double relmse = 0, relmse_trimmed = 0, bias = 0, rmse = 0, smape = 0;
  std::size_t samples = 0;
};

// x[i] against r[i] for i < n (every sample compared). mean_ref >= 0 fixes the mean(r) of eps
// (subsets of one comparison, such as distance bins, then share one eps); < 0: their own mean.
RelativeError relative_error(const double* x, const double* r, std::size_t n, double mean_ref = -1);

struct ImageError : RelativeError {
  std::size_t pixels = 0;  // unmasked pixels compared
};

// mask[i] != 0 excludes pixel i (empty mask: compare all). Sizes must match (else throws).
ImageError image_error(const Image& img, const Image& ref, const std::vector<std::uint8_t>& mask = {});
// A false-colour map of img's error against ref, pixel by pixel: the pixel's relMSE term (the
// definition above, channel mean, eps from ref's mean) on a log scale, 1e-4 (black) through blue,
// red and yellow to 1 and above (white); masked pixels grey. Linear values, for write_png.
Image error_map(const Image& img, const Image& ref, const std::vector<std::uint8_t>& mask = {});
// Pixels of img that are exactly black where the reference is not: img at f times the
// reference's resolution (pixel (x, y) against reference pixel (x / f, y / f)); masked
// reference pixels (emitters) are left out. A lookup that finds no voxel shows here.
std::size_t black_where_lit(const Image& img, const Image& ref, int f, const std::vector<std::uint8_t>& mask = {});
// img at 1/f of its resolution, each pixel the mean of its f x f block (f <= 1: img itself): a
// render brought to its reference's resolution before image_error. Sizes not divisible by f
// drop the last partial row and column (the config refuses them).
Image box_downscale(const Image& img, int f);

// Noise measured from two independent estimates a and b of the same image: the mean over
// unmasked samples of weight (a - b)^2 / (ref^2 + eps), eps as in relMSE (from ref's mean).
// weight 1/2: the expected relMSE contribution of the noise of one of two i.i.d. renders;
// weight na nb / (na + nb)^2: that of their sample-weighted average (a reference's halves).
double difference_noise(const Image& a, const Image& b, const Image& ref, double weight,
                        const std::vector<std::uint8_t>& mask = {});

// A run's image error split into its causes, each measured (relMSE units):
//   noise      Monte Carlo noise of the run: two renders differing only in the pixel seed;
//   converged  relMSE of a converged render with the same store (many more samples);
//   store      converged less its leftover noise (noise x samples_ratio, the run's samples per
//              pixel over the converged render's) and less the reference's noise: the error the
//              store itself makes, which no number of samples removes;
//   total      the run's relMSE; total ~ store + noise + reference_noise.
struct ErrorDecomposition {
  double total = 0, noise = 0, converged = 0, store = 0, reference_noise = 0;
};
ErrorDecomposition decompose_error(const Image& run, const Image& other_seed, const Image& converged, double samples_ratio,
                                   const Image& ref, double reference_noise, const std::vector<std::uint8_t>& mask = {});

// Pixels that see an emitter's front side at their centre or any corner.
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
