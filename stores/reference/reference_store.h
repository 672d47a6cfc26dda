// reference: brute-force k nearest photons (every photon's distance, partial_sort), with the
// kd_knn estimate; the ground truth for kd_knn's engines in tests. O(N) per query.
#pragma once
#include "stores/irradiance_store.h"
#include "stores/kd_knn/kd_knn_store.h"

namespace octgi {

class ReferenceStore {
 public:
  using Params = KdKnnParams;  // the engine field is ignored
  static constexpr std::string_view name = "reference";
  static std::string engine(const Params&) { return "brute"; }
  static std::vector<Params> bench_variants() { return {}; }  // O(N) per query: not benchmarked

  BuildStats build(const Scene& scene, const PhotonList& photons, const Params& params, const BuildContext& ctx = {});
  Rgb irradiance(const vec3& x, const vec3& n) const;
  std::size_t memory_bytes() const { return photons_.size() * sizeof(Photon); }
  // The k nearest photon indices, nearest first (ties by index).
  std::vector<std::uint32_t> neighbours(const vec3& x, int k) const;

 private:
  int gather(const vec3& x, int k, std::vector<Neighbour>& out) const;
  Params params_;
  Kernel kernel_ = Kernel::biweight;
  float max_d2_ = kInf;
  PhotonList photons_;
};

static_assert(IrradianceStore<ReferenceStore>);

}  // namespace octgi
