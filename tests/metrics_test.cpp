// The one error definition (experiments/lib/metrics.h) on images and points with known answers,
// and store-level error (experiments/lib/store_error.h) on a synthetic store of known bias.
#include <gtest/gtest.h>

#include <cmath>

#include "experiments/lib/metrics.h"
#include "experiments/lib/store_error.h"
#include "tracer/core/rng.h"

namespace octgi {
namespace {

Image constant(int w, int h, Rgb c) {
  Image img(w, h);
  for (Rgb& p : img.pixels) p = c;
  return img;
}

TEST(Metrics, IdenticalImagesHaveZeroErrorAndBias) {
  const Image a = constant(8, 8, Rgb(0.3f, 0.5f, 0.7f));
  const ImageError e = image_error(a, a);
  EXPECT_EQ(e.relmse, 0.0);
  EXPECT_EQ(e.relmse_trimmed, 0.0);
  EXPECT_EQ(e.bias, 0.0);
  EXPECT_EQ(e.pixels, 64u);
}

TEST(Metrics, BlackPixelsCountOnlyWhereTheReferenceIsLitAndUnmasked) {
  Image img = constant(8, 8, Rgb(0.2f));
  Image ref = constant(4, 4, Rgb(0.2f));
  ref.at(3, 3) = Rgb(0.0f);      // black in the reference too: not counted
  img.at(6, 6) = img.at(7, 7) = Rgb(0.0f);
  img.at(0, 0) = Rgb(0.0f);      // lit reference pixel (0, 0): counted
  img.at(2, 0) = Rgb(0.0f, 0.0f, 1e-30f);  // not exactly black: not counted
  img.at(4, 0) = Rgb(0.0f);      // reference pixel (2, 0) masked: not counted
  std::vector<std::uint8_t> mask(16, 0);
  mask[2] = 1;
  EXPECT_EQ(black_where_lit(img, ref, 2, mask), 1u);
  EXPECT_EQ(black_where_lit(img, ref, 2), 2u);
  EXPECT_THROW(black_where_lit(img, ref, 3), std::invalid_argument);
}

TEST(Metrics, BoxDownscaleAveragesEachBlockInPixelOrder) {
  Image img(4, 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) img.at(x, y) = Rgb(static_cast<float>(x + 4 * y), 1.0f, static_cast<float>(x));
  const Image half = box_downscale(img, 2);
  ASSERT_EQ(half.width, 2);
  ASSERT_EQ(half.height, 1);
  EXPECT_EQ(half.at(0, 0).r, (0 + 1 + 4 + 5) / 4.0f);  // the left 2 x 2 block
  EXPECT_EQ(half.at(1, 0).r, (2 + 3 + 6 + 7) / 4.0f);
  EXPECT_EQ(half.at(1, 0).b, (2 + 3 + 2 + 3) / 4.0f);
  EXPECT_EQ(half.at(0, 0).g, 1.0f);
  EXPECT_EQ(box_downscale(img, 1).pixels, img.pixels);  // f = 1: unchanged
}

TEST(Metrics, UniformTenPercentExcessGivesTheClosedFormRelMseAndBias) {
  // x = 1.1 r, r constant: term = (0.1 r)^2 / (r^2 + 0.01 r^2) = 0.01 / 1.01; bias = +0.1.
  const Image ref = constant(10, 10, Rgb(2.0f));
  const Image img = constant(10, 10, Rgb(2.2f));
  const ImageError e = image_error(img, ref);
  EXPECT_NEAR(e.relmse, 0.01 / 1.01, 1e-6);
  EXPECT_NEAR(e.bias, 0.1, 1e-6);
  EXPECT_NEAR(e.rmse, 0.2, 1e-6);
}

TEST(Metrics, RelMseIsScaleFree) {
  Image ref(16, 16), img(16, 16);
  for (std::size_t i = 0; i < ref.pixels.size(); ++i) {
    ref.pixels[i] = Rgb(0.01f + 0.1f * static_cast<float>(i % 7));
    img.pixels[i] = ref.pixels[i] * (1.0f + 0.05f * static_cast<float>(i % 3));
  }
  const ImageError small = image_error(img, ref);
  for (Rgb& p : ref.pixels) p *= 1000.0f;
  for (Rgb& p : img.pixels) p *= 1000.0f;
  const ImageError large = image_error(img, ref);
  EXPECT_NEAR(large.relmse / small.relmse, 1.0, 1e-5);
  EXPECT_NEAR(large.bias, small.bias, 1e-6);
}

TEST(Metrics, TrimmedRelMseDropsOneFireflyButTheMeanKeepsIt) {
  const Image ref = constant(40, 40, Rgb(1.0f));  // 4800 samples: the trim drops the top 4
  Image img = ref;
  img.at(3, 5) = Rgb(100.0f);
  const ImageError e = image_error(img, ref);
  EXPECT_NEAR(e.relmse, 3 * 99.0 * 99.0 / 1.01 / 4800.0, 1e-3);
  EXPECT_EQ(e.relmse_trimmed, 0.0);
}

TEST(Metrics, MaskedPixelsAreNotCompared) {
  const Image ref = constant(4, 4, Rgb(1.0f));
  Image img = ref;
  img.at(1, 1) = Rgb(50.0f);
  std::vector<std::uint8_t> mask(16, 0);
  mask[1 * 4 + 1] = 1;
  const ImageError e = image_error(img, ref, mask);
  EXPECT_EQ(e.relmse, 0.0);
  EXPECT_EQ(e.pixels, 15u);
}

TEST(Metrics, BlackReferenceGivesNoNan) {
  const Image ref = constant(4, 4, Rgb(0.0f));
  const ImageError same = image_error(ref, ref);
  EXPECT_EQ(same.relmse, 0.0);
  const ImageError lit = image_error(constant(4, 4, Rgb(1.0f)), ref);
  EXPECT_TRUE(std::isfinite(lit.relmse));
  EXPECT_EQ(lit.relmse, 1.0);
}

TEST(Metrics, DifferentSizesAreRefused) {
  EXPECT_THROW(image_error(constant(4, 4, Rgb(1.0f)), constant(4, 5, Rgb(1.0f))), std::invalid_argument);
}

// A store that answers a fixed multiple of the known reference at each point, and 0.5 where
// the reference is 0 (a leak).
struct ScaledStore {
  struct Params {
    template <class V>
    void visit(V&) {}
  };
  static constexpr std::string_view name = "scaled";
  const std::vector<ReferencePoint>* points = nullptr;
  float scale = 1.0f;
  BuildStats build(const Scene&, const PhotonList&, const Params&, const BuildContext& = {}) { return {}; }
  Rgb irradiance(const vec3& x, const vec3&) const {
    for (const auto& p : *points)
      if (p.position == x) return p.irradiance == Rgb(0.0f) ? Rgb(0.5f) : p.irradiance * scale;
    return Rgb(0.0f);
  }
  std::size_t memory_bytes() const { return 0; }
};
static_assert(IrradianceStore<ScaledStore>);

TEST(StoreErrorMetric, KnownBiasAndUnreachablePointsAreReportedApart) {
  std::vector<ReferencePoint> pts;
  for (int i = 0; i < 100; ++i)
    pts.push_back(ReferencePoint{vec3(static_cast<float>(i), 0, 0), vec3(0, 1, 0), Rgb(i < 90 ? 1.0f : 0.0f), i % 2 == 0});
  ScaledStore store;
  store.points = &pts;
  store.scale = 1.2f;
  const StoreError e = store_error(store, pts);
  EXPECT_EQ(e.unreachable, 10u);
  EXPECT_EQ(e.reachable.samples, 90u);
  EXPECT_NEAR(e.reachable.bias, 0.2, 1e-6);
  EXPECT_NEAR(e.reachable.relmse, 0.04 / 1.01, 1e-6);
  EXPECT_NEAR(e.bias_interior, 0.2, 1e-6);
  EXPECT_NEAR(e.bias_edges, 0.2, 1e-6);
  EXPECT_NEAR(e.leak, 0.5, 1e-6);  // mean answer 0.5 at unreachable points, reference mean 1
}

}  // namespace
}  // namespace octgi

namespace octgi {
namespace {

// Synthetic renders of known bias b and known noise sigma (relative): each pixel of a run is
// r (1 + b) + r sigma z, z = +-1 in a fixed pattern, the other seed's z independent of it, and
// a converged render has the bias and 1/16 of the noise variance. Then noise = sigma^2 / 1.01,
// store = b^2 / 1.01, and the decomposition recovers both.
TEST(ErrorDecomposition, SyntheticStoreOfKnownBiasAndNoiseIsRecovered) {
  const int w = 64, h = 64;
  const double b = 0.05, sigma = 0.1;
  Image ref(w, h), run(w, h), other(w, h), conv(w, h);
  Pcg32 rng(3, 4);
  for (std::size_t i = 0; i < ref.pixels.size(); ++i) {
    const float r = 1.0f;
    auto z = [&] { return rng.uniform() < 0.5f ? -1.0f : 1.0f; };
    ref.pixels[i] = Rgb(r);
    run.pixels[i] = Rgb(r * (1 + b) + r * sigma * z());
    other.pixels[i] = Rgb(r * (1 + b) + r * sigma * z());
    conv.pixels[i] = Rgb(r * (1 + b) + r * sigma / 4 * z());
  }
  const ErrorDecomposition d = decompose_error(run, other, conv, 1.0 / 16.0, ref, 0.0);
  EXPECT_NEAR(d.noise, sigma * sigma / 1.01, 0.1 * sigma * sigma);
  EXPECT_NEAR(d.store, b * b / 1.01, 0.1 * b * b);
  EXPECT_NEAR(d.total, d.store + d.noise, 0.15 * d.total);
}

}  // namespace
}  // namespace octgi

#include "tests/analytic_scenes.h"

namespace octgi {
namespace {

// reference_points on the furnace, whose irradiance is pi Le / (1 - rho) everywhere: every
// point's MIS estimate is near it, and the edge probe flags exactly the points near an edge.
TEST(StoreErrorMetric, ReferencePointsMatchTheFurnaceAndFlagEdges) {
  const test::Furnace f = test::furnace();
  const KdWaldTracer tracer(f.scene);
  const auto pts = reference_points(f.scene, tracer, 200, 256, 7, 2);
  ASSERT_EQ(pts.size(), 200u);
  double mean = 0;
  std::size_t near = 0, far = 0;
  for (const ReferencePoint& p : pts) {
    const double rel = luminance(p.irradiance) / f.exact() - 1.0;
    mean += rel;
    EXPECT_LT(std::abs(rel), 0.15) << "point " << p.position.x << " " << p.position.y << " " << p.position.z;
    const float d = test::Furnace::edge_distance(p.position);
    // The probe reaches 2% of the diagonal (0.035) along 8 tangent directions.
    if (d < 0.02f) {
      EXPECT_TRUE(p.near_edge) << d;
      ++near;
    }
    if (d > 0.05f) {
      EXPECT_FALSE(p.near_edge) << d;
      ++far;
    }
  }
  EXPECT_LT(std::abs(mean / pts.size()), 0.01);
  EXPECT_GT(near, 5u);
  EXPECT_GT(far, 100u);
}

}  // namespace
}  // namespace octgi

namespace octgi {
namespace {

// Store error binned by the distance to other geometry in units of the store's kernel radius:
// a store that reads 50% high within one radius of an edge, 10% high within three, exact
// beyond, gives those biases per bin; a point the probes could not place is left out.
struct EdgeBiasedStore {
  struct Params {
    template <class V>
    void visit(V&) {}
  };
  static constexpr std::string_view name = "edge_biased";
  BuildStats build(const Scene&, const PhotonList&, const Params&, const BuildContext& = {}) { return {}; }
  Rgb irradiance(const vec3& x, const vec3&) const { return Rgb(x.x < 1 ? 1.5f : x.x < 3 ? 1.1f : 1.0f); }
  float kernel_radius_at(const vec3&) const { return 2.0f; }
  std::size_t memory_bytes() const { return 0; }
};
static_assert(IrradianceStore<EdgeBiasedStore>);

TEST(StoreErrorMetric, BinsByEdgeDistanceInKernelRadiiSeparateBoundaryBias) {
  std::vector<ReferencePoint> pts;
  // x carries the distance in radii (the store reads it back); edge_distance = x * radius.
  for (float units : {0.5f, 0.9f, 1.5f, 2.5f, 4.0f, 8.0f})
    pts.push_back(ReferencePoint{vec3(units, 0, 0), vec3(0, 1, 0), Rgb(1.0f), false, 2.0f * units});
  pts.push_back(ReferencePoint{vec3(9, 0, 0), vec3(0, 1, 0), Rgb(1.0f), false, kInf});  // nothing within reach
  const EdgeBiasedStore store;
  auto radius = [&](const vec3& x) { return kernel_radius_at(store, x, [](const vec3&) { return -1.0f; }); };
  const StoreError far_reach = store_error(store, pts, radius, 100.0f);
  EXPECT_EQ(far_reach.bins[0].samples, 2u);
  EXPECT_EQ(far_reach.bins[1].samples, 2u);
  EXPECT_EQ(far_reach.bins[2].samples, 3u);
  EXPECT_NEAR(far_reach.bins[0].bias, 0.5, 1e-6);
  EXPECT_NEAR(far_reach.bins[1].bias, 0.1, 1e-6);
  EXPECT_NEAR(far_reach.bins[2].bias, 0.0, 1e-6);
  // Probes that reach less than 3 radii cannot call "nothing found" far: that point is left out.
  const StoreError short_reach = store_error(store, pts, radius, 5.0f);
  EXPECT_EQ(short_reach.bins[2].samples, 2u);
  EXPECT_EQ(short_reach.reachable.samples, 7u);
}

}  // namespace
}  // namespace octgi
