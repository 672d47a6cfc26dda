// The k-nearest-neighbour irradiance estimate shared by kd_knn and the brute-force reference,
// so the two differ only in how they find the neighbours.
//   r = distance to the k-th neighbour (or the radius cap when fewer than k lie inside it),
//   E = norm(r^2) * sum over photons with dot(n_i, n) > normal_cos of P_i w(d_i, r),
//   black when fewer than min_photons pass the normal test or r = 0.
#pragma once
#include "stores/common/photon_kdtree.h"
#include "stores/common/kernels.h"

namespace octgi {

// The estimate's squared radius: the farthest of the k neighbours, or the cap when fewer than k
// lie inside it.
inline float knn_radius2(const Neighbour* nb, int count, int k, float max_d2) {
  float r2 = 0.0f;
  for (int i = 0; i < count; ++i) r2 = std::max(r2, nb[i].d2);
  return count < k ? max_d2 : r2;
}

template <class NormalAt, class PowerAt>
Rgb knn_estimate(const Neighbour* nb, int count, int k, float max_d2, const vec3& n, float normal_cos,
                 int min_photons, Kernel kernel, float cone_k, NormalAt&& normal_at, PowerAt&& power_at) {
  if (count == 0) return Rgb(0.0f);
  const float r2 = knn_radius2(nb, count, k, max_d2);
  if (!(r2 > 0.0f) || !std::isfinite(r2)) return Rgb(0.0f);
  Rgb sum(0.0f);
  int accepted = 0;
  for (int i = 0; i < count; ++i) {
    const std::uint32_t j = nb[i].index;
    if (glm::dot(normal_at(j), n) <= normal_cos) continue;
    ++accepted;
    sum += power_at(j) * kernel_weight(kernel, nb[i].d2, r2, cone_k);
  }
  if (accepted < min_photons) return Rgb(0.0f);
  return sum * kernel_norm(kernel, r2, cone_k);
}

}  // namespace octgi
