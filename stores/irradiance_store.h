// The contract every irradiance store meets, checked with static_assert in each store header.
//   S::name                                    the config name
//   S::Params                                  declared once in visit() (stores/params.h)
//   build(scene, photons, params, ctx) -> BuildStats   (ctx.threads cores; deterministic: the
//                                              same answers for any thread count)
//   irradiance(point, normal) -> Rgb           (const, thread-safe, allocation-free)
//   memory_bytes()
// Optional, detected by the harness:
//   irradiance_batch(queries, out, n)          overlapped queries (BatchIrradianceStore)
//   prepare / add_photons / finish             photons added batch by batch while they are
//                                              traced, no photon list (StreamingIrradianceStore)
//   static std::string engine(const Params&)   the CSV's engine column (default "-")
//   static std::vector<Params> bench_variants()  bench_stores' configurations (default: the
//                                              defaults; an empty list: not benchmarked)
// Units: irradiance in W per scene-unit^2 per channel, photon power in W.
#pragma once
#include <concepts>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "stores/params.h"
#include "tracer/core/math.h"
#include "tracer/core/parallel.h"
#include "tracer/photons/photon.h"
#include "tracer/scene/scene.h"

namespace octgi {

struct BuildStats {
  double build_s = 0;            // balance / precompute / voxelize / splat, whatever the store does
  std::size_t photons_stored = 0;  // photons the store keeps or absorbed
  std::size_t memory_bytes = 0;
  std::string detail;            // store-specific counters, "key=value;..." for the CSV
};

// What the harness, not the store's parameters, decides about a build.
struct BuildContext {
  int threads = 0;  //!< build threads, 0: all cores
  int thread_count() const { return threads > 0 ? threads : default_threads(); }
};

template <class S>
concept IrradianceStore = requires(S s, const S& cs, const Scene& scene, const PhotonList& photons,
                                   const typename S::Params& params, const BuildContext& ctx, const vec3& x,
                                   const vec3& n) {
  requires StoreParams<typename S::Params>;
  { S::name } -> std::convertible_to<std::string_view>;
  { s.build(scene, photons, params, ctx) } -> std::same_as<BuildStats>;
  { cs.irradiance(x, n) } -> std::same_as<Rgb>;
  { cs.memory_bytes() } -> std::convertible_to<std::size_t>;
};

// A query point with its surface normal (the side the query looks from).
struct QueryPoint {
  vec3 position, normal;
};

// Optional batched queries (a store may overlap the memory latency of many descents).
template <class S>
concept BatchIrradianceStore = IrradianceStore<S> && requires(const S& cs, const QueryPoint* q, Rgb* out, std::size_t n) {
  { cs.irradiance_batch(q, out, n) } -> std::same_as<void>;
};

// Photons added batch by batch as they are traced (in photon order), so no photon list exists:
// prepare (e.g. voxelize), add_photons per batch, finish. The result equals build() on the
// concatenated batches.
template <class S>
concept StreamingIrradianceStore =
    IrradianceStore<S> && requires(S s, const Scene& scene, const typename S::Params& params, const BuildContext& ctx,
                                   const PhotonList& batch) {
      s.prepare(scene, params, ctx);
      s.add_photons(batch);
      { s.finish() } -> std::same_as<BuildStats>;
    };

// The CSV's engine column of a store and its parameters.
template <IrradianceStore S>
std::string engine_label(const typename S::Params& p) {
  if constexpr (requires { { S::engine(p) } -> std::convertible_to<std::string>; }) return S::engine(p);
  else return "-";
}

// The configurations bench_stores measures.
template <IrradianceStore S>
std::vector<typename S::Params> bench_variants() {
  if constexpr (requires { { S::bench_variants() } -> std::convertible_to<std::vector<typename S::Params>>; })
    return S::bench_variants();
  else return {typename S::Params{}};
}

// A loop of single queries: f(lookup), lookup(x, n) answering as store.irradiance(x, n), bit for
// bit. A store with lookup modes may define with_single_lookup(f) and pass f a lookup per mode:
// the mode is then chosen once for the loop, not once per query (explicit loop unswitching, which
// the compiler does not do for a loop this size), and the loop keeps that mode's constants in
// registers. Still one query at a time: nothing is prefetched or reordered.
template <IrradianceStore S, class F>
void with_single_lookup(const S& store, F&& f) {
  if constexpr (requires { store.with_single_lookup(f); }) store.with_single_lookup(f);
  else f([&store](const vec3& x, const vec3& n) { return store.irradiance(x, n); });
}

// Queries n points through the store's batch path if it has one, one by one otherwise.
template <IrradianceStore S>
void query_batch(const S& store, const QueryPoint* q, Rgb* out, std::size_t n) {
  if constexpr (BatchIrradianceStore<S>) {
    store.irradiance_batch(q, out, n);
  } else {
    for (std::size_t i = 0; i < n; ++i) out[i] = store.irradiance(q[i].position, q[i].normal);
  }
}

}  // namespace octgi
