// fixed_radius store; see fixed_radius_store.h.
#include "stores/fixed_radius/fixed_radius_store.h"

#include <algorithm>
#include <chrono>
#include <numeric>

namespace octgi {
namespace {
// Cell coordinates are offset into 21 unsigned bits each; a key packs x, y, z.
constexpr std::int64_t kBias = 1 << 20;
constexpr std::int64_t kLimit = (1 << 21) - 1;

std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
  auto c = [](std::int64_t v) { return static_cast<std::uint64_t>(std::clamp<std::int64_t>(v + kBias, 0, kLimit)); };
  return c(x) | (c(y) << 21) | (c(z) << 42);
}
}  // namespace

std::uint64_t FixedRadiusStore::key_of(const vec3& p) const {
  const vec3 f = glm::floor((p - origin_) * inv_cell_);
  return pack(static_cast<std::int64_t>(f.x), static_cast<std::int64_t>(f.y), static_cast<std::int64_t>(f.z));
}

BuildStats FixedRadiusStore::build(const Scene& scene, const PhotonList& photons, const Params& params,
                                   const BuildContext&) {
  validate_params(params);
  auto t0 = std::chrono::steady_clock::now();
  const float diagonal = glm::length(scene.bounds.extent());
  radius_ = params.radius > 0 ? params.radius : 0.01f * (diagonal > 0 ? diagonal : 1.0f);
  normal_cos_ = params.normal_cos;
  // Cells one radius wide, so every photon within r of x lies in the 27 cells around x's. A
  // radius too small for 21-bit cell coordinates is widened to what they can span.
  origin_ = scene.bounds.empty() ? vec3(0.0f) : scene.bounds.lo;
  const float span = std::max(diagonal, 1e-30f);
  radius_ = std::max(radius_, span / static_cast<float>(kBias));
  inv_cell_ = 1.0f / radius_;

  std::vector<std::pair<std::uint64_t, std::uint32_t>> order(photons.size());
  for (std::uint32_t i = 0; i < photons.size(); ++i) order[i] = {key_of(photons[i].position), i};
  std::sort(order.begin(), order.end());  // by cell, ties by photon index: deterministic
  photons_.resize(photons.size());
  cell_keys_.clear();
  cell_start_.clear();
  for (std::size_t i = 0; i < order.size(); ++i) {
    const Photon& p = photons[order[i].second];
    photons_[i] = StoredPhoton{p.position, p.normal, p.power, 0};
    if (i == 0 || order[i].first != order[i - 1].first) {
      cell_keys_.push_back(order[i].first);
      cell_start_.push_back(static_cast<std::uint32_t>(i));
    }
  }
  cell_start_.push_back(static_cast<std::uint32_t>(order.size()));
  BuildStats s;
  s.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.photons_stored = photons.size();
  s.memory_bytes = memory_bytes();
  s.detail = "radius=" + std::to_string(radius_) + ";cells=" + std::to_string(cell_keys_.size());
  return s;
}

Rgb FixedRadiusStore::irradiance(const vec3& x, const vec3& n) const {
  if (photons_.empty()) return Rgb(0.0f);
  const vec3 f = glm::floor((x - origin_) * inv_cell_);
  const std::int64_t cx = static_cast<std::int64_t>(f.x), cy = static_cast<std::int64_t>(f.y),
                     cz = static_cast<std::int64_t>(f.z);
  const float r2 = radius_ * radius_;
  Rgb sum(0.0f);
  for (std::int64_t dz = -1; dz <= 1; ++dz)
    for (std::int64_t dy = -1; dy <= 1; ++dy)
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        const std::uint64_t key = pack(cx + dx, cy + dy, cz + dz);
        auto it = std::lower_bound(cell_keys_.begin(), cell_keys_.end(), key);
        if (it == cell_keys_.end() || *it != key) continue;
        const std::size_t cell = static_cast<std::size_t>(it - cell_keys_.begin());
        for (std::uint32_t i = cell_start_[cell]; i < cell_start_[cell + 1]; ++i) {
          const StoredPhoton& p = photons_[i];
          const vec3 d = p.position - x;
          const float d2 = glm::dot(d, d);
          if (d2 < r2 && glm::dot(p.normal, n) > normal_cos_) sum += p.power * biweight(d2 / r2);
        }
      }
  return sum / r2;
}

}  // namespace octgi
