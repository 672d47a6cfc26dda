// Store error over photon seeds: a synthetic store of known bias and known noise is split into
// exactly that bias^2 and variance; the reference's own noise is measured and kept out of the
// bias; bins follow the mean kernel radius; the t quantile is right. Also the points the split
// is taken at: gather hits and their two-half reference.
#include <gtest/gtest.h>

#include <cmath>

#include "experiments/lib/store_error_seeds.h"
#include "tests/test_util.h"
#include "tests/store_checks.h"

namespace octgi {
namespace {

double normal_draw(Pcg32& rng) {  // Box-Muller, one of the pair
  const double u1 = std::max(1e-12, static_cast<double>(rng.uniform())), u2 = rng.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

// n points with references in [0.5, 2], all interior (no geometry within reach).
std::vector<ReferencePoint> synthetic_points(std::size_t n, Pcg32& rng) {
  std::vector<ReferencePoint> pts;
  for (std::size_t i = 0; i < n; ++i)
    pts.push_back(ReferencePoint{vec3(static_cast<float>(i), 0, 0), vec3(0, 1, 0), Rgb(0.5f + 1.5f * rng.uniform()),
                                 false, kInf});
  return pts;
}

// Estimates r (1 + b) + sigma r z at every point for one seed.
StoreEstimates biased_noisy(const std::vector<double>& truth, double b, double sigma, Pcg32& rng) {
  StoreEstimates e;
  for (double r : truth) {
    e.luminance.push_back(r * (1 + b) + sigma * r * normal_draw(rng));
    e.radius.push_back(1.0f);
  }
  return e;
}

// sum_i r_i^2 / (r_i^2 + eps) / n: what a relative error of 1 contributes, for the eps of relMSE.
double relative_weight(const std::vector<double>& r) {
  double mean = 0, w = 0;
  for (double x : r) mean += x;
  mean /= static_cast<double>(r.size());
  for (double x : r) w += x * x / (x * x + relmse_eps(mean));
  return w / static_cast<double>(r.size());
}

TEST(SeedDecomposition, KnownBiasAndNoiseAreSplitIntoBias2AndVariance) {
  Pcg32 rng(7, 1);
  const auto pts = synthetic_points(2000, rng);
  std::vector<double> truth;
  for (const auto& p : pts) truth.push_back(luminance(p.irradiance));
  const double b = 0.05, sigma = 0.1, w = relative_weight(truth);
  SeedDecomposition split(pts, 10.0f);
  for (int seed = 0; seed < 8; ++seed) split.add(biased_noisy(truth, b, sigma, rng));
  const SeedErrorSplit e = split.split(-1);
  EXPECT_EQ(e.seeds, 8u);
  EXPECT_EQ(e.points, 2000u);
  // The parts add up to the total exactly; each lies within its interval of the truth, and the
  // interval is tight enough to tell bias from noise (0.0025 vs 0.01).
  EXPECT_NEAR(e.bias2.mean + e.variance.mean + e.reference.mean, e.relmse.mean, 1e-12);
  EXPECT_NEAR(e.bias2.mean, b * b * w, 1.5 * e.bias2.ci95);
  EXPECT_NEAR(e.variance.mean, sigma * sigma * w, 1.5 * e.variance.ci95);
  EXPECT_LT(e.bias2.ci95, 0.2 * b * b);
  EXPECT_NEAR(e.bias.mean, b, 3 * e.bias.ci95);
  EXPECT_EQ(e.reference.mean, 0.0);
}

TEST(SeedDecomposition, ReferenceNoiseIsMeasuredAndKeptOutOfTheBias) {
  Pcg32 rng(11, 2);
  auto pts = synthetic_points(2000, rng);
  std::vector<double> truth;
  for (auto& p : pts) {
    truth.push_back(luminance(p.irradiance));
    // A reference with relative noise 0.1, its variance recorded as the two halves would.
    const double tau = 0.1 * truth.back();
    p.irradiance = Rgb(static_cast<float>(truth.back() + tau * normal_draw(rng)));
    p.variance = tau * tau;
  }
  SeedDecomposition split(pts, 10.0f);
  for (int seed = 0; seed < 8; ++seed) split.add(biased_noisy(truth, 0.0, 0.05, rng));  // unbiased store
  const SeedErrorSplit e = split.split(-1);
  // Against the noisy reference the store looks biased by ~0.01; with the reference's noise
  // measured, the bias^2 left is zero within its interval.
  EXPECT_GT(e.reference.mean, 0.005);
  EXPECT_LT(std::abs(e.bias2.mean), 2 * e.bias2.ci95);
  EXPECT_LT(std::abs(e.bias2.mean), 0.2 * e.reference.mean);
}

TEST(SeedDecomposition, BinsUseTheMeanRadiusAndUnreachablePointsAreCountedApart) {
  std::vector<ReferencePoint> pts;
  // Edge distance 1.5: within one radius when the radius is 2, between one and three when 1.
  for (int i = 0; i < 4; ++i) pts.push_back(ReferencePoint{vec3(i, 0, 0), vec3(0, 1, 0), Rgb(1.0f), true, 1.5f});
  pts.push_back(ReferencePoint{vec3(9, 0, 0), vec3(0, 1, 0), Rgb(0.0f), false, kInf});  // unreachable
  SeedDecomposition split(pts, 100.0f);
  split.add(StoreEstimates{{1.2, 1.2, 1.2, 1.2, 0.3}, {1.0f, 1.0f, 1.0f, 1.0f, 1.0f}});
  split.add(StoreEstimates{{1.2, 1.2, 1.2, 1.2, 0.1}, {3.0f, 3.0f, 3.0f, 3.0f, 3.0f}});  // mean radius 2
  EXPECT_EQ(split.split(0).points, 4u);
  EXPECT_EQ(split.split(1).points, 0u);
  EXPECT_EQ(split.split(-1).points, 4u);
  EXPECT_EQ(split.unreachable(), 1u);
  EXPECT_NEAR(split.leak(), 0.2, 1e-9);  // mean answer 0.2 where the reference is 0, reference mean 1
  EXPECT_NEAR(split.split(-1).bias2.mean, 0.04 / 1.01, 1e-9);  // no variance: all bias
  EXPECT_NEAR(split.split(-1).variance.mean, 0.0, 1e-12);
}

TEST(SeedDecomposition, StudentQuantileMatchesTablesAndApproachesTheNormal) {
  EXPECT_NEAR(student_t975(1), 12.706, 1e-3);
  EXPECT_NEAR(student_t975(7), 2.365, 1e-3);
  EXPECT_NEAR(student_t975(40), 2.021, 1e-3);
  EXPECT_NEAR(student_t975(120), 1.980, 1e-3);
  EXPECT_LT(student_t975(31), student_t975(30));
  EXPECT_NEAR(student_t975(1000000), 1.95996, 1e-4);
}

TEST(GatherHitPoints, AreDeterministicOnSurfacesAndTheirReferenceNoiseIsCalibrated) {
  Scene scene = load_scene(test::scene_path("cornell"));
  KdWaldTracer tracer(scene);
  const auto a = gather_hit_points(scene, tracer, 32, 32, 300, 5, 2);
  const auto b = gather_hit_points(scene, tracer, 32, 32, 300, 5, 1);
  ASSERT_EQ(a.size(), 300u);
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].position, b[i].position);  // any thread count
    EXPECT_NEAR(glm::length(a[i].normal), 1.0f, 1e-4f);
    const vec3 lo = scene.bounds.lo - vec3(1e-3f), hi = scene.bounds.hi + vec3(1e-3f);
    EXPECT_TRUE(glm::all(glm::greaterThanEqual(a[i].position, lo)) && glm::all(glm::lessThanEqual(a[i].position, hi)));
  }
  // The two halves' variance predicts how far two independent references differ.
  const auto r1 = reference_points_at(scene, tracer, a, 64, 1, 2), r2 = reference_points_at(scene, tracer, a, 64, 2, 2);
  double predicted = 0, observed = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double d = luminance(r1[i].irradiance) - luminance(r2[i].irradiance);
    observed += d * d / 2;
    predicted += (r1[i].variance + r2[i].variance) / 2;
  }
  std::printf("reference variance: predicted %.4g, observed %.4g\n", predicted / a.size(), observed / a.size());
  EXPECT_NEAR(predicted / observed, 1.0, 0.35);
}

}  // namespace
}  // namespace octgi
