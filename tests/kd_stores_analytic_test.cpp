// kd_knn (all engines), kd_precomputed and reference against the analytic scenes.
// Tolerances (stated): point light, 200 points at incidence <= 63 degrees, k = 1000:
//   |mean signed error| < 1.5% (bias), mean |error| < 5%, max < 20% (the biweight estimate's
//   Poisson noise is sqrt(9/5 / k) = 4.2% at k = 1000).
// Furnace interior (farther than 0.1 from edges): |mean| < 2%, mean |error| < 6%.
// Near edges (within 0.02) the bias is reported, not hidden: the disk overlaps the other wall,
// whose photons the normal test rejects, so the estimate is low by up to about half.
#include <gtest/gtest.h>

#include "stores/kd_knn/kd_knn_store.h"
#include "stores/kd_precomputed/kd_precomputed_store.h"
#include "stores/reference/reference_store.h"
#include "tests/store_checks.h"

namespace octgi {
namespace {

KdKnnParams knn_params(const std::string& engine) {
  KdKnnParams p;
  p.k = 1000;
  p.engine = engine;
  return p;
}

void expect_point_light(const test::ErrorSummary& e) {
  EXPECT_LT(std::abs(e.mean_signed), 0.015);
  EXPECT_LT(e.mean_abs, 0.05);
  EXPECT_LT(e.max_abs, 0.20);
}

void expect_furnace_interior(const test::FurnaceError& e) {
  EXPECT_GT(e.interior.points, 500u);
  EXPECT_LT(std::abs(e.interior.mean_signed), 0.02);
  EXPECT_LT(e.interior.mean_abs, 0.06);
  // The edge bias is real and downward; only check that it is reported with that sign.
  EXPECT_LT(e.edge.mean_signed, 0.0);
}

TEST(KdStoresAnalytic, KdKnnMatchesPointLightOverPlaneForEveryEngine) {
  for (const char* engine : {"own", "nanoflann", "flann"}) {
    KdKnnStore s;
    auto e = test::point_light_error(s, knn_params(engine));
    test::report("point light", (std::string("kd_knn/") + engine).c_str(), e);
    expect_point_light(e);
  }
}

TEST(KdStoresAnalytic, KdPrecomputedMatchesPointLightOverPlane) {
  KdPrecomputedStore s;
  KdPrecomputedParams p;
  p.knn = knn_params("own");
  auto e = test::point_light_error(s, p);
  test::report("point light", "kd_precomputed", e);
  expect_point_light(e);
}

TEST(KdStoresAnalytic, ReferenceMatchesPointLightOverPlane) {
  ReferenceStore s;
  auto e = test::point_light_error(s, knn_params("own"));
  test::report("point light", "reference", e);
  expect_point_light(e);
}

TEST(KdStoresAnalytic, KdKnnMatchesFurnaceInteriorAndReportsEdgeBias) {
  for (const char* engine : {"own", "nanoflann", "flann"}) {
    KdKnnStore s;
    auto e = test::furnace_error(s, knn_params(engine));
    test::report("furnace interior", (std::string("kd_knn/") + engine).c_str(), e.interior);
    test::report("furnace edges", (std::string("kd_knn/") + engine).c_str(), e.edge);
    expect_furnace_interior(e);
  }
}

TEST(KdStoresAnalytic, KdPrecomputedMatchesFurnaceInteriorAndReportsEdgeBias) {
  KdPrecomputedStore s;
  KdPrecomputedParams p;
  p.knn = knn_params("own");
  auto e = test::furnace_error(s, p);
  test::report("furnace interior", "kd_precomputed", e.interior);
  test::report("furnace edges", "kd_precomputed", e.edge);
  expect_furnace_interior(e);
}

TEST(KdStoresAnalytic, PhotonPowerSumsToEmittedPowerOnFirstHits) {
  // Direct photons on the black plane carry the light's power times the solid-angle fraction
  // the plane subtends; all photons from the furnace walls land somewhere (closed cube).
  test::Furnace f = test::furnace();
  double first_hits = 0;
  for (const Photon& p : test::furnace_photons())
    if (p.bounce == 0) first_hits += luminance(p.power);
  EXPECT_NEAR(first_hits, luminance(f.scene.area_light_power()), 1e-3 * first_hits);
}

}  // namespace
}  // namespace octgi
