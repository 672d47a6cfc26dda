// kd_to_octree (Christensen & Batali 2004, "An irradiance atlas for global illumination in
// complex production scenes"): the photons go into a kd_knn photon map first; then every voxel of
// the same voxelized octree as octree_splat gets the k-NN irradiance estimate at its surface
// point (the cell centre projected onto the voxel's plane) with its normal, and weight 1 where
// the estimate found photons. MIP levels: every interior node holds the weight-averaged voxels
// of its subtree, clustered by the same 45-degree rule. A query descends like octree_splat; with
// mip_fallback, a leaf voxel of weight 0 (no estimate) falls back to the deepest ancestor voxel
// of matching normal that has weight, the "filtered across levels" lookup.
// Queries find their leaf exactly as octree_splat's do (the dense top table, then D - T block
// reads; batched: 32 pipelined descents, VoxelOctree::leaf_entries_batched), so the two stores'
// query times compare their fills, not their code; only a leaf without a matching filled voxel
// walks the path again for the MIP fallback. index = "packed": octree_splat's packed hash
// (stores/common/leaf_answers.h) with the same layout and query code.
// Build: kd_knn balance + one k-NN estimate per voxel + one pass per level. Query: O(D - T).
#pragma once
#include "stores/irradiance_store.h"
#include "stores/kd_knn/kd_knn_store.h"
#include "stores/common/leaf_answers.h"
#include "stores/common/voxel_octree.h"

namespace octgi {

struct KdToOctreeParams {
  KdKnnParams knn;  // the estimate that fills the voxels
  int depth = 9;
  bool two_sided = false;
  float query_cos = 0.7f;
  bool mip_fallback = true;
  std::string index = "octree";

  template <class V>
  void visit(V& v) {
    knn.visit(v);
    v("depth", depth, "octree leaf depth", Range{1, VoxelOctree::kMaxDepth});
    v("two_sided", two_sided, "voxels for both sides of every surface");
    v("query_cos", query_cos, "normal test at query time: minimum dot(voxel normal, query normal)", Range{-1, 1});
    v("mip_fallback", mip_fallback, "empty leaf voxels read the nearest filled ancestor level");
    v("index", index, "how a query finds its leaf voxel: the octree's descent, or packed: octree_splat's hash "
      "with each voxel's answer inline (stores/common/leaf_answers.h; the MIP fallback still descends)",
      OneOf{{"octree", "packed"}});
  }
  void check() const {
    if (index == "packed" && depth > LeafAnswers::kMaxDepth)
      throw ParamError("index", 0, "parameter 'index' = packed needs depth <= " + std::to_string(LeafAnswers::kMaxDepth));
  }
};

class KdToOctreeStore {
 public:
  using Params = KdToOctreeParams;
  static constexpr std::string_view name = "kd_to_octree";
  static std::string engine(const Params& p) { return "depth" + std::to_string(p.depth) + (p.index == "octree" ? "" : "_" + p.index); }
  static std::vector<Params> bench_variants() {
    std::vector<Params> out(2);
    out[1].index = "packed";
    return out;
  }

  BuildStats build(const Scene& scene, const PhotonList& photons, const Params& params, const BuildContext& ctx = {});
  // Inline, as octree_splat's: a call per query would add instructions to the window that the
  // next queries' misses need (single queries overlap only as far as the window reaches).
  Rgb irradiance(const vec3& x, const vec3& n) const {
    if (packed_) return packed_answer(answers_, answers_.address_at(x), x, n);
    return answer(octree_.leaf_entry(x), x, n);
  }
  // As octree_splat's: a lookup per index, the packed one holding the table's query constants by value.
  template <class F>
  void with_single_lookup(F&& f) const {
    if (packed_) {
      f([this, q = answers_.query()](const vec3& x, const vec3& n) { return packed_answer(q, q.address_at(x), x, n); });
    } else {
      f([this](const vec3& x, const vec3& n) { return answer(octree_.leaf_entry(x), x, n); });
    }
  }
  // octree_splat's batched descents (VoxelOctree::leaf_entries_batched); the same answers.
  void irradiance_batch(const QueryPoint* q, Rgb* out, std::size_t n) const;
  std::size_t memory_bytes() const {
    return octree_.node_count() * 4 + mip_entry_.size() * 4 + voxels_.size() * sizeof(Voxel) +
           (packed_ ? answers_.memory_bytes() : 0);
  }
  const VoxelOctree& octree() const { return octree_; }

 private:
  // The query-time voxel, octree_splat's 24 bytes: a voxel is filled (weight > 0 in the MIP sums)
  // exactly when its irradiance is not zero, so the weight is not stored. Once built, an unfilled
  // leaf voxel's normal is NaN, so no query matches it.
  struct Voxel {
    vec3 normal;
    Rgb irradiance;
    bool filled() const { return irradiance.r > 0 || irradiance.g > 0 || irradiance.b > 0; }
  };
  template <class Table>  // LeafAnswers, or its Query by value
  Rgb packed_answer(const Table& table, const LeafAnswers::Address& a, const vec3& x, const vec3& n) const {
    Rgb out(0.0f);
    if (table.find(a, n, query_cos_, out)) return out;
    return fallback_ ? mip_fallback(x, n) : out;
  }
  // The leaf's matching filled voxel (found by octree_splat's descent, the shared fast path), else
  // the MIP fallback along x's path from the root.
  Rgb answer(std::uint32_t leaf, const vec3& x, const vec3& n) const {
    if (leaf != 0)
      if (const Voxel* vox = match(leaf, n)) return vox->irradiance;
    return fallback_ ? mip_fallback(x, n) : Rgb(0.0f);
  }
  // Reads only (see octree_splat's filtered_lookup); cold: the rare path, so a query loop keeps
  // its registers for the leaf's own voxels.
  [[gnu::pure, gnu::cold]] Rgb mip_fallback(const vec3& x, const vec3& n) const;
  const Voxel* match(std::uint32_t entry, const vec3& n) const {
    const Voxel* v = voxels_.data() + VoxelOctree::first_voxel(entry);
    for (std::uint32_t i = 0, e = VoxelOctree::voxel_run(entry); i < e; ++i)
      if (glm::dot(v[i].normal, n) > query_cos_) return v + i;  // an unfilled voxel's normal is NaN (build)
    return nullptr;
  }
  VoxelOctree octree_;
  big_vector<Voxel> voxels_;           // leaf voxels first (leaf order), then MIP voxels
  big_vector<std::uint32_t> mip_entry_;  // per node slot: its subtree's averaged voxels (0: none)
  LeafAnswers answers_;  // index = packed
  bool packed_ = false;
  float query_cos_ = 0.7f;
  bool fallback_ = true;
};

static_assert(IrradianceStore<KdToOctreeStore> && BatchIrradianceStore<KdToOctreeStore>);

}  // namespace octgi
