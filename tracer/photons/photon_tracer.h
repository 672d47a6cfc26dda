// Photon tracing (Jensen 2001, ch. 5): emission from area lights (uniform over area, cosine
// distributed, one-sided) and point lights (uniform over the sphere), picked by power; Lambertian
// bounces with Russian roulette by albedo; a record at every diffuse hit, the first included.
// Photon i draws from its own PCG stream (seed, i), and photons are delivered in index order in
// fixed chunks, so the photon list is identical for any thread count.
// Cost: one intersect per bounce; about 1 / (1 - albedo) bounces per emitted photon.
#pragma once
#include <cstdint>
#include <vector>

#include "tracer/photons/photon.h"
#include "tracer/core/parallel.h"
#include "tracer/core/progress.h"
#include "tracer/core/rng.h"
#include "tracer/scene/scene.h"
#include "tracer/accel/tracer.h"

namespace octgi {

struct PhotonParams {
  std::size_t emitted = 100000;   //!< photon paths to emit
  std::uint64_t seed = 1;         //!< stream seed; photon i uses stream i
  int threads = 0;                //!< 0: all cores
  std::size_t chunk = 16384;      //!< photons per delivery chunk (in index order)
  int max_bounces = 4096;         //!< safety cap for albedo 1; capped paths are counted
  bool store_direct = true;       //!< record the first hit (direct illumination)
  bool progress = true;           //!< progress line on stderr (terminals only)
};

struct PhotonStats {
  std::size_t emitted = 0, stored = 0, capped_paths = 0;
  double seconds = 0;
};

// The probability of emitting from the area lights (against the point lights), by power: a sum
// over every emitting triangle, so computed once per chunk, not once per photon (an emissive
// mesh of 10^5 triangles would otherwise cost 10^5 steps a photon).
inline float area_light_share(const Scene& scene) {
  const float lum_area = luminance(scene.area_light_power()), lum_point = luminance(scene.point_light_power());
  return lum_area / (lum_area + lum_point);
}

// Traces one photon path, appending each diffuse-hit record to out. p_area: area_light_share.
template <Tracer T>
std::size_t trace_photon_path(const Scene& scene, const T& tracer, std::size_t index, const PhotonParams& p,
                              double n_emitted, float p_area, PhotonList& out, bool& capped) {
  Pcg32 rng(p.seed, index);
  Ray ray;
  Rgb power;
  if (rng.uniform() < p_area) {
    // Draws in a stated order (a call's arguments are evaluated in an unspecified one): the order
    // g++ used, so the photons are unchanged, and the same under clang.
    const float u2 = rng.uniform(), u1 = rng.uniform(), u_pick = rng.uniform();
    AreaLightSample ls = scene.sample_area_light(u_pick, u1, u2);
    const float d2 = rng.uniform(), d1 = rng.uniform();
    vec3 d = cosine_direction(ls.normal, d1, d2);
    ray = Ray{offset_origin(ls.position, ls.normal), d, 0.0f, kInf};
    power = ls.emission * (kPi / (ls.pdf_area * p_area * static_cast<float>(n_emitted)));
  } else {
    std::size_t k = std::min<std::size_t>(scene.point_lights.size() * rng.uniform(), scene.point_lights.size() - 1);
    const PointLight& l = scene.point_lights[k];
    float z = 1.0f - 2.0f * rng.uniform(), phi = 2.0f * kPi * rng.uniform();
    float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
    ray = Ray{l.position, vec3(r * std::cos(phi), r * std::sin(phi), z), 0.0f, kInf};
    power = l.intensity * (4.0f * kPi * static_cast<float>(scene.point_lights.size()) /
                           ((1.0f - p_area) * static_cast<float>(n_emitted)));
  }
  std::size_t stored = 0;
  capped = false;
  for (int bounce = 0;; ++bounce) {
    if (bounce >= p.max_bounces) {
      capped = true;
      break;
    }
    Hit hit = tracer.intersect(ray);
    if (!hit.found()) break;
    vec3 n = scene.normals[hit.prim];
    if (glm::dot(n, ray.dir) > 0.0f) n = -n;
    const vec3 pos = scene.point(hit.prim, hit.u, hit.v);
    if (bounce > 0 || p.store_direct) {
      out.push_back(Photon{pos, n, -ray.dir, power, static_cast<std::uint32_t>(bounce)});
      ++stored;
    }
    const Rgb albedo = scene.material(hit.prim).albedo;
    const float survive = max_component(albedo);
    if (!(rng.uniform() < survive)) break;
    power *= albedo / survive;
    const float d2 = rng.uniform(), d1 = rng.uniform();
    ray = Ray{offset_origin(pos, n), cosine_direction(n, d1, d2), 0.0f, kInf};
  }
  return stored;
}

// Photons [lo, hi) into out; returns the number of capped paths. Never inlined, so there is one
// copy of the path arithmetic per tracer type and every consumer gets bit-identical photons
// (inlined into different callers, the compiler may round a last bit differently).
template <Tracer T>
[[gnu::noinline]] std::size_t trace_photon_chunk(const Scene& scene, const T& tracer, std::size_t lo, std::size_t hi,
                                                 const PhotonParams& p, PhotonList& out) {
  std::size_t capped = 0;
  const float p_area = area_light_share(scene);
  for (std::size_t i = lo; i < hi; ++i) {
    bool cap = false;
    trace_photon_path(scene, tracer, i, p, static_cast<double>(p.emitted), p_area, out, cap);
    capped += cap;
  }
  return capped;
}

// Traces p.emitted photons; consume(PhotonList& chunk) is called once per chunk, in
// photon index order, on the calling thread.
template <Tracer T, class Consume>
PhotonStats trace_photons(const Scene& scene, const T& tracer, const PhotonParams& p, Consume&& consume) {
  scene.require_lights();
  PhotonStats stats;
  stats.emitted = p.emitted;
  const int threads = p.threads > 0 ? p.threads : default_threads();
  const std::size_t chunks = (p.emitted + p.chunk - 1) / p.chunk;
  const std::size_t wave = static_cast<std::size_t>(threads) * 4;
  std::vector<PhotonList> buffers(wave);
  std::vector<std::size_t> capped(wave);
  Progress progress("photons", p.emitted, "photons");
  auto t0 = std::chrono::steady_clock::now();
  for (std::size_t first = 0; first < chunks; first += wave) {
    const std::size_t count = std::min(wave, chunks - first);
    parallel_for(count, threads, 1, [&](std::size_t b, std::size_t e, int) {
      for (std::size_t c = b; c < e; ++c) {
        // Traced into a list object in this worker's frame, its storage moved in and out:
        // neighbouring buffers' objects share cache lines, and every photon's push_back
        // writes the list's end pointer.
        PhotonList buf = std::move(buffers[c]);
        buf.clear();
        const std::size_t lo = (first + c) * p.chunk, hi = std::min(p.emitted, lo + p.chunk);
        capped[c] = trace_photon_chunk(scene, tracer, lo, hi, p, buf);
        buffers[c] = std::move(buf);
        if (p.progress) progress.add(hi - lo);
      }
    });
    for (std::size_t c = 0; c < count; ++c) {
      stats.stored += buffers[c].size();
      stats.capped_paths += capped[c];
      consume(buffers[c]);
    }
  }
  if (p.progress) progress.finish();
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

// Convenience: the whole photon list.
template <Tracer T>
PhotonList trace_photon_list(const Scene& scene, const T& tracer, const PhotonParams& p,
                                      PhotonStats* stats_out = nullptr) {
  PhotonList all;
  PhotonStats s = trace_photons(scene, tracer, p, [&](PhotonList& chunk) {
    // Size the list once from the first chunk's photons per path (+5%): growing a list of
    // hundreds of MB by doubling costs more in copies and page faults than tracing some chunks.
    if (all.empty() && p.chunk > 0) {
      const double chunks = std::ceil(static_cast<double>(p.emitted) / static_cast<double>(p.chunk));
      all.reserve(static_cast<std::size_t>(1.05 * chunks * static_cast<double>(chunk.size())) + chunk.size());
    }
    all.insert(all.end(), chunk.begin(), chunk.end());
  });
  if (stats_out) *stats_out = s;
  return all;
}

}  // namespace octgi
