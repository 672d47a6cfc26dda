// kd_precomputed's bias, explained and pinned in the furnace (uniform irradiance, so any bias is
// the estimator's, not the scene's). Christensen's store estimates irradiance with k-NN at a
// fraction of the photons and returns the nearest such point. Two effects, both of the method:
//   self: a point's own photon sits at the kernel's peak, 3/(pi r^2) for the biweight, with r
//     from the other k - 1: expected +3/(k - 2), 6.25% at k = 50 (all minus all_but_self);
//   selection: the nearest point to a query is more often one with a large Voronoi cell, i.e.
//     few points near it, and those points are photons its own estimate counts: it reads low
//     (all_but_self < 0), the more so the more of its neighbours are points (fraction -> 1).
// At fraction 1 they nearly cancel; as the points thin out, the self term wins: the brighter
// the sparser. estimate_from = unselected estimates from the photons not chosen as points (an
// independent thinning), so neither effect exists and the bias is gone.
// Tolerances: 4000 furnace points, 2575 interior; the interior mean's standard error is ~0.4%
// (19% per-point noise at k = 50), larger where precomputed points are shared; stated per check.
#include <gtest/gtest.h>

#include "stores/kd_knn/kd_knn_store.h"
#include "stores/kd_precomputed/kd_precomputed_store.h"
#include "tests/store_checks.h"

namespace octgi {
namespace {

double interior_bias(const std::string& from, float fraction) {
  KdPrecomputedStore s;
  KdPrecomputedParams p;
  p.fraction = fraction;
  p.estimate_from = from;
  const double b = test::furnace_error(s, p).interior.mean_signed;
  std::printf("kd_precomputed k=50 fraction %.3g estimate_from %-12s furnace interior bias %+.4f\n", fraction,
              from.c_str(), b);
  return b;
}

TEST(KdPrecomputedBias, BrightBiasIsTheOwnPhotonAndTheUnselectedEstimateRemovesIt) {
  KdKnnStore knn;
  const double knn_bias = test::furnace_error(knn, KdKnnParams{}).interior.mean_signed;
  const double all_quarter = interior_bias("all", 0.25f), all_full = interior_bias("all", 1.0f);
  const double loo_quarter = interior_bias("all_but_self", 0.25f);
  const double unselected_quarter = interior_bias("unselected", 0.25f);
  EXPECT_LT(std::abs(knn_bias), 0.01);
  // The own photon: +3/(k-2) = 0.0625 between the same points' estimates with and without it.
  EXPECT_NEAR(all_quarter - loo_quarter, 3.0 / 48.0, 0.01);
  // Christensen's store reads bright at fraction 1/4 (measured +1.9%), less at fraction 1 (+0.3%).
  EXPECT_GT(all_quarter, 0.01);
  EXPECT_GT(all_quarter - all_full, 0.008);
  // Without its own photon the nearest-point choice shows alone: dark (measured -4.2%).
  EXPECT_LT(loo_quarter, -0.02);
  // Estimated from the unselected photons it agrees with kd_knn (measured -0.1% vs -0.3%).
  EXPECT_NEAR(unselected_quarter, knn_bias, 0.01);
}

TEST(KdPrecomputedBias, UnselectedNeedsAFractionBelowOne) {
  KdPrecomputedParams p;
  p.fraction = 1.0f;
  p.estimate_from = "unselected";
  EXPECT_THROW(validate_params(p), ParamError);
  p.fraction = 0.5f;
  EXPECT_NO_THROW(validate_params(p));
}

}  // namespace
}  // namespace octgi
