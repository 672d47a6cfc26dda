// kd-tree store behaviour: engines agree with brute force, determinism across thread counts,
// and the hard cases (degenerate photon sets, extreme powers).
#include <gtest/gtest.h>

#include <cstring>

#include "experiments/lib/ray_sets.h"
#include "stores/kd_knn/kd_knn_store.h"
#include "stores/kd_precomputed/kd_precomputed_store.h"
#include "stores/reference/reference_store.h"
#include "tests/store_checks.h"

namespace octgi {
namespace {

PhotonList random_photons(std::size_t n, std::uint64_t seed) {
  PhotonList out(n);
  for (std::size_t i = 0; i < n; ++i) {
    Pcg32 rng(seed, i);
    out[i] = Photon{vec3(rng.uniform(), rng.uniform(), rng.uniform()), vec3(0, 1, 0), vec3(0, 1, 0), Rgb(1e-3f), 0};
  }
  return out;
}

Scene unit_scene() {
  Scene s;
  s.materials.push_back(Material{"w", Rgb(0.5f), Rgb(0.0f)});
  test::add_inward_box(s, vec3(0.0f), vec3(1.0f), 0);
  s.finalize();
  return s;
}

// Neighbour sets equal as sets, allowing swaps among photons at exactly the k-th distance.
void expect_same_neighbours(const PhotonList& photons, const std::vector<std::uint32_t>& got,
                            const std::vector<std::uint32_t>& want, const vec3& q, const char* engine) {
  ASSERT_EQ(got.size(), want.size()) << engine;
  if (want.empty()) return;
  auto d2 = [&](std::uint32_t i) { vec3 d = photons[i].position - q; return glm::dot(d, d); };
  const float kth = d2(want.back());
  std::vector<std::uint32_t> a(got), b(want);
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  std::vector<std::uint32_t> diff;
  std::set_symmetric_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(diff));
  for (std::uint32_t i : diff) EXPECT_EQ(d2(i), kth) << engine << ": photon " << i << " differs, not a tie";
}

void check_engines_against_brute_force(const Scene& scene, const PhotonList& photons,
                                       const std::vector<vec3>& queries) {
  KdKnnParams p;
  p.k = 50;
  p.max_radius = 1e9f;
  ReferenceStore ref;
  ref.build(scene, photons, p);
  for (const char* engine : {"own", "nanoflann", "flann"}) {
    p.engine = engine;
    KdKnnStore s;
    s.build(scene, photons, p);
    for (const vec3& q : queries) expect_same_neighbours(photons, s.neighbours(q, 50), ref.neighbours(q, 50), q, engine);
  }
}

TEST(KdStoresBehaviour, EnginesReturnBruteForceNeighboursOnRandomData) {
  Scene s = unit_scene();
  auto photons = random_photons(20000, 3);
  std::vector<vec3> queries;
  for (int i = 0; i < 300; ++i) {
    Pcg32 rng(9, i);
    queries.push_back(vec3(rng.uniform(), rng.uniform(), rng.uniform()) * 1.2f - 0.1f);
  }
  check_engines_against_brute_force(s, photons, queries);
}

TEST(KdStoresBehaviour, EnginesReturnBruteForceNeighboursOnCornellPhotons) {
  Scene scene = load_scene(test::scene_path("cornell"));
  KdWaldTracer tracer(scene);
  PhotonParams pp;
  pp.emitted = 20000;
  pp.progress = false;
  auto photons = trace_photon_list(scene, tracer, pp);
  std::vector<vec3> queries;
  for (std::size_t i = 0; i < photons.size(); i += photons.size() / 150) queries.push_back(photons[i].position);
  for (const auto& sp : area_samples(scene, 150, 4)) queries.push_back(scene.point(sp.prim, sp.u, sp.v));
  check_engines_against_brute_force(scene, photons, queries);
}

template <class S>
std::vector<Rgb> answers(const S& s, const std::vector<vec3>& pts) {
  std::vector<Rgb> out;
  for (const vec3& p : pts) out.push_back(s.irradiance(p, vec3(0, 1, 0)));
  return out;
}

TEST(KdStoresBehaviour, PhotonsAndStoresAreBitIdenticalForOneAndTwoThreads) {
  Scene scene = load_scene(test::scene_path("cornell"));
  KdWaldTracer tracer(scene);
  PhotonParams pp;
  pp.emitted = 60000;
  pp.chunk = 1000;
  pp.progress = false;
  pp.threads = 1;
  auto one = trace_photon_list(scene, tracer, pp);
  pp.threads = 2;
  auto two = trace_photon_list(scene, tracer, pp);
  ASSERT_EQ(one.size(), two.size());
  ASSERT_EQ(0, std::memcmp(one.data(), two.data(), one.size() * sizeof(Photon)));
  std::vector<vec3> pts;
  for (const auto& sp : area_samples(scene, 500, 1)) pts.push_back(scene.point(sp.prim, sp.u, sp.v));
  KdPrecomputedParams p;
  KdPrecomputedStore a, b;
  a.build(scene, one, p, BuildContext{1});
  b.build(scene, two, p, BuildContext{2});
  auto ea = answers(a, pts), eb = answers(b, pts);
  EXPECT_EQ(0, std::memcmp(ea.data(), eb.data(), ea.size() * sizeof(Rgb)));
}

TEST(KdStoresBehaviour, AllPhotonsAtOnePointGiveNoNanAndNoDivisionByZero) {
  Scene s = unit_scene();
  PhotonList photons(100, Photon{vec3(0.5f), vec3(0, 1, 0), vec3(0, 1, 0), Rgb(1.0f), 0});
  KdKnnParams p;
  for (const char* engine : {"own", "nanoflann", "flann"}) {
    p.engine = engine;
    p.k = 10;
    KdKnnStore st;
    st.build(s, photons, p);
    Rgb at = st.irradiance(vec3(0.5f), vec3(0, 1, 0));  // k-th distance 0: no area, black
    // All neighbours tie at the k-th distance, on the kernel's rim: zero weight, black.
    Rgb near = st.irradiance(vec3(0.5f, 0.5f, 0.51f), vec3(0, 1, 0));
    EXPECT_TRUE(all_finite(at) && all_finite(near)) << engine;
    EXPECT_EQ(at, Rgb(0.0f)) << engine;
    EXPECT_EQ(near, Rgb(0.0f)) << engine;
    // k above the count: the radius is the cap, and the point has full weight.
    p.k = 200;
    st.build(s, photons, p);
    Rgb capped = st.irradiance(vec3(0.5f), vec3(0, 1, 0));
    const float r2 = st.max_radius() * st.max_radius();
    EXPECT_NEAR(capped.r, 100.0f * biweight(0.0f) / r2, 1e-4f * capped.r) << engine;
  }
  KdPrecomputedStore pc;
  pc.build(s, photons, KdPrecomputedParams{});
  EXPECT_TRUE(all_finite(pc.irradiance(vec3(0.5f), vec3(0, 1, 0))));
}

TEST(KdStoresBehaviour, EmptyPhotonListGivesBlack) {
  Scene s = unit_scene();
  PhotonList none;
  for (const char* engine : {"own", "nanoflann", "flann"}) {
    KdKnnParams p;
    p.engine = engine;
    KdKnnStore st;
    BuildStats b = st.build(s, none, p);
    EXPECT_EQ(b.photons_stored, 0u);
    EXPECT_EQ(st.irradiance(vec3(0.5f), vec3(0, 1, 0)), Rgb(0.0f)) << engine;
  }
  KdPrecomputedStore pc;
  pc.build(s, none, KdPrecomputedParams{});
  EXPECT_EQ(pc.irradiance(vec3(0.5f), vec3(0, 1, 0)), Rgb(0.0f));
}

TEST(KdStoresBehaviour, KLargerThanPhotonCountUsesAllPhotonsInTheRadius) {
  Scene s = unit_scene();
  auto photons = random_photons(30, 5);
  KdKnnParams p;
  p.k = 100;
  p.min_photons = 1;
  p.max_radius = 10.0f;  // every photon inside: E = sum P K(d/R) / R^2 with R = 10
  double expect = 0;
  const vec3 q(0.5f);
  for (const Photon& ph : photons) {
    vec3 d = ph.position - q;
    expect += ph.power.r * biweight(glm::dot(d, d) / 100.0f) / 100.0f;
  }
  for (const char* engine : {"own", "nanoflann", "flann"}) {
    p.engine = engine;
    KdKnnStore st;
    st.build(s, photons, p);
    EXPECT_NEAR(st.irradiance(q, vec3(0, 1, 0)).r, expect, 1e-5 * expect) << engine;
  }
}

TEST(KdStoresBehaviour, QueryFarFromEveryPhotonIsBlack) {
  Scene s = unit_scene();
  auto photons = random_photons(1000, 6);
  for (const char* engine : {"own", "nanoflann", "flann"}) {
    KdKnnParams p;
    p.engine = engine;
    KdKnnStore st;
    st.build(s, photons, p);
    EXPECT_EQ(st.irradiance(vec3(50.0f), vec3(0, 1, 0)), Rgb(0.0f)) << engine;
  }
  KdPrecomputedStore pc;
  pc.build(s, photons, KdPrecomputedParams{});
  EXPECT_EQ(pc.irradiance(vec3(50.0f), vec3(0, 1, 0)), Rgb(0.0f));
}

TEST(KdStoresBehaviour, PhotonExactlyOnTheQueryPointCountsWithFullWeight) {
  Scene s = unit_scene();
  auto photons = random_photons(2000, 7);
  const vec3 q = photons[123].position;
  KdKnnParams p;
  p.k = 20;
  p.max_radius = 0.5f;
  KdKnnStore st;
  st.build(s, photons, p);
  auto nb = st.neighbours(q, 20);
  ASSERT_FALSE(nb.empty());
  EXPECT_EQ(nb.front(), 123u);
  Rgb e = st.irradiance(q, vec3(0, 1, 0));
  EXPECT_TRUE(all_finite(e));
  EXPECT_GT(e.r, 0.0f);
  KdPrecomputedParams pp;
  pp.fraction = 1.0f;
  pp.knn = p;
  KdPrecomputedStore pc;
  pc.build(s, photons, pp);
  EXPECT_TRUE(all_finite(pc.irradiance(q, vec3(0, 1, 0))));
}

TEST(KdStoresBehaviour, PowersFromOneMicroToOneMegaWattStayAccurate) {
  Scene s = unit_scene();
  auto photons = random_photons(5000, 8);
  for (std::size_t i = 0; i < photons.size(); ++i) photons[i].power = Rgb(i % 2 ? 1e6f : 1e-6f);
  KdKnnParams p;
  p.k = 200;
  KdKnnStore st;
  ReferenceStore ref;
  st.build(s, photons, p);
  ref.build(s, photons, p);
  for (int i = 0; i < 50; ++i) {
    Pcg32 rng(2, i);
    vec3 q(rng.uniform(), rng.uniform(), rng.uniform());
    Rgb a = st.irradiance(q, vec3(0, 1, 0)), b = ref.irradiance(q, vec3(0, 1, 0));
    ASSERT_TRUE(all_finite(a));
    EXPECT_NEAR(a.r, b.r, 1e-4f * b.r);
  }
}

}  // namespace
}  // namespace octgi
