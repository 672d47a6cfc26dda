// kd_precomputed (Christensen 1999, "Faster photon map global illumination"): irradiance is
// estimated once with kd_knn at a fraction of the photons (default 1/4, the paper's baseline),
// then a query returns the irradiance of the single nearest precomputed point whose normal
// agrees with the query's (dot > lookup_cos), black if none lies within the lookup radius.
// Build: kd_knn balance + fraction * N estimates + one more balance. Query: one filtered 1-NN
// descent of a heap-order kd-tree, O(log M), prefetching grandchildren. (Batches: 16 descents
// interleaved node by node measured slower than one after another, 724 vs 504 ns, so batches
// use the plain loop.) Memory: 16 + 24 bytes per precomputed point.
// Bias (tests/kd_precomputed_bias_test.cpp): Christensen's estimate at a photon counts that
// photon at the kernel's peak (+3/(k-2) for the biweight), while the nearest-point lookup favours
// points with few points near them, whose estimates read low; at fraction 1 the two nearly
// cancel, at lower fractions the first wins (the sparser, the brighter). estimate_from =
// unselected estimates from the photons not chosen as points, an independent thinning, and has
// neither; all_but_self shows the lookup's part alone. The default is Christensen's.
#pragma once
#include "stores/irradiance_store.h"
#include "stores/kd_knn/kd_knn_store.h"

namespace octgi {

struct KdPrecomputedParams {
  KdKnnParams knn;  // the estimate at the precomputed points
  float fraction = 0.25f;
  float lookup_cos = 0.7f;
  float lookup_radius = 0.0f;
  std::string estimate_from = "all";

  template <class V>
  void visit(V& v) {
    knn.visit(v);
    v("fraction", fraction, "share of photons that carry a precomputed irradiance", Range{0, 1, true});
    v("lookup_cos", lookup_cos, "minimum dot(point normal, query normal) of the lookup", Range{-1, 1});
    v("lookup_radius", lookup_radius, "lookup radius cap (scene units), 0: the estimate's max_radius", Range{0, 1e30});
    v("estimate_from", estimate_from,
      "photons of the precomputed estimates: all (Christensen), all_but_self (leave-one-out), unselected "
      "(the photons not chosen as points, power / (1 - fraction))",
      OneOf{{"all", "all_but_self", "unselected"}});
  }
  void check() const {
    if (estimate_from == "unselected" && !(fraction < 1))
      throw ParamError("estimate_from", 0, "parameter 'estimate_from' = unselected needs fraction < 1 (no photon is left unselected)");
  }
};

class KdPrecomputedStore {
 public:
  using Params = KdPrecomputedParams;
  static constexpr std::string_view name = "kd_precomputed";
  static std::string engine(const Params& p) { return p.knn.engine; }

  BuildStats build(const Scene& scene, const PhotonList& photons, const Params& params, const BuildContext& ctx = {});
  Rgb irradiance(const vec3& x, const vec3& n) const {
    const std::uint32_t i = tree_.nearest(x, max_d2_, [&](std::uint32_t j) { return glm::dot(normals_[j], n) > lookup_cos_; });
    return i == kNoPrim ? Rgb(0.0f) : irradiance_[i];
  }
  std::size_t memory_bytes() const {
    return tree_.memory_bytes() + normals_.size() * sizeof(vec3) + irradiance_.size() * sizeof(Rgb);
  }
  std::size_t size() const { return normals_.size(); }

 private:
  PhotonKdTree tree_;
  big_vector<vec3> normals_;   // tree order
  big_vector<Rgb> irradiance_; // tree order
  float max_d2_ = kInf;
  float lookup_cos_ = 0.7f;
};

static_assert(IrradianceStore<KdPrecomputedStore>);

}  // namespace octgi
