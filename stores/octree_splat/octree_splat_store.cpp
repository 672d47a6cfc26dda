// octree_splat store; see octree_splat_store.h. Set-up, streaming, the adaptive pilot, the
// batch sort, finish and queries; the splat pass itself is splat_pass.cpp.
#include "stores/octree_splat/octree_splat_store.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "stores/common/radix_sort.h"
#include "tracer/core/parallel.h"

namespace octgi {

VoxelizeStats OctreeSplatStore::prepare(const Scene& scene, const Params& params, const BuildContext& ctx) {
  validate_params(params);
  auto t0 = std::chrono::steady_clock::now();
  params_ = params;
  threads_ = ctx.thread_count();
  vox_stats_ = octree_.build(scene, VoxelizeParams{params.depth, params.two_sided, threads_});
  use_hash_ = params.index == "hash";
  packed_ = params.index == "packed";
  filtered_ = params.lookup == "filtered";
  if (use_hash_) hash_.build(octree_);
  const std::size_t n = octree_.voxel_count();
  cells_.assign(n, Cell{});
  finished_ = packed_ready_ = false;
  center_points_.clear();
  if (params.distance == "center") {
    // Recover each voxel's cell centre by walking the leaves.
    center_points_.resize(n);
    const std::uint32_t lo[3] = {0, 0, 0}, hi[3] = {(1u << octree_.depth()) - 1, (1u << octree_.depth()) - 1,
                                                     (1u << octree_.depth()) - 1};
    octree_.for_each_leaf_in_range(lo, hi, [&](std::uint32_t first, std::uint32_t count, const std::uint32_t c[3]) {
      const vec3 centre = octree_.origin() + (vec3(c[0], c[1], c[2]) + 0.5f) * octree_.voxel_side();
      for (std::uint32_t i = 0; i < count; ++i) center_points_[first + i] = centre;
    });
  }
  const float width = params.filter_width > 0 ? params.filter_width : 2.0f * octree_.voxel_side();
  h_ = 0.5f * (width + octree_.voxel_side());
  query_cos_ = params.query_cos;
  plane_tol2_ = params.crease == "plane" ? 0.25f * octree_.voxel_side() * octree_.voxel_side() : kInf;
  occlusion_eps_ = params.occlusion == "planes" ? 0.05f * octree_.voxel_side() : 0.0f;
  splat_s_ = 0;
  photons_ = splats_ = lost_ = passes_ = 0;
  pending_.clear();
  pilot_h_.clear();
  prepare_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return vox_stats_;
}

// The tracer delivers chunks of about 50k photons; each is gathered into a bounded buffer and
// splatted once kStreamBatch photons are in it, because a splat pass has per-pass costs (region
// lists, one candidate list per photon group per pass, thread start) that small passes repeat,
// and a larger pass has more photons per group to share each candidate list. Figure 1's stream
// pipeline (2 threads, 1.5M photons, packed index, 4 alternating runs each, at 586aa4b) took
// 0.815 s for its photon phase (median) in passes of 2^18, 0.737 s in passes of 2^19, 0.709 s in
// passes of 2^20; 2^19 is kept, as the octree index's run, which pays the buffers' first page
// touches, gained less from 2^20 (0.773 s at 2^19, 0.801 s at 2^20).
// Memory stays bounded (kStreamBatch photons of 40 bytes and their sorted copy), as the paper's
// pipeline wants; the buffer is reserved once, so it grows no copies.
void OctreeSplatStore::add_photons(const PhotonList& batch) {
  const auto t0 = std::chrono::steady_clock::now();
  const bool adaptive = params_.filter == "adaptive";
  if (!adaptive && pending_.capacity() < kStreamBatch) pending_.reserve(kStreamBatch + kStreamBatch / 4);
  const std::size_t at = pending_.size();
  pending_.resize(at + batch.size());
  // On all threads: the tracer calls this between its waves, with the other threads idle, and a
  // serial copy (with its first touches of the buffer) took 11-38 ms of Figure 1's photon phase.
  // By value, not references into this frame (why: region_lists.h).
  parallel_for(batch.size(), threads_, std::size_t{1} << 14, [in = batch.data(), out = pending_.data() + at, h = h_](std::size_t b, std::size_t e, int) {
    for (std::size_t i = b; i < e; ++i) out[i] = SplatPhoton{in[i].position, in[i].incident, in[i].power, h};
  });
  splat_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // filter = adaptive: the widths need the whole map's density, so it splats at finish.
  if (!adaptive && pending_.size() >= kStreamBatch) {
    splat_batch(pending_);
    pending_.clear();
  }
}

// The adaptive filter's pilot (not the paper's): photons and voxels counted per pilot cell
// (16 leaves wide, or the whole cube below depth 5); the density there is photons / (voxels x
// voxel side^2), and h = sqrt(k / (pi density)) is the radius of a disk holding k photons, as
// k-NN's would, clamped to [1 voxel side, 2 pilot cells]. Each photon splats with its cell's h
// (a sample-point estimate: every photon's kernel still integrates to its power).
std::size_t OctreeSplatStore::pilot_cell(const std::uint32_t c[3]) const {
  const std::size_t side = std::size_t{1} << (octree_.depth() - pilot_shift_);
  return ((c[2] >> pilot_shift_) * side + (c[1] >> pilot_shift_)) * side + (c[0] >> pilot_shift_);
}

std::size_t OctreeSplatStore::pilot_cell(const vec3& p) const {
  std::uint32_t c[3] = {0, 0, 0};
  octree_.cell_of(p, c);
  return pilot_cell(c);
}

void OctreeSplatStore::adaptive_widths(scratch_vector<SplatPhoton>& photons) {
  pilot_shift_ = std::min(4, octree_.depth());
  const std::size_t side = std::size_t{1} << (octree_.depth() - pilot_shift_), cells = side * side * side;
  std::vector<double> voxels(cells, 0.0), count(cells, 0.0);
  const std::uint32_t top = (1u << octree_.depth()) - 1, lo[3] = {0, 0, 0}, hi[3] = {top, top, top};
  octree_.for_each_leaf_in_range(lo, hi, [&](std::uint32_t, std::uint32_t n, const std::uint32_t* c) { voxels[pilot_cell(c)] += n; });
  for (const SplatPhoton& p : photons) count[pilot_cell(p.position)] += 1.0;
  const double s = octree_.voxel_side(), h_min = s, h_max = 2.0 * s * std::ldexp(1.0, pilot_shift_);
  pilot_h_.assign(cells, static_cast<float>(h_max));
  for (std::size_t i = 0; i < cells; ++i)
    if (count[i] > 0 && voxels[i] > 0)
      pilot_h_[i] = static_cast<float>(std::clamp(std::sqrt(params_.adaptive_k * voxels[i] * s * s / (kPi * count[i])), h_min, h_max));
  for (SplatPhoton& p : photons) p.h = pilot_h_[pilot_cell(p.position)];
  if (!photons.empty()) {  // the median width drives the grouping cost model
    std::vector<float> sorted(photons.size());
    for (std::size_t i = 0; i < photons.size(); ++i) sorted[i] = photons[i].h;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    h_ = sorted[sorted.size() / 2];
  }
}

float OctreeSplatStore::kernel_radius_at(const vec3& x) const {
  if (pilot_h_.empty()) return h_;
  std::uint32_t c[3];
  return octree_.cell_of(x, c) ? pilot_h_[pilot_cell(c)] : h_;
}

void OctreeSplatStore::splat_batch(const scratch_vector<SplatPhoton>& batch) {
  auto t0 = std::chrono::steady_clock::now();
  scratch_vector<SplatPhoton>& sorted = splat_scratch_;  // resized without a fill: the gather writes it all
  if (params_.sort_photons) {
    sorted.resize(batch.size());
    // Morton order of the photon's leaf cell, ties by batch position: deterministic.
    const int bits = 3 * octree_.depth();
    auto code_of = [&octree = octree_](const SplatPhoton& p) {
      std::uint32_t c[3] = {0, 0, 0};
      octree.cell_of(p.position, c);
      return VoxelOctree::morton(c[0], c[1], c[2]);
    };
    if (bits + 32 <= 64) {
      // The keys and the gather on all threads (each item on its own: the same result for any
      // thread count); on one thread they were a tenth of a 2-thread splat pass. The workers
      // take the arrays' addresses by value, not references into this frame, where the calling
      // thread runs worker 0 (why: region_lists.h).
      constexpr std::size_t kChunk = std::size_t{1} << 14;
      scratch_vector<std::uint64_t> keys(batch.size());  // written in full below: no zero fill
      parallel_for(batch.size(), threads_, kChunk, [code_of, in = batch.data(), out = keys.data()](std::size_t b, std::size_t e, int) {
        for (std::size_t i = b; i < e; ++i) out[i] = code_of(in[i]) << 32 | i;
      });
      radix_sort_bits(keys, 32, 32 + bits, threads_);
      // Gather in that order; the order is known ahead, so prefetch hides the random reads.
      constexpr std::size_t kAhead = 16;
      parallel_for(keys.size(), threads_, kChunk, [in = batch.data(), order = keys.data(), out = sorted.data()](std::size_t b, std::size_t e, int) {
        for (std::size_t i = b; i < e; ++i) {
          if (i + kAhead < e) __builtin_prefetch(&in[order[i + kAhead] & 0xffffffffu]);
          out[i] = in[order[i] & 0xffffffffu];
        }
      });
    } else {
      std::vector<std::pair<std::uint64_t, std::uint32_t>> wide(batch.size());
      for (std::uint32_t i = 0; i < batch.size(); ++i) wide[i] = {code_of(batch[i]), i};
      std::sort(wide.begin(), wide.end());
      for (std::size_t i = 0; i < wide.size(); ++i) sorted[i] = batch[wide[i].second];
    }
    splat_photons(sorted.data(), sorted.size());
  } else {
    splat_photons(batch.data(), batch.size());  // batch order: no copy needed
  }
  splat_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

BuildStats OctreeSplatStore::finish() {
  if (!pending_.empty()) {
    if (params_.filter == "adaptive") {
      const auto tp = std::chrono::steady_clock::now();
      adaptive_widths(pending_);
      splat_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count();
    }
    splat_batch(pending_);
  }
  scratch_vector<SplatPhoton>().swap(pending_);
  auto t0 = std::chrono::steady_clock::now();
  if (params_.crease == "plane" && params_.crease_coverage) renormalize_crease_coverage();
  const vec3* normals = octree_.normals().data();
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    const dvec3 sum = cells_[i].accum;
    cells_[i].voxel = Voxel{normals[i], Rgb(sum)};
  }
  if (packed_)
    answers_.build(octree_, [&](std::size_t i) { return std::pair(cells_[i].voxel.normal, cells_[i].voxel.irradiance); });
  finished_ = true;
  packed_ready_ = packed_;
  const std::size_t accum_bytes = cells_.size() * sizeof(Cell) + center_points_.size() * sizeof(vec3);
  big_vector<vec3>().swap(center_points_);
  scratch_vector<SplatPhoton>().swap(splat_scratch_);
  const double finish_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  BuildStats s;
  s.build_s = prepare_s_ + splat_s_ + finish_s;  // voxelize and set up, splat, convert
  s.photons_stored = photons_;
  s.memory_bytes = memory_bytes();
  s.detail = "voxelize_s=" + std::to_string(vox_stats_.seconds) + ";prepare_s=" + std::to_string(prepare_s_) + ";finish_s=" + std::to_string(finish_s) + ";splat_s=" + std::to_string(splat_s_) +
             ";voxels=" + std::to_string(vox_stats_.voxels) + ";nodes=" + std::to_string(vox_stats_.nodes) +
             ";leaves=" + std::to_string(vox_stats_.leaves) + ";splats=" + std::to_string(splats_) + ";lost_photons=" + std::to_string(lost_) + ";splat_passes=" + std::to_string(passes_) +
             ";filter_radius=" + std::to_string(h_) + ";voxel_side=" + std::to_string(octree_.voxel_side()) +
             ";splat_accum_bytes=" + std::to_string(accum_bytes);
  return s;
}

// Batched descents: VoxelOctree::leaf_entries_batched (32 in flight, shared with kd_to_octree).
// index = hash: all slot reads of a chunk issued before the first is used, then all voxel-list
// reads: two rounds of independent misses per chunk.
void OctreeSplatStore::hash_batch(const QueryPoint* q, Rgb* out, std::size_t n) const {
  constexpr std::size_t kChunk = 32;
  std::uint64_t key[kChunk];
  std::uint32_t entry[kChunk];
  for (std::size_t b = 0; b < n; b += kChunk) {
    const std::size_t m = std::min(kChunk, n - b);
    for (std::size_t i = 0; i < m; ++i) {
      std::uint32_t c[3];
      key[i] = octree_.cell_of(q[b + i].position, c) ? LeafHash::key_of(c) : 0;
      if (key[i]) __builtin_prefetch(hash_.home_slot(key[i]));
    }
    for (std::size_t i = 0; i < m; ++i) {
      entry[i] = key[i] ? hash_.probe(key[i]) : 0;
      if (entry[i]) __builtin_prefetch(&cells_[VoxelOctree::first_voxel(entry[i])]);
    }
    for (std::size_t i = 0; i < m; ++i) out[b + i] = lookup(entry[i], q[b + i].normal);
  }
}

void OctreeSplatStore::irradiance_batch(const QueryPoint* q, Rgb* out, std::size_t n) const {
  if (n == 1 || filtered_) {  // nothing to overlap (direct visualization), or 8 leaves per query: one at a time
    for (std::size_t i = 0; i < n; ++i) out[i] = irradiance(q[i].position, q[i].normal);
    return;
  }
  if (use_hash_) {
    hash_batch(q, out, n);
    return;
  }
  if (packed_ready_) {  // before finish(), the descent's black answers below
    answers_.for_each_address_batched(
        n, [&](std::size_t i) -> const vec3& { return q[i].position; }, [&](std::size_t i, const LeafAnswers::Address& a) { out[i] = packed_lookup(answers_, a, q[i].normal, query_cos_); });
    return;
  }
  octree_.leaf_entries_batched(
      n, [&](std::size_t i) -> const vec3& { return q[i].position; },
      [&](std::uint32_t entry) { __builtin_prefetch(&cells_[VoxelOctree::first_voxel(entry)]); },
      [&](std::size_t i, std::uint32_t entry) { out[i] = lookup(entry, q[i].normal); });
}

BuildStats OctreeSplatStore::build(const Scene& scene, const PhotonList& photons, const Params& params,
                                   const BuildContext& ctx) {
  prepare(scene, params, ctx);
  add_photons(photons);
  return finish();
}

}  // namespace octgi
