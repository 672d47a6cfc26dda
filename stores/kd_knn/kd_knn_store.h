// kd_knn: Jensen's photon-map irradiance estimate (Jensen 2001, eq. 7.6 with a kernel): the k
// nearest photons within max_radius, photons whose surface normal disagrees with the query's
// dropped, and E = norm(r^2) * sum P_i w(d_i, r) with r the distance to the k-th neighbour.
// Fewer than min_photons accepted photons give zero. Engines (same photons, same estimate):
//   own       left-balanced heap-order kd-tree (photon_kdtree.h), photons in tree order
//   nanoflann nanoflann::KDTreeSingleIndexAdaptor, leaf size 10
//   flann     FLANN's exact KDTreeSingleIndex, leaf size 10
// Cost per query: O(log N + k log k); memory: the tree plus 28 bytes of payload per photon.
#pragma once
#include <memory>
#include <string>

#include "stores/irradiance_store.h"
#include "stores/common/photon_kdtree.h"
#include "stores/common/kernels.h"

namespace octgi {

struct KdKnnParams {
  int k = 50;
  std::string filter = "biweight";
  float cone_k = 1.1f;
  float max_radius = 0.0f;
  float normal_cos = 0.5f;
  int min_photons = 8;
  std::string engine = "own";

  template <class V>
  void visit(V& v) {
    v("k", k, "neighbours per estimate", Range{1, 1e6});
    v("filter", filter, "kernel: biweight (the paper's K) or Jensen's cone", OneOf{{"biweight", "cone"}});
    v("cone_k", cone_k, "cone filter slope (Jensen's k >= 1)", Range{1, 1e6});
    v("max_radius", max_radius, "search radius cap (scene units), 0: 5% of the scene diagonal", Range{0, 1e30});
    v("normal_cos", normal_cos, "keep photons with dot(photon normal, query normal) above this", Range{-1, 1});
    v("min_photons", min_photons, "fewer accepted photons give black", Range{0, 1e6});
    v("engine", engine, "k-NN search engine", OneOf{{"own", "nanoflann", "flann"}});
  }
};

class KdKnnStore {
 public:
  using Params = KdKnnParams;
  static constexpr std::string_view name = "kd_knn";
  static std::string engine(const Params& p) { return p.engine; }
  static std::vector<Params> bench_variants() {
    std::vector<Params> out(3);
    out[1].engine = "nanoflann";
    out[2].engine = "flann";
    return out;
  }

  KdKnnStore();
  ~KdKnnStore();
  KdKnnStore(KdKnnStore&&) noexcept;
  KdKnnStore& operator=(KdKnnStore&&) noexcept;

  BuildStats build(const Scene& scene, const PhotonList& photons, const Params& params, const BuildContext& ctx = {});
  Rgb irradiance(const vec3& x, const vec3& n) const;
  std::size_t memory_bytes() const;
  std::size_t size() const { return normals_.size(); }
  const Params& params() const { return params_; }
  float max_radius() const { return std::sqrt(max_d2_); }
  // The estimate's radius at x: the k-th neighbour's distance, or the cap when fewer lie within.
  float kernel_radius_at(const vec3& x) const;

  // The estimate at photon `photon`'s own position (x, n) from the k nearest of the other photons:
  // leave-one-out, so the photon does not count itself at the kernel's peak weight.
  Rgb irradiance_without(const vec3& x, const vec3& n, std::uint32_t photon) const;
  // The k nearest photons (indices into the photon list given to build), nearest first; for
  // engine-agreement tests. Does not apply the normal test.
  std::vector<std::uint32_t> neighbours(const vec3& x, int k) const;

 private:
  struct External;  // nanoflann / flann indices
  int gather(const vec3& x, int k, Neighbour* out) const;

  Params params_;
  Kernel kernel_ = Kernel::biweight;
  float max_d2_ = kInf;
  int engine_ = 0;
  PhotonKdTree tree_;
  std::unique_ptr<External> external_;
  big_vector<std::uint32_t> original_;  // payload slot -> index in the input photon list
  big_vector<vec3> normals_;            // payload in engine order
  big_vector<Rgb> powers_;
};

static_assert(IrradianceStore<KdKnnStore>);

// The search radius cap: max_radius, or 5% of the scene's diagonal when it is 0.
inline float knn_radius(const Scene& scene, const KdKnnParams& p) {
  return p.max_radius > 0 ? p.max_radius : 0.05f * glm::length(scene.bounds.extent());
}

}  // namespace octgi
