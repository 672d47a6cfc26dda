// octree_splat: the paper's store (Vostryakov 2006, sections 3.2-3.4). The scene is voxelized
// (VoxelOctree); every photon adds its power to every voxel within its filter volume whose
// normal faces the photon's incident direction, with the 2D biweight kernel of the paper's 3.3:
//   irrad += P * 3/(pi h^2) * max(0, 1 - d^2/h^2)^2,   h = (filter_width + voxel_side) / 2,
// d measured in the surface, from the photon to the voxel centre projected onto the voxel's
// average plane ("surface", default; the paper's centre distance biases off-surface voxels low)
// or to the cell centre ("center", the paper as written). A query is one descent plus the voxel
// list walk: the first voxel with dot(normal, query normal) > 0.7, else black.
// Two pipelines: build() splats a photon list; prepare/splat/finish splat photons batch by
// batch as they are traced (the paper's, no photon list). Photons are radix-sorted by Morton
// code.
// Splatting is parallel over octree regions (each voxel owned by one region, photons in a fixed
// order): bit-identical for any thread count. Accumulation in double, stored as float.
// Photon groups (consecutive photons in one cell 2^g leaves wide, g from a cost model) share one
// list of candidate voxels.
// filter = "adaptive" (not the paper's): each photon's h from a pilot count of the photon density
// in its 16-leaf cell, so a kernel holds about adaptive_k photons as k-NN's disk does (furnace,
// depth 9, 400k photons emitted: mean |error| 15.3% against kd_knn's 15.2%, the fixed filter's 57%).
// The pilot needs the whole map, so with it the stream pipeline holds its photons until finish.
// crease = "plane" (not the paper's): a photon reaches a voxel only if it lies within half a
// voxel side of the voxel's plane, so of the top face's photons only those within half a voxel
// of the shared edge still light the front face (tests/octree_crease_test.cpp: the leak 1.5
// voxels below the edge 62% lower, the top face unchanged).
// occlusion = "planes" (not the paper's): the voxels' planes stand in for the geometry between a
// photon and a voxel it would reach; if the segment from the photon to the voxel's surface point
// crosses another voxel's plane inside that voxel's cell (both ends off that plane by more than
// 5% of a voxel side, so a surface's own curved voxels do not block it), the splat is dropped:
// light no longer passes walls thinner than the kernel (two_rooms' 2 mm wall against 19.5 mm
// voxels). Cost: per photon, one pass over its candidates for the planes it lies off, and per
// splat one test per such plane (none on a flat open surface).
// The two are the crease-safe splat: a photon lights only its own surface, cut off at a crease by
// the plane test and at a wall by the occlusion test. The plane test alone cannot see a wall: the
// floors on either side of it are one plane (two_rooms, band within one kernel radius, relMSE:
// 1.37 with the plane test alone, 0.153 with both, kd_knn's 0.70; results/TABLES.md).
// lookup = "filtered" (not the paper's): irradiance interpolated trilinearly between the 8 voxel
// centres around the query, over the voxels of the query's surface only (normal within
// query_cos, plane within one voxel side), so it is continuous across voxel boundaries; where
// none of the 8 holds one, the nearest such voxel in the 27 cells around, else black
// (filtered_lookup.cpp).
// index = "hash" (not the paper's) finds the leaf through a hash of leaf Morton codes
// (stores/common/leaf_hash.h): one dependent miss instead of D - T, the same answers; measured
// no faster on coherent gather queries (see there), so the descent stays the default.
// index = "packed" (not the paper's): the hash with each voxel's answer inline
// (stores/common/leaf_answers.h): the whole query is one cache-line read, four normal tests at
// once on half-precision normals and one half-to-float conversion; answers as the descent's to
// half precision.
// Cost: splat O(voxels near the filter) per photon plus one listing by rows per photon group
// and one walk of each region per pass (region_rows.h), query
// one table read + D - T block reads (hash: one slot read; packed: one line read and no voxel
// read); memory 24 B per voxel + 4 B per node (+ 32-64 B per leaf with the hash, per voxel packed).
#pragma once
#include <array>
#include <string>

#include "stores/irradiance_store.h"
#include "stores/common/leaf_answers.h"
#include "stores/common/leaf_hash.h"
#include "stores/common/voxel_octree.h"

namespace octgi {

struct OctreeSplatParams {
  int depth = 9;
  float filter_width = 0.0f;
  std::string distance = "surface";
  bool two_sided = false;
  float query_cos = 0.7f;
  bool sort_photons = true;
  std::string index = "octree";
  std::string filter = "fixed";
  int adaptive_k = 50;
  std::string crease = "off";
  std::string lookup = "nearest";
  bool crease_coverage = true;
  std::string occlusion = "off";

  template <class V>
  void visit(V& v) {
    v("depth", depth, "octree leaf depth D", Range{1, VoxelOctree::kMaxDepth});
    v("filter_width", filter_width, "filter width (scene units), 0: two voxel sides (h = 1.5 voxel sides)",
      Range{0, 1e30});
    v("distance", distance, "where the kernel distance is measured: in the voxel's surface or to the cell centre",
      OneOf{{"surface", "center"}});
    v("two_sided", two_sided, "voxels for both sides of every surface");
    v("query_cos", query_cos, "the paper's normal test at query time: minimum dot(voxel normal, query normal)",
      Range{-1, 1});
    v("sort_photons", sort_photons, "splat in Morton order (cache locality; the same sums)");
    v("index", index, "how a query finds its leaf: the octree's descent (the paper's) or a hash of leaf codes "
      "(one dependent miss; the same answers) or packed: the hash with each voxel's answer inline (one miss for "
      "the whole query; normals and irradiance to half precision)", OneOf{{"octree", "hash", "packed"}});
    v("filter", filter, "kernel width: fixed (filter_width, the paper's) or adaptive (from a pilot count of the "
      "photon density, so a kernel holds about adaptive_k photons)", OneOf{{"fixed", "adaptive"}});
    v("adaptive_k", adaptive_k, "photons per kernel the adaptive filter aims at (k-NN's k)", Range{1, 1e6});
    v("crease", crease, "off (the paper's) or plane: a photon reaches a voxel only within half a voxel side of "
      "the voxel's plane, so one face's photons do not light the other face of a crease (with occlusion = planes: the "
      "crease-safe splat, which also stops light through walls)", OneOf{{"off", "plane"}});
    v("crease_coverage", crease_coverage, "with crease = plane: divide each voxel by the share of its kernel the plane "
      "test leaves it (the disk cut at an edge), so edges do not read low (crease_coverage.cpp)");
    v("occlusion", occlusion, "off (the paper's) or planes: a photon does not reach a voxel if the segment between "
      "them crosses another voxel's plane inside that voxel's cell (no light through walls thinner than the kernel)",
      OneOf{{"off", "planes"}});
    v("lookup", lookup, "nearest (the paper's: the query's own voxel, else black) or filtered: trilinear over the 8 "
      "nearest voxel centres of the same surface, else the nearest such voxel within reach", OneOf{{"nearest", "filtered"}});
  }
  void check() const {
    if (index == "packed" && depth > LeafAnswers::kMaxDepth)
      throw ParamError("index", 0, "parameter 'index' = packed needs depth <= " + std::to_string(LeafAnswers::kMaxDepth));
    if (lookup == "filtered" && index != "octree")
      throw ParamError("index", 0, "parameter 'index' = " + index + " has no filtered lookup (it reads the octree): use "
                       "index = octree with lookup = filtered");
    if (crease == "plane" && distance != "surface")
      throw ParamError("crease", 0, "parameter 'crease' = plane needs distance = surface (the voxel's plane point)");
  }
};

class OctreeSplatStore {
 public:
  using Params = OctreeSplatParams;
  static constexpr std::string_view name = "octree_splat";
  static std::string engine(const Params& p) {
    return "depth" + std::to_string(p.depth) + (p.index == "octree" ? "" : "_" + p.index);
  }
  static std::vector<Params> bench_variants() {
    std::vector<Params> out(6);
    out[1].depth = out[3].depth = out[5].depth = 10;
    out[2].index = out[3].index = "hash";
    out[4].index = out[5].index = "packed";
    return out;
  }

  // Photon-list pipeline: voxelize, splat all photons, finish.
  BuildStats build(const Scene& scene, const PhotonList& photons, const Params& params, const BuildContext& ctx = {});

  // Streaming pipeline (the paper's: no photon list): prepare (voxelize), splat batches in
  // photon order, finish.
  VoxelizeStats prepare(const Scene& scene, const Params& params, const BuildContext& ctx = {});
  void add_photons(const PhotonList& batch);
  BuildStats finish();

  Rgb irradiance(const vec3& x, const vec3& n) const {
    if (packed_ready_) return packed_lookup(answers_, answers_.address_at(x), n, query_cos_);
    if (filtered_) return filtered_lookup(x, n);
    return lookup(use_hash_ ? hash_.entry(x) : octree_.leaf_entry(x), n);
  }
  // f(lookup) for a loop of single queries (see octgi::with_single_lookup): a lookup per mode,
  // each irradiance's branch for it; the packed one holds the table's query constants by value.
  template <class F>
  void with_single_lookup(F&& f) const {
    if (packed_ready_) {
      f([q = answers_.query(), min_cos = query_cos_](const vec3& x, const vec3& n) { return packed_lookup(q, q.address_at(x), n, min_cos); });
    } else if (filtered_) {
      f([this](const vec3& x, const vec3& n) { return filtered_lookup(x, n); });
    } else if (use_hash_) {
      f([this](const vec3& x, const vec3& n) { return lookup(hash_.entry(x), n); });
    } else {
      f([this](const vec3& x, const vec3& n) { return lookup(octree_.leaf_entry(x), n); });
    }
  }
  // Up to 32 descents in flight, each advanced one prefetched level per visit and refilled with
  // the next query when it finishes: about 32 independent cache misses in flight instead of one.
  void irradiance_batch(const QueryPoint* q, Rgb* out, std::size_t n) const;
  std::size_t memory_bytes() const {
    return octree_.node_count() * 4 + (finished_ ? cells_.size() * sizeof(Cell) : 0) +
           (use_hash_ ? hash_.memory_bytes() : 0) + (packed_ ? answers_.memory_bytes() : 0) + pilot_h_.size() * sizeof(float);
  }
  const VoxelOctree& octree() const { return octree_; }
  float filter_radius() const { return h_; }
  // The splat kernel's h at x: filter_width's everywhere, or the adaptive width of x's pilot cell.
  float kernel_radius_at(const vec3& x) const;
  // Irradiance of voxel i (leaf order), its normal and its surface point; for tests.
  Rgb voxel_irradiance(std::size_t i) const { return cells_[i].voxel.irradiance; }
  std::size_t voxel_count() const { return finished_ ? cells_.size() : 0; }
  // Photons that reached no voxel (no surface of matching orientation in the filter): their
  // power is lost. Many suggest single-sided geometry lit from behind; try two_sided.
  std::size_t lost_photons() const { return lost_; }
  // The indices first <= j < m with out[j] >= 0, in order, into hit (room for m - first + 16):
  // the splat's branch-free compaction (vector forms per ISA, splat_pass.cpp); public for its test.
  static std::size_t compact_accepted(const float* out, std::size_t m, std::uint32_t* hit, std::size_t first = 0);

 private:
  struct Voxel {
    vec3 normal;
    Rgb irradiance;
  };
  struct SplatPhoton {
    vec3 position, incident;
    Rgb power;
    float h;  // this photon's kernel radius
  };
  struct SplatCandidates;
  // The biweight of the paper's 3.3 for one h: 1/h^2, 3/(pi h^2), and a loose float h^2 for the
  // vectorizable first test (the exact double test decides). Made once per distinct h.
  struct SplatKernel {
    explicit SplatKernel(float radius)
        : h(radius), inv_h2(1.0 / (static_cast<double>(radius) * radius)),
          norm(3.0 / (kPi * static_cast<double>(radius) * radius)), h2_loose(radius * radius * (1.0f + 1e-5f)) {}
    float h;
    double inv_h2, norm;
    float h2_loose;
  };
  void splat_photons(const SplatPhoton* photons, std::size_t n);
  void splat_batch(const scratch_vector<SplatPhoton>& batch);
  void adaptive_widths(scratch_vector<SplatPhoton>& photons);
  std::size_t pilot_cell(const vec3& p) const;
  std::size_t pilot_cell(const std::uint32_t c[3]) const;
  void hash_batch(const QueryPoint* q, Rgb* out, std::size_t n) const;
  template <class Table>  // LeafAnswers, or its Query by value
  static Rgb packed_lookup(const Table& table, const LeafAnswers::Address& a, const vec3& n, float min_cos) {
    Rgb out(0.0f);
    table.find(a, n, min_cos, out);
    return out;
  }
  int group_shift(std::size_t photons) const;
  int region_level(const SplatPhoton* photons, std::size_t n) const;
  std::size_t drop_occluded(const SplatPhoton& p, const std::uint32_t lo[3], const std::uint32_t hi[3], SplatCandidates& c,
                            std::size_t k) const;
  std::size_t splat_region(const SplatPhoton* photons, const std::uint32_t* members, std::size_t count, std::size_t r,
                           int level, int group, SplatCandidates& cand, std::uint8_t* reached);
  std::size_t splat_one(const SplatPhoton& p, const std::uint32_t lo[3], const std::uint32_t hi[3],
                        const SplatKernel& kernel, SplatCandidates& c);
  template <bool kPlane>
  static void scan_candidates(const SplatPhoton& p, const std::uint32_t lo[3], const std::uint32_t hi[3], float h2_loose,
                              float tol2, SplatCandidates& c, std::size_t b, std::size_t e);
  // lookup = filtered (filtered_lookup.cpp): the brick map's trilinear lookup on the surface.
  // Pure (reads only): the compiler may keep a query loop's other loads out of the loop.
  [[gnu::pure]] Rgb filtered_lookup(const vec3& x, const vec3& n) const;
  // crease = plane (crease_coverage.cpp): each voxel's sum divided by its kernel's reachable share.
  void renormalize_crease_coverage();
  // The paper's 3.4: the first voxel of the leaf whose normal agrees with n, else black.
  Rgb lookup(std::uint32_t entry, const vec3& n) const {
    if (entry == 0 || !finished_) return Rgb(0.0f);  // black before finish(), never a raw sum
    const Voxel* v = &cells_[VoxelOctree::first_voxel(entry)].voxel;
    for (std::uint32_t i = 0, e = VoxelOctree::voxel_run(entry); i < e; ++i)
      if (glm::dot(v[i].normal, n) > query_cos_) return v[i].irradiance;
    return Rgb(0.0f);
  }

  Params params_;
  VoxelOctree octree_;
  LeafHash hash_;  // index = hash
  bool use_hash_ = false;
  LeafAnswers answers_;  // index = packed
  bool packed_ = false;
  bool packed_ready_ = false;  // packed_ and finished: one test on the query's path
  bool filtered_ = false;  // lookup = filtered
  VoxelizeStats vox_stats_;
  // One array serves both phases: while splatting a cell is the voxel's irradiance sum in
  // double; finish() turns each, in place, into the query-time voxel (normal, irradiance), the
  // same 24 bytes. Sparing a second array spares its page faults.
  union Cell {
    dvec3 accum;
    Voxel voxel;
    Cell() : accum(0.0) {}
  };
  static_assert(sizeof(Cell) == sizeof(Voxel) && sizeof(Cell) == sizeof(dvec3));
  big_vector<Cell> cells_;
  bool finished_ = false;
  // Kernel distance targets when they are the cell centres (else the octree's surface points).
  big_vector<vec3> center_points_;
  scratch_vector<SplatPhoton> splat_scratch_;  // a batch in splat order; reused across batches
  static constexpr std::size_t kStreamBatch = std::size_t{1} << 19;  // photons per splat pass when streaming
  // Photons not yet splatted, already in the splat's 40 bytes (filter = adaptive: all of them,
  // until the pilot count sets their h).
  scratch_vector<SplatPhoton> pending_;  // resized without a fill: add_photons writes it all
  std::vector<float> pilot_h_;              // filter = adaptive: kernel radius per pilot cell
  int pilot_shift_ = 0;                     // pilot cells are 2^pilot_shift_ leaves wide
  float h_ = 1.0f, query_cos_ = 0.7f;
  float plane_tol2_ = kInf;  // crease = plane: (half a voxel side)^2, else no plane test
  float occlusion_eps_ = 0;  // occlusion = planes: the 5%-of-a-side margin; 0: no occlusion test
  double splat_s_ = 0, prepare_s_ = 0;
  std::size_t photons_ = 0, splats_ = 0, lost_ = 0, passes_ = 0;  // passes_: splat passes (stream batches)
  int threads_ = 1;
};

static_assert(IrradianceStore<OctreeSplatStore>);
static_assert(BatchIrradianceStore<OctreeSplatStore> && StreamingIrradianceStore<OctreeSplatStore>);

}  // namespace octgi
