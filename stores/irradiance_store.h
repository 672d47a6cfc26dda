// The contract every irradiance store meets, checked with static_assert in each store header.
//   build(scene, photons, params) -> BuildStats   (may use all cores; deterministic)
//   irradiance(point, normal) -> Rgb               (const, thread-safe, allocation-free)
// Units: irradiance in W per scene-unit^2 per channel, photon power in W.
// Params structs list their fields once, in visit(v), with defaults and one-line docs; configs
// set them by name through that list (experiments/lib/store_table.h), so adding a parameter is
// one line.
#pragma once
#include <concepts>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "tracer/core/math.h"
#include "tracer/photons/photon.h"
#include "tracer/scene/scene.h"

namespace octgi {

struct BuildStats {
  double build_s = 0;            // balance / precompute / voxelize / splat, whatever the store does
  std::size_t photons_stored = 0;  // photons the store keeps or absorbed
  std::size_t memory_bytes = 0;
  std::string detail;            // store-specific counters, "key=value;..." for the CSV
};

// A visitor sees each parameter as (name, reference, doc).
struct ParamNamePrinter {
  std::string out;
  template <class V>
  void operator()(const char* name, V& value, const char* doc) {
    out += std::string(name) + ": " + doc + "\n";
  }
};

template <class P>
concept StoreParams = std::default_initializable<P> && requires(P p, ParamNamePrinter v) { p.visit(v); };

template <class S>
concept IrradianceStore = requires(S s, const S& cs, const Scene& scene, const PhotonList& photons,
                                   const typename S::Params& params, const vec3& x, const vec3& n) {
  requires StoreParams<typename S::Params>;
  { S::name } -> std::convertible_to<std::string_view>;
  { s.build(scene, photons, params) } -> std::same_as<BuildStats>;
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
