// kd_to_octree store; see kd_to_octree_store.h.
#include "stores/kd_to_octree/kd_to_octree_store.h"

#include <chrono>
#include <limits>

#include "tracer/core/parallel.h"

namespace octgi {

BuildStats KdToOctreeStore::build(const Scene& scene, const PhotonList& photons, const Params& params,
                                  const BuildContext& ctx) {
  validate_params(params);
  auto t0 = std::chrono::steady_clock::now();
  const int threads = ctx.thread_count();
  VoxelizeStats vs = octree_.build(scene, VoxelizeParams{params.depth, params.two_sided, threads});
  KdKnnStore knn;
  BuildStats ks = knn.build(scene, photons, params.knn, ctx);
  auto t1 = std::chrono::steady_clock::now();
  const std::size_t n = octree_.voxel_count();
  voxels_.resize(n);
  parallel_for(n, threads, 4096, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t i = b; i < e; ++i) {
      const vec3 nrm = octree_.normals()[i];
      const Rgb irr = knn.irradiance(octree_.surface_points()[i], nrm);
      voxels_[i] = Voxel{nrm, irr};
    }
  });
  auto t2 = std::chrono::steady_clock::now();
  query_cos_ = params.query_cos;
  fallback_ = params.mip_fallback;
  // MIP levels, bottom-up by recursion over the blocks: a node's voxels are its children's
  // voxels clustered within 45 degrees, irradiance weight-averaged, weights summed.
  const auto& nodes = octree_.nodes();
  mip_entry_.assign(nodes.size(), 0);
  const float cos45 = std::cos(glm::radians(45.0f));
  struct Cluster {
    vec3 normal_sum;
    dvec3 irr_sum;
    double weight;
  };
  // The clusters of the subtree under the node whose entry is nodes[slot] (an entry at `level`),
  // into out; an interior node's clusters are also stored as its MIP voxels (mip_entry_[slot]).
  auto reduce = [&](auto&& self, std::uint32_t slot, int level, std::vector<Cluster>& out) -> void {
    const std::uint32_t v = nodes[slot];
    out.clear();
    if (v == 0) return;
    auto add = [&](const vec3& nrm, const Rgb& irr, double w) {
      for (Cluster& c : out)
        if (glm::dot(glm::normalize(c.normal_sum), nrm) > cos45) {
          c.normal_sum += nrm * static_cast<float>(std::max(w, 1e-9));
          c.irr_sum += dvec3(irr) * w;
          c.weight += w;
          return;
        }
      if (out.size() < VoxelOctree::kMaxVoxelsPerCell) out.push_back({nrm * static_cast<float>(std::max(w, 1e-9)), dvec3(irr) * w, w});
    };
    if (level == octree_.depth()) {
      for (std::uint32_t i = VoxelOctree::first_voxel(v), e = i + VoxelOctree::voxel_run(v); i < e; ++i)
        add(voxels_[i].normal, voxels_[i].irradiance, voxels_[i].filled() ? 1.0 : 0.0);
      return;
    }
    std::vector<Cluster> child;
    for (std::uint32_t o = 0; o < 8; ++o) {
      self(self, v + o, level + 1, child);
      for (const Cluster& c : child)
        if (c.weight > 0) add(glm::normalize(c.normal_sum), Rgb(c.irr_sum / c.weight), c.weight);
    }
    if (out.empty()) return;
    mip_entry_[slot] = ((static_cast<std::uint32_t>(voxels_.size()) + 1) << 3) | static_cast<std::uint32_t>(out.size() - 1);
    for (const Cluster& c : out)
      voxels_.push_back(Voxel{glm::normalize(c.normal_sum), Rgb(c.weight > 0 ? c.irr_sum / c.weight : dvec3(0.0))});
  };
  std::vector<Cluster> scratch;
  for (std::uint32_t o = 0; o < 8; ++o) reduce(reduce, o, 1, scratch);
  packed_ = params.index == "packed";
  if (packed_) answers_.build(octree_, [&](std::size_t i) { return std::pair(voxels_[i].normal, voxels_[i].irradiance); }, false);
  // An unfilled leaf voxel's normal becomes NaN, as the packed table leaves it out: no query
  // normal passes dot(NaN, n) > query_cos, so match() finds the first filled matching voxel
  // without a filled() test, with octree_splat's loop (the MIP levels above are built).
  for (std::size_t i = 0; i < n; ++i)
    if (!voxels_[i].filled()) voxels_[i].normal = vec3(std::numeric_limits<float>::quiet_NaN());
  auto t3 = std::chrono::steady_clock::now();
  auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
  BuildStats s;
  s.build_s = secs(t0, t3);
  s.photons_stored = photons.size();
  s.memory_bytes = memory_bytes();
  s.detail = "voxelize_s=" + std::to_string(vs.seconds) + ";balance_s=" + std::to_string(ks.build_s) +
             ";fill_s=" + std::to_string(secs(t1, t2)) + ";mip_s=" + std::to_string(secs(t2, t3)) +
             ";voxels=" + std::to_string(n) + ";mip_voxels=" + std::to_string(voxels_.size() - n) +
             ";knn_memory_bytes=" + std::to_string(ks.memory_bytes);
  return s;
}

void KdToOctreeStore::irradiance_batch(const QueryPoint* q, Rgb* out, std::size_t n) const {
  if (packed_) {
    answers_.for_each_address_batched(
        n, [&](std::size_t i) -> const vec3& { return q[i].position; }, [&](std::size_t i, const LeafAnswers::Address& a) { out[i] = packed_answer(answers_, a, q[i].position, q[i].normal); });
    return;
  }
  octree_.leaf_entries_batched(
      n, [&](std::size_t i) -> const vec3& { return q[i].position; },
      [&](std::uint32_t entry) { __builtin_prefetch(voxels_.data() + VoxelOctree::first_voxel(entry)); },
      [&](std::size_t i, std::uint32_t entry) { out[i] = answer(entry, q[i].position, q[i].normal); });
}

Rgb KdToOctreeStore::mip_fallback(const vec3& x, const vec3& n) const {
  std::uint32_t c[3];
  if (!octree_.cell_of(x, c)) return Rgb(0.0f);
  const auto& nodes = octree_.nodes();
  std::uint32_t path[VoxelOctree::kMaxDepth + 1];
  int depth = 0;
  std::uint32_t block = 0;
  for (int shift = octree_.depth() - 1; shift >= 0; --shift) {
    const std::uint32_t slot = block + VoxelOctree::octant_of(c, shift);
    const std::uint32_t v = nodes[slot];
    if (v == 0) break;
    path[depth++] = slot;
    if (shift == 0) break;  // the leaf itself had no match (answer() looked)
    block = v;
  }
  // Deepest ancestor (interior node on the path) with a matching filled voxel.
  for (int i = depth - 1; i >= 0; --i) {
    const std::uint32_t e = mip_entry_[path[i]];
    if (e == 0) continue;
    if (const Voxel* vox = match(e, n)) return vox->irradiance;
  }
  return Rgb(0.0f);
}

}  // namespace octgi
