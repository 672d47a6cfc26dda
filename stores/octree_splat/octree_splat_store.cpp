// octree_splat store; see octree_splat_store.h.
#include "stores/octree_splat/octree_splat_store.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <stdexcept>

#include "tracer/parallel.h"

namespace octgi {

VoxelizeStats OctreeSplatStore::prepare(const Scene& scene, const Params& params) {
  if (params.distance != "surface" && params.distance != "center")
    throw std::invalid_argument("distance '" + params.distance + "' (valid: surface, center)");
  if (params.filter_width < 0.0f) throw std::invalid_argument("filter_width must be non-negative");
  auto t0 = std::chrono::steady_clock::now();
  params_ = params;
  threads_ = params.threads > 0 ? params.threads : default_threads();
  vox_stats_ = octree_.build(scene, VoxelizeParams{params.depth, params.two_sided, threads_});
  const std::size_t n = octree_.voxel_count();
  voxels_.clear();
  splat_voxels_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    splat_voxels_[i] = SplatVoxel{octree_.normals()[i], octree_.surface_points()[i], dvec3(0.0)};
  if (params.distance == "center") {
    // Recover each voxel's cell centre by walking the leaves.
    const std::uint32_t lo[3] = {0, 0, 0}, hi[3] = {(1u << octree_.depth()) - 1, (1u << octree_.depth()) - 1,
                                                     (1u << octree_.depth()) - 1};
    octree_.for_each_leaf_in_range(lo, hi, [&](std::uint32_t first, std::uint32_t count, const std::uint32_t c[3]) {
      const vec3 centre = octree_.origin() + (vec3(c[0], c[1], c[2]) + 0.5f) * octree_.voxel_side();
      for (std::uint32_t i = 0; i < count; ++i) splat_voxels_[first + i].point = centre;
    });
  }
  const float width = params.filter_width > 0 ? params.filter_width : 2.0f * octree_.voxel_side();
  h_ = 0.5f * (width + octree_.voxel_side());
  query_cos_ = params.query_cos;
  region_level_ = std::min(octree_.depth(), 3);  // up to 512 regions to share among threads
  splat_s_ = 0;
  photons_ = splats_ = lost_ = 0;
  prepare_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return vox_stats_;
}

void OctreeSplatStore::splat(const std::vector<Photon>& batch) {
  auto t0 = std::chrono::steady_clock::now();
  if (params_.sort_photons) {
    big_vector<std::uint32_t> order(batch.size());
    // Morton order of the photon's leaf cell, ties by batch position: deterministic.
    big_vector<std::uint64_t> keys(batch.size());
    const int bits = 3 * octree_.depth();
    const bool packed = bits + 32 <= 64;
    big_vector<std::pair<std::uint64_t, std::uint32_t>> wide(packed ? 0 : batch.size());
    for (std::uint32_t i = 0; i < batch.size(); ++i) {
      std::uint32_t c[3] = {0, 0, 0};
      octree_.cell_of(batch[i].position, c);
      const std::uint64_t k = VoxelOctree::morton(c[0], c[1], c[2]);
      if (packed) keys[i] = (k << 32) | i;
      else wide[i] = {k, i};
    }
    if (packed) {
      std::sort(keys.begin(), keys.end());
      for (std::size_t i = 0; i < keys.size(); ++i) order[i] = static_cast<std::uint32_t>(keys[i] & 0xffffffffu);
    } else {
      std::sort(wide.begin(), wide.end());
      for (std::size_t i = 0; i < wide.size(); ++i) order[i] = wide[i].second;
    }
    // Splat from a copy in that order: the region loops then read photons sequentially.
    big_vector<Photon> sorted(batch.size());
    for (std::size_t i = 0; i < order.size(); ++i) sorted[i] = batch[order[i]];
    splat_photons(sorted.data(), sorted.size());
  } else {
    splat_photons(batch.data(), batch.size());
  }
  splat_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void OctreeSplatStore::splat_photons(const Photon* photons, std::size_t n) {
  // Regions: the cells at region_level_; a photon goes to every region its filter box touches.
  const int rshift = octree_.depth() - region_level_;
  const std::uint32_t rside = 1u << region_level_;
  const std::size_t regions = static_cast<std::size_t>(rside) * rside * rside;
  auto for_each_region = [&](const Photon& p, auto&& f) {
    std::uint32_t lo[3], hi[3];
    if (!octree_.range_of(p.position, h_, lo, hi)) return;
    for (std::uint32_t z = lo[2] >> rshift; z <= hi[2] >> rshift; ++z)
      for (std::uint32_t y = lo[1] >> rshift; y <= hi[1] >> rshift; ++y)
        for (std::uint32_t x = lo[0] >> rshift; x <= hi[0] >> rshift; ++x) f((z * rside + y) * rside + x);
  };
  std::vector<std::uint32_t> count(regions + 1, 0);
  for (std::uint32_t i = 0; i < n; ++i) for_each_region(photons[i], [&](std::size_t r) { ++count[r + 1]; });
  for (std::size_t r = 0; r < regions; ++r) count[r + 1] += count[r];
  big_vector<std::uint32_t> members(count[regions]);
  {
    std::vector<std::uint32_t> fill(count.begin(), count.end() - 1);
    for (std::uint32_t i = 0; i < n; ++i) for_each_region(photons[i], [&](std::size_t r) { members[fill[r]++] = i; });
  }
  const double inv_h2 = 1.0 / (static_cast<double>(h_) * h_);
  const double norm = 3.0 / (kPi * static_cast<double>(h_) * h_);
  std::vector<std::size_t> splat_count(regions, 0);
  big_vector<std::uint8_t> reached(n, 0);  // written only as 0 -> 1
  parallel_for(regions, threads_, 1, [&](std::size_t rb, std::size_t re, int) {
    for (std::size_t r = rb; r < re; ++r) {
      if (count[r] == count[r + 1]) continue;
      const std::uint32_t rx = static_cast<std::uint32_t>(r % rside), ry = static_cast<std::uint32_t>((r / rside) % rside),
                          rz = static_cast<std::uint32_t>(r / (static_cast<std::size_t>(rside) * rside));
      const std::uint32_t rlo[3] = {rx << rshift, ry << rshift, rz << rshift};
      const std::uint32_t rhi[3] = {rlo[0] + (1u << rshift) - 1, rlo[1] + (1u << rshift) - 1, rlo[2] + (1u << rshift) - 1};
      std::size_t region_splats = 0;
      for (std::uint32_t m = count[r]; m < count[r + 1]; ++m) {
        const Photon& p = photons[members[m]];
        std::uint32_t lo[3], hi[3];
        octree_.range_of(p.position, h_, lo, hi);
        for (int a = 0; a < 3; ++a) lo[a] = std::max(lo[a], rlo[a]), hi[a] = std::min(hi[a], rhi[a]);
        const dvec3 power(p.power);
        bool any = false;
        octree_.for_each_leaf_in_range(lo, hi, [&](std::uint32_t first, std::uint32_t n, const std::uint32_t*) {
          for (std::uint32_t v = first; v < first + n; ++v) {
            SplatVoxel& sv = splat_voxels_[v];
            if (glm::dot(sv.normal, p.incident) <= 0.0f) continue;
            const vec3 d = sv.point - p.position;
            const double t2 = static_cast<double>(glm::dot(d, d)) * inv_h2;
            if (t2 >= 1.0) continue;
            const double w = norm * (1.0 - t2) * (1.0 - t2);
            sv.accum += power * w;
            ++region_splats;
            any = true;
          }
        });
        if (any) std::atomic_ref<std::uint8_t>(reached[members[m]]).store(1, std::memory_order_relaxed);
      }
      splat_count[r] = region_splats;
    }
  });
  for (std::size_t r = 0; r < regions; ++r) splats_ += splat_count[r];
  for (std::uint8_t r : reached) lost_ += r == 0;
  photons_ += n;
}

BuildStats OctreeSplatStore::finish() {
  auto t0 = std::chrono::steady_clock::now();
  voxels_.resize(splat_voxels_.size());
  for (std::size_t i = 0; i < voxels_.size(); ++i) voxels_[i] = Voxel{splat_voxels_[i].normal, Rgb(splat_voxels_[i].accum)};
  const std::size_t accum_bytes = splat_voxels_.size() * sizeof(SplatVoxel);
  big_vector<SplatVoxel>().swap(splat_voxels_);
  const double finish_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  BuildStats s;
  s.build_s = prepare_s_ + splat_s_ + finish_s;  // voxelize and set up, splat, convert
  s.photons_stored = photons_;
  s.memory_bytes = memory_bytes();
  s.detail = "voxelize_s=" + std::to_string(vox_stats_.seconds) + ";prepare_s=" + std::to_string(prepare_s_) + ";finish_s=" + std::to_string(finish_s) + ";splat_s=" + std::to_string(splat_s_) +
             ";voxels=" + std::to_string(vox_stats_.voxels) + ";nodes=" + std::to_string(vox_stats_.nodes) +
             ";leaves=" + std::to_string(vox_stats_.leaves) + ";splats=" + std::to_string(splats_) + ";lost_photons=" + std::to_string(lost_) +
             ";filter_radius=" + std::to_string(h_) + ";voxel_side=" + std::to_string(octree_.voxel_side()) +
             ";splat_voxel_bytes=" + std::to_string(accum_bytes);
  return s;
}

void OctreeSplatStore::irradiance_batch(const QueryPoint* q, Rgb* out, std::size_t n) const {
  constexpr std::size_t kGroup = 16;
  const std::uint32_t* nodes = octree_.nodes().data();
  const int depth = octree_.depth();
  for (std::size_t g = 0; g < n; g += kGroup) {
    const std::size_t m = std::min(kGroup, n - g);
    std::uint32_t cell[kGroup][3];
    std::uint32_t block[kGroup];
    bool live[kGroup];
    for (std::size_t i = 0; i < m; ++i) {
      live[i] = octree_.cell_of(q[g + i].position, cell[i]);
      block[i] = 0;
    }
    for (int shift = depth - 1; shift >= 0; --shift) {
      for (std::size_t i = 0; i < m; ++i) {
        if (!live[i]) continue;
        const std::uint32_t octant = ((cell[i][0] >> shift) & 1u) | (((cell[i][1] >> shift) & 1u) << 1) |
                                     (((cell[i][2] >> shift) & 1u) << 2);
        const std::uint32_t v = nodes[block[i] + octant];
        block[i] = v;
        if (v == 0) {
          live[i] = false;
        } else if (shift > 0) {
          __builtin_prefetch(nodes + v);
        } else {
          __builtin_prefetch(voxels_.data() + VoxelOctree::first_voxel(v));
        }
      }
    }
    for (std::size_t i = 0; i < m; ++i) out[g + i] = lookup(live[i] ? block[i] : 0u, q[g + i].normal);
  }
}

BuildStats OctreeSplatStore::build(const Scene& scene, const std::vector<Photon>& photons, const Params& params) {
  prepare(scene, params);
  splat(photons);
  return finish();
}

}  // namespace octgi
