// Brute-force reference store; see reference_store.h.
#include "stores/reference/reference_store.h"

#include <algorithm>
#include <chrono>

#include "stores/common/density_estimate.h"

namespace octgi {

BuildStats ReferenceStore::build(const Scene& scene, const PhotonList& photons, const Params& params,
                                 const BuildContext&) {
  validate_params(params);
  auto t0 = std::chrono::steady_clock::now();
  params_ = params;
  bool ok;
  kernel_ = parse_kernel(params.filter, ok);
  const float radius = knn_radius(scene, params);
  max_d2_ = radius * radius;
  photons_ = photons;
  BuildStats s;
  s.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.photons_stored = photons.size();
  s.memory_bytes = memory_bytes();
  return s;
}

int ReferenceStore::gather(const vec3& x, int k, std::vector<Neighbour>& out) const {
  out.clear();
  for (std::uint32_t i = 0; i < photons_.size(); ++i) {
    vec3 d = photons_[i].position - x;
    float d2 = glm::dot(d, d);
    if (d2 < max_d2_) out.push_back({d2, i});
  }
  auto by_distance = [](const Neighbour& a, const Neighbour& b) { return a.d2 < b.d2 || (a.d2 == b.d2 && a.index < b.index); };
  const int count = std::min<int>(k, static_cast<int>(out.size()));
  std::partial_sort(out.begin(), out.begin() + count, out.end(), by_distance);
  return count;
}

Rgb ReferenceStore::irradiance(const vec3& x, const vec3& n) const {
  thread_local std::vector<Neighbour> buf;
  const int count = gather(x, params_.k, buf);
  return knn_estimate(buf.data(), count, params_.k, max_d2_, n, params_.normal_cos, params_.min_photons, kernel_,
                      params_.cone_k, [&](std::uint32_t j) { return photons_[j].normal; },
                      [&](std::uint32_t j) { return photons_[j].power; });
}

std::vector<std::uint32_t> ReferenceStore::neighbours(const vec3& x, int k) const {
  std::vector<Neighbour> buf;
  const int count = gather(x, k, buf);
  std::vector<std::uint32_t> out;
  for (int i = 0; i < count; ++i) out.push_back(buf[i].index);
  return out;
}

}  // namespace octgi
