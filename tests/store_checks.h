// Store-generic analytic checks: build any IrradianceStore from the analytic scenes' photons and
// compare its irradiance with the exact answer. Used by every store's tests.
#pragma once
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "stores/irradiance_store.h"
#include "tests/analytic_scenes.h"

namespace octgi::test {

struct ErrorSummary {
  double mean_signed = 0;  // mean of (estimate - exact) / exact
  double mean_abs = 0;
  double max_abs = 0;
  std::size_t points = 0;
  void add(double rel) {
    mean_signed += rel;
    mean_abs += std::abs(rel);
    max_abs = std::max(max_abs, std::abs(rel));
    ++points;
  }
  void finish() {
    if (points) mean_signed /= points, mean_abs /= points;
  }
};

// Photons of the point light over the black plane (direct only, the plane absorbs everything).
inline const PhotonList& point_light_photons() {
  static const PhotonList photons = [] {
    PointLightPlane p = point_light_plane();
    KdWaldTracer tracer(p.scene);
    PhotonParams pp;
    pp.emitted = 1000000;
    pp.seed = 42;
    pp.progress = false;
    return trace_photon_list(p.scene, tracer, pp);
  }();
  return photons;
}

inline const PhotonList& furnace_photons() {
  static const PhotonList photons = [] {
    Furnace f = furnace();
    KdWaldTracer tracer(f.scene);
    PhotonParams pp;
    pp.emitted = 400000;
    pp.seed = 43;
    pp.progress = false;
    return trace_photon_list(f.scene, tracer, pp);
  }();
  return photons;
}

// Points at distance 0..2 from the foot of the light (incidence up to 63 degrees).
template <IrradianceStore S>
ErrorSummary point_light_error(S& store, const typename S::Params& params) {
  PointLightPlane p = point_light_plane();
  store.build(p.scene, point_light_photons(), params);
  ErrorSummary e;
  for (int i = 0; i < 200; ++i) {
    Pcg32 rng(7, i);
    float r = 2.0f * std::sqrt(rng.uniform()), a = 2.0f * kPi * rng.uniform();
    vec3 x(r * std::cos(a), 0.0f, r * std::sin(a));
    e.add(luminance(store.irradiance(x, vec3(0, 1, 0))) / p.exact(x) - 1.0);
  }
  e.finish();
  return e;
}

struct FurnaceError {
  ErrorSummary interior, edge;  // interior: farther than 0.1 from every edge; edge: within 0.02
};

template <IrradianceStore S>
FurnaceError furnace_error(S& store, const typename S::Params& params) {
  Furnace f = furnace();
  store.build(f.scene, furnace_photons(), params);
  FurnaceError e;
  for (const auto& q : furnace_points(4000, 11)) {
    double rel = luminance(store.irradiance(q.position, q.normal)) / f.exact() - 1.0;
    float d = Furnace::edge_distance(q.position);
    if (d > 0.1f) e.interior.add(rel);
    else if (d < 0.02f) e.edge.add(rel);
  }
  e.interior.finish();
  e.edge.finish();
  return e;
}

// The batch path of `one` answers each point as its single query does, and `two` (the same store
// built another way, e.g. with another thread count) gives the same answers bit for bit.
template <class S>
void expect_batch_single_and_other_agree(const S& one, const S& two, const std::vector<QueryPoint>& q) {
  std::vector<Rgb> batch(q.size());
  one.irradiance_batch(q.data(), batch.data(), q.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    const Rgb a = one.irradiance(q[i].position, q[i].normal), b = two.irradiance(q[i].position, q[i].normal);
    ASSERT_EQ(a, batch[i]) << i;
    ASSERT_EQ(a, b) << i;
  }
}

// The answers of one loop of single queries through with_single_lookup (the store's lookup
// mode chosen once for the loop), in order.
template <class S>
std::vector<Rgb> single_lookup_answers(const S& store, const std::vector<QueryPoint>& q) {
  std::vector<Rgb> out;
  out.reserve(q.size());
  with_single_lookup(store, [&](const auto& lookup) {
    for (const QueryPoint& p : q) out.push_back(lookup(p.position, p.normal));
  });
  return out;
}

inline void report(const char* what, const char* store, const ErrorSummary& e) {
  std::printf("%-22s %-28s points %4zu  mean %+7.3f%%  mean|.| %6.3f%%  max|.| %6.3f%%\n", what, store, e.points,
              100 * e.mean_signed, 100 * e.mean_abs, 100 * e.max_abs);
}

}  // namespace octgi::test
