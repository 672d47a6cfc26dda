// fixed_radius: the density estimate over a fixed disk instead of the k nearest photons
// (Jensen 2001, eq. 7.6 with r fixed; the kernel of stores/common/kernels.h):
//   E(x) = (1/r^2) sum_i P_i K(|x - x_i| / r)  over photons with dot(n_i, n) > normal_cos.
// Photons are sorted into a uniform grid of cells r wide (cell keys sorted, one binary search
// per cell), so a query reads the 27 cells around x. It is also the smallest complete store,
// the worked example of stores/store_list.h: one folder plus one line in the registry.
// Build: O(N log N) sort. Query: 27 binary searches, O(log cells), plus the photons within r.
// Memory: 40 bytes per photon plus 12 bytes per non-empty cell.
#pragma once
#include <cstdint>
#include <string>

#include "stores/common/kernels.h"
#include "stores/irradiance_store.h"

namespace octgi {

struct FixedRadiusParams {
  float radius = 0.0f;
  float normal_cos = 0.5f;

  template <class V>
  void visit(V& v) {
    v("radius", radius, "disk radius (scene units), 0: 1% of the scene diagonal", Range{0, 1e30});
    v("normal_cos", normal_cos, "keep photons with dot(photon normal, query normal) above this", Range{-1, 1});
  }
};

class FixedRadiusStore {
 public:
  using Params = FixedRadiusParams;
  static constexpr std::string_view name = "fixed_radius";

  BuildStats build(const Scene& scene, const PhotonList& photons, const Params& params, const BuildContext& ctx = {});
  Rgb irradiance(const vec3& x, const vec3& n) const;
  std::size_t memory_bytes() const {
    return photons_.size() * sizeof(StoredPhoton) + cell_keys_.size() * sizeof(std::uint64_t) +
           cell_start_.size() * sizeof(std::uint32_t);
  }
  float radius() const { return radius_; }
  float kernel_radius_at(const vec3&) const { return radius_; }

 private:
  struct StoredPhoton {
    vec3 position, normal;
    Rgb power;
    std::uint32_t pad;
  };
  std::uint64_t key_of(const vec3& p) const;
  big_vector<StoredPhoton> photons_;        // sorted by cell
  big_vector<std::uint64_t> cell_keys_;     // sorted, one per non-empty cell
  big_vector<std::uint32_t> cell_start_;    // photons_ range of cell i: [start[i], start[i + 1])
  vec3 origin_{0.0f};
  float radius_ = 1.0f, inv_cell_ = 1.0f, normal_cos_ = 0.5f;
};

static_assert(IrradianceStore<FixedRadiusStore>);

}  // namespace octgi
