// kd_precomputed store; see kd_precomputed_store.h.
#include "stores/kd_precomputed/kd_precomputed_store.h"

#include <chrono>
#include <stdexcept>

#include "tracer/core/parallel.h"

namespace octgi {

BuildStats KdPrecomputedStore::build(const Scene& scene, const PhotonList& photons, const Params& params,
                                     const BuildContext& ctx) {
  validate_params(params);
  auto t0 = std::chrono::steady_clock::now();
  KdKnnStore knn;
  BuildStats knn_stats = knn.build(scene, photons, params.knn, ctx);
  auto t1 = std::chrono::steady_clock::now();
  // Evenly spaced selection: photon i is chosen when floor((i + 1) f) > floor(i f).
  big_vector<std::uint32_t> chosen;
  const double f = params.fraction;
  for (std::size_t i = 0; i < photons.size(); ++i)
    if (std::floor((i + 1) * f) > std::floor(i * f)) chosen.push_back(static_cast<std::uint32_t>(i));
  // estimate_from = unselected: the photons not chosen, their power scaled by 1 / (1 - fraction)
  // to carry the whole flux. A point's estimate then does not share photons with the choice of
  // points, so the nearest-point lookup cannot favour points whose estimate reads low.
  KdKnnStore unselected;
  const bool use_unselected = params.estimate_from == "unselected";
  if (use_unselected) {
    PhotonList rest;
    std::size_t next = 0;
    for (std::size_t i = 0; i < photons.size(); ++i) {
      if (next < chosen.size() && chosen[next] == i) {
        ++next;
        continue;
      }
      Photon p = photons[i];
      p.power /= static_cast<float>(1.0 - f);
      rest.push_back(p);
    }
    unselected.build(scene, rest, params.knn, ctx);
  }
  big_vector<Rgb> e(chosen.size());
  const int threads = ctx.thread_count();
  const bool leave_one_out = params.estimate_from == "all_but_self";
  parallel_for(chosen.size(), threads, 1024, [&](std::size_t b, std::size_t end, int) {
    for (std::size_t i = b; i < end; ++i) {
      const Photon& p = photons[chosen[i]];
      e[i] = use_unselected  ? unselected.irradiance(p.position, p.normal)
             : leave_one_out ? knn.irradiance_without(p.position, p.normal, chosen[i])
                             : knn.irradiance(p.position, p.normal);
    }
  });
  auto t2 = std::chrono::steady_clock::now();
  big_vector<vec3> pts(chosen.size());
  for (std::size_t i = 0; i < chosen.size(); ++i) pts[i] = photons[chosen[i]].position;
  big_vector<std::uint32_t> order = tree_.build(pts, threads);
  normals_.resize(order.size());
  irradiance_.resize(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    normals_[i] = photons[chosen[order[i]]].normal;
    irradiance_[i] = e[order[i]];
  }
  const float radius = params.lookup_radius > 0 ? params.lookup_radius : knn.max_radius();
  max_d2_ = radius * radius;
  lookup_cos_ = params.lookup_cos;
  auto t3 = std::chrono::steady_clock::now();
  auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
  BuildStats s;
  s.build_s = secs(t0, t3);
  s.photons_stored = photons.size();
  s.memory_bytes = memory_bytes();
  s.detail = "balance_s=" + std::to_string(secs(t0, t1)) + ";precompute_s=" + std::to_string(secs(t1, t2)) +
             ";lookup_build_s=" + std::to_string(secs(t2, t3)) + ";precomputed_points=" + std::to_string(chosen.size()) +
             ";knn_memory_bytes=" + std::to_string(knn_stats.memory_bytes);
  return s;
}

}  // namespace octgi
