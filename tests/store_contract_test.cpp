// The typed suite every registered store passes (stores/store_list.h): a store added to the
// registry is checked here with no test code of its own. All at the store's default parameters,
// against the analytic scenes of tests/analytic_scenes.h (exact irradiance known):
//   furnace interior (farther than 0.1 from every edge, ~2500 points): |mean signed error| < 5%
//     (every store is meant to be unbiased away from edges) and mean |error| < 60% (the
//     defaults trade noise for speed; octree_splat's default filter holds only a few photons
//     at this photon count, its noise is the largest);
//   point light over a plane (200 points within 2 heights of the light's foot): the same bounds;
//   batch queries (query_batch) and a loop of single lookups (with_single_lookup) bit-identical
//     to single queries;
//   1 and 2 build threads bit-identical answers; a streaming store's chunk-by-chunk build
//     bit-identical to its list build (the furnace's photons fit one octree_splat stream pass;
//     across passes the sums differ by rounding only: OctreeHardCases.SplatsAreBitIdentical...);
//   the declared defaults pass their own ranges, and --describe lists every parameter.
#include <gtest/gtest.h>

#include <cstring>

#include "experiments/lib/store_table.h"
#include "tests/store_checks.h"

namespace octgi {
namespace {

template <class List>
struct GtestTypes;
template <class... S>
struct GtestTypes<StoreList<S...>> {
  using type = ::testing::Types<S...>;
};

struct StoreName {
  template <class S>
  static std::string GetName(int) {
    return std::string(S::name);
  }
};

template <class S>
class StoreContract : public ::testing::Test {};
TYPED_TEST_SUITE(StoreContract, GtestTypes<AllStores>::type, StoreName);

constexpr double kMaxMeanBias = 0.05, kMaxMeanAbs = 0.60;

std::vector<QueryPoint> furnace_queries(std::size_t n) {
  std::vector<QueryPoint> q;
  for (const auto& p : test::furnace_points(n, 23)) q.push_back(QueryPoint{p.position, p.normal});
  return q;
}

template <class S>
std::vector<Rgb> answers(const S& store, const std::vector<QueryPoint>& q) {
  std::vector<Rgb> out;
  for (const QueryPoint& p : q) out.push_back(store.irradiance(p.position, p.normal));
  return out;
}

bool bit_identical(const std::vector<Rgb>& a, const std::vector<Rgb>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Rgb)) == 0;
}

TYPED_TEST(StoreContract, FurnaceInteriorIsUnbiasedAtDefaults) {
  TypeParam store;
  const test::FurnaceError e = test::furnace_error(store, typename TypeParam::Params{});
  test::report("furnace interior", TypeParam::name.data(), e.interior);
  ASSERT_GT(e.interior.points, 2000u);
  EXPECT_LT(std::abs(e.interior.mean_signed), kMaxMeanBias);
  EXPECT_LT(e.interior.mean_abs, kMaxMeanAbs);
}

TYPED_TEST(StoreContract, PointLightOverPlaneIsUnbiasedAtDefaults) {
  TypeParam store;
  const test::ErrorSummary e = test::point_light_error(store, typename TypeParam::Params{});
  test::report("point light", TypeParam::name.data(), e);
  EXPECT_LT(std::abs(e.mean_signed), kMaxMeanBias);
  EXPECT_LT(e.mean_abs, kMaxMeanAbs);
}

TYPED_TEST(StoreContract, BatchQueriesEqualSingleQueries) {
  TypeParam store;
  store.build(test::furnace().scene, test::furnace_photons(), typename TypeParam::Params{});
  const std::vector<QueryPoint> q = furnace_queries(1000);
  std::vector<Rgb> batched(q.size());
  for (std::size_t i = 0; i < q.size(); i += 64) query_batch(store, q.data() + i, batched.data() + i, std::min<std::size_t>(64, q.size() - i));
  const std::vector<Rgb> single = answers(store, q);
  EXPECT_TRUE(bit_identical(single, batched));
  std::size_t lit = 0;
  for (const Rgb& e : single) lit += luminance(e) > 0;
  EXPECT_GT(lit, q.size() / 2) << "a store that answers black everywhere passes nothing";
}

TYPED_TEST(StoreContract, LoopedSingleLookupsEqualSingleQueries) {
  TypeParam store;
  store.build(test::furnace().scene, test::furnace_photons(), typename TypeParam::Params{});
  const std::vector<QueryPoint> q = furnace_queries(1000);
  EXPECT_TRUE(bit_identical(answers(store, q), test::single_lookup_answers(store, q)));
}

TYPED_TEST(StoreContract, OneAndTwoBuildThreadsGiveBitIdenticalAnswers) {
  const test::Furnace f = test::furnace();
  const std::vector<QueryPoint> q = furnace_queries(1000);
  TypeParam one, two;
  one.build(f.scene, test::furnace_photons(), typename TypeParam::Params{}, BuildContext{1});
  two.build(f.scene, test::furnace_photons(), typename TypeParam::Params{}, BuildContext{2});
  EXPECT_TRUE(bit_identical(answers(one, q), answers(two, q)));
}

TYPED_TEST(StoreContract, StreamedBatchesEqualTheListBuild) {
  if constexpr (!StreamingIrradianceStore<TypeParam>) {
    GTEST_SKIP() << TypeParam::name << " builds from a photon list only";
  } else {
    const test::Furnace f = test::furnace();
    const PhotonList& photons = test::furnace_photons();
    TypeParam listed, streamed;
    listed.build(f.scene, photons, typename TypeParam::Params{}, BuildContext{2});
    streamed.prepare(f.scene, typename TypeParam::Params{}, BuildContext{2});
    for (std::size_t i = 0; i < photons.size(); i += 50000) {
      PhotonList batch(photons.begin() + i, photons.begin() + std::min(photons.size(), i + 50000));
      streamed.add_photons(batch);
    }
    streamed.finish();
    const std::vector<QueryPoint> q = furnace_queries(1000);
    EXPECT_TRUE(bit_identical(answers(listed, q), answers(streamed, q)));
  }
}

TYPED_TEST(StoreContract, DefaultsPassTheirRangesAndDescribeListsEveryParameter) {
  const typename TypeParam::Params defaults;
  EXPECT_NO_THROW(validate_params(defaults));
  const std::string table = describe_params(std::string(TypeParam::name));
  for (const auto& [name, value] : param_texts(defaults))
    EXPECT_NE(table.find("  " + name + " "), std::string::npos) << name << " missing from\n" << table;
  const auto& names = store_names();
  EXPECT_NE(std::find(names.begin(), names.end(), std::string(TypeParam::name)), names.end());
}

}  // namespace
}  // namespace octgi
