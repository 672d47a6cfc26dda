// Path-traced references that cannot be stale. A reference is cached under a key that hashes
// everything that changes the image: the loaded scene itself (every triangle, material, light
// and the camera, so any edit of the scene file or a mesh or MTL file that changes what is
// rendered changes the key, and a comment does not), the resolution, samples, seed, and
// kPathTracerVersion. The key is in the file name and in the EXR header (checked on reuse).
// Reference noise is measured, not assumed: the reference is two independent halves (other
// seeds), averaged; their disagreement gives the expected relMSE (metrics.h) of the average
// against the truth, stored in the header beside the key.
// Cost: the path tracer's, once per key; a hit costs one EXR read.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "experiments/lib/metrics.h"
#include "experiments/render/image_io.h"
#include "experiments/render/path_tracer.h"

namespace octgi {

struct ReferenceSpec {
  int width = 0, height = 0, spp = 256;
  std::uint64_t seed = 1;
};

// 16 hex digits over the scene's content and the spec.
std::string reference_key(const Scene& scene, const ReferenceSpec& spec);

struct Reference {
  Image image;
  double noise = 0;  // expected relMSE of `image` against the converged truth (emitters masked)
  std::vector<std::uint8_t> mask;  // the scene's emitters at the reference's resolution
  std::string key, path;
  bool rendered = false;  // false: read from the cache
};

// Two independent estimates a (na samples) and b (nb) of one image: their sample-weighted
// average, and its expected relMSE against the truth (per sample the variance of the mean is
// (a - b)^2 na nb / (na + nb)^2).
struct CombinedHalves {
  Image mean;
  double noise = 0;
};
CombinedHalves combine_halves(const Image& a, int na, const Image& b, int nb, const std::vector<std::uint8_t>& mask);

// The cache file for a key: DIR/STEM_WxH_SPPspp_seedS_KEY.exr.
std::string reference_path(const std::string& dir, const std::string& stem, const ReferenceSpec& spec, const std::string& key);

// A cached reference whose header carries the key, or nothing (missing, other key, unreadable).
bool read_cached_reference(const std::string& path, const std::string& key, Reference& out);
void write_cached_reference(const Reference& r);

template <Tracer T>
Reference load_or_render_reference(const Scene& scene, const T& tracer, const std::string& cache_dir,
                                   const std::string& stem, const ReferenceSpec& spec, int threads) {
  Reference r;
  r.key = reference_key(scene, spec);
  r.path = reference_path(cache_dir, stem, spec, r.key);
  r.mask = emitter_mask(scene, tracer, spec.width, spec.height);
  if (read_cached_reference(r.path, r.key, r)) return r;
  PathParams pp;
  pp.width = spec.width;
  pp.height = spec.height;
  pp.threads = threads;
  const int na = std::max(1, spec.spp / 2), nb = std::max(1, spec.spp - na);
  pp.spp = na;
  pp.seed = spec.seed;
  const Image a = render_path_traced(scene, tracer, pp);
  pp.spp = nb;
  pp.seed = spec.seed ^ 0x9e3779b97f4a7c15ull;  // an independent second half
  const Image b = render_path_traced(scene, tracer, pp);
  CombinedHalves halves = combine_halves(a, na, b, nb, r.mask);
  r.image = std::move(halves.mean);
  r.noise = halves.noise;
  r.rendered = true;
  write_cached_reference(r);
  return r;
}

}  // namespace octgi
