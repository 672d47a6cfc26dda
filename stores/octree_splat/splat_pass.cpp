// octree_splat's splat pass (see octree_splat_store.h): the photons of a batch listed under the
// regions their filter boxes touch, regions splatted in parallel, and within a region photon
// groups that share one candidate-voxel list, each photon scanning it with vector loops (the
// paper's 3.3 filter volume, facing test and kernel, plus crease and occlusion tests where
// asked). A group lists its candidates as row slices of the region's voxels (RegionRows, built
// once per region and pass), not by an octree walk per group. Each voxel receives its photons in
// photon order: sums bit-identical for any thread count. The list runs in z order, so a photon
// scans only its own z layers of it. Cost per photon: a scan of about (2^g + 2h) (2h + 1)
// candidates on a surface not facing z ((2^g + 2h)^2 on one that does) plus its share of the
// list. Figure 1's pass (depth 8, 8 mm filter, 18 voxels reached a photon): lists of 115
// candidates a photon on 2 threads (regions cut them; 224 on one), of which it scans 83 (154).
#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "stores/common/region_lists.h"
#include "stores/octree_splat/octree_splat_store.h"
#include "stores/octree_splat/region_rows.h"
#include "tracer/core/parallel.h"

namespace octgi {

// Candidate voxels of one photon group, structure of arrays so the per-photon scan vectorizes.
// Grown by doubling, checked once per leaf, never shrunk: no allocation in the steady state.
struct OctreeSplatStore::SplatCandidates {
  std::vector<float> px, py, pz, nx, ny, nz;
  std::vector<std::uint32_t> cx, cy, cz, voxel;
  std::vector<std::uint32_t> accepted;  // scratch of the per-photon scan
  std::vector<std::uint32_t> blockers;  // scratch: the candidates whose plane the photon lies off
  std::vector<float> photon_offset;     // scratch: the photon's distance to each candidate's plane
  std::array<std::vector<float>, 10> block_f;  // scratch: the blockers' points, normals, offsets, cells
  std::vector<float> d2;                // scratch of the per-photon scan
  std::vector<std::array<std::uint32_t, 6>> ranges;  // the group's photons' leaf ranges (lo, hi)
  std::size_t n = 0;
  // Candidates [0, targets) are the region's voxels, the splat targets; with occlusion = planes
  // the rest are the voxels beyond the region, listed only as blockers.
  std::size_t targets = 0;
  std::size_t size() const { return n; }
  void clear() { n = targets = 0; }
  void reserve_more(std::size_t extra) {
    if (n + extra <= voxel.size()) return;
    const std::size_t cap = std::max<std::size_t>(2 * voxel.size(), n + extra);
    for (auto* v : {&px, &py, &pz, &nx, &ny, &nz, &photon_offset}) v->resize(cap);
    for (auto* v : {&cx, &cy, &cz, &voxel}) v->resize(cap);
    accepted.resize(cap + 16);  // compact_accepted stores whole vectors
    blockers.resize(cap + 1);
    for (auto& v : block_f) v.resize(cap);
    d2.resize(cap);
  }
  void push(const vec3& nrm, const vec3& p, std::uint32_t v, const std::uint32_t c[3]) {
    px[n] = p.x, py[n] = p.y, pz[n] = p.z;
    nx[n] = nrm.x, ny[n] = nrm.y, nz[n] = nrm.z;
    cx[n] = c[0], cy[n] = c[1], cz[n] = c[2], voxel[n] = v;
    ++n;
  }
  // Voxels [b, e) of a region's rows, block-copied array by array.
  void append(const RegionRows& rows, std::uint32_t b, std::uint32_t e) {
    reserve_more(e - b);
    auto copy = [&](const auto& from, auto& to) { std::copy(from.begin() + b, from.begin() + e, to.begin() + n); };
    copy(rows.px, px), copy(rows.py, py), copy(rows.pz, pz), copy(rows.nx, nx), copy(rows.ny, ny), copy(rows.nz, nz);
    copy(rows.cx, cx), copy(rows.cy, cy), copy(rows.cz, cz), copy(rows.voxel, voxel);
    n += e - b;
  }
  RegionRows rows;  // the current region's voxels by rows (regions at most RegionRows::kMaxSide wide)
  // Listed by rows, the targets run in z order: z_start[k] is the first target with cz >= z_lo + k
  // (k = 0 .. z layers), so a photon scans only the targets of its own z range. Empty: unsorted.
  std::vector<std::uint32_t> z_start;
  std::uint32_t z_lo = 0, z_hi = 0;
  void index_z(std::uint32_t lo, std::uint32_t hi) {
    z_lo = lo, z_hi = hi;
    z_start.resize(hi - lo + 2);
    std::size_t j = 0;
    for (std::uint32_t k = 0; k <= hi - lo + 1; ++k) {
      while (j < targets && cz[j] < lo + k) ++j;
      z_start[k] = static_cast<std::uint32_t>(j);
    }
  }
  // The targets [b, e) a photon whose leaf range spans z in [lo, hi] can reach.
  void z_range(std::uint32_t lo, std::uint32_t hi, std::size_t& b, std::size_t& e) const {
    if (z_start.empty()) {
      b = 0, e = targets;
      return;
    }
    lo = std::max(lo, z_lo), hi = std::min(hi, z_hi);
    if (lo > hi) {
      b = e = 0;
      return;
    }
    b = z_start[lo - z_lo], e = z_start[hi - z_lo + 1];
  }
};

// Photons of one group share one candidate-voxel list: consecutive (Morton-sorted) photons in
// the same cell 2^g leaves wide. One candidate listing then serves the whole group instead of
// one per photon; each photon scans the list with plain array loops. The g chosen minimizes the
// expected work per photon: a scan of about (2^g + 2h)^2 candidates (h in leaves, per surface
// the group cell crosses), plus its share of building that list, which costs kListCost scans
// per candidate and is shared by the group's rho 4^g photons (rho: this batch's photons per
// surface leaf). kListCost = 10 was measured (cornell_bunnies, depths 7-10, default and 8 mm
// filters: the model's g was the fastest of the g tried) when each group walked the octree;
// with the listing by rows, Figure 1's packed pass gave g = 1, 2 and 3 the same time within
// noise (splat medians 0.56-0.62 s, 4 interleaved rounds), so the model stays.
int OctreeSplatStore::group_shift(std::size_t photons) const {
  constexpr double kListCost = 10.0;
  const double rho = static_cast<double>(photons) / static_cast<double>(std::max<std::size_t>(1, octree_.voxel_count()));
  const double filter_leaves = 2.0 * h_ / octree_.voxel_side();
  auto work_per_photon = [&](int g) {
    const double side = std::ldexp(1.0, g), reach = side + filter_leaves;
    return reach * reach * (1.0 + kListCost / (rho * side * side));
  };
  int g = 0;
  while (g < octree_.depth() && work_per_photon(g + 1) < work_per_photon(g)) ++g;
  return g;
}

// occlusion = planes: of the k accepted candidates (c.accepted), keeps those whose segment from
// the photon crosses no blocking plane; returns how many are kept (compacted in place).
// Blockers are the candidates whose plane the photon lies off by more than the margin: on a
// flat open surface none, so the test costs one pass over the candidates there.
std::size_t OctreeSplatStore::drop_occluded(const SplatPhoton& p, const std::uint32_t lo[3], const std::uint32_t hi[3],
                                           SplatCandidates& c, std::size_t k) const {
  const float eps = occlusion_eps_;
  const std::size_t m = c.size();
  const float ox = p.position.x, oy = p.position.y, oz = p.position.z;
  const float* __restrict px = c.px.data();
  const float* __restrict py = c.py.data();
  const float* __restrict pz = c.pz.data();
  const float* __restrict nx = c.nx.data();
  const float* __restrict ny = c.ny.data();
  const float* __restrict nz = c.nz.data();
  const std::uint32_t* __restrict cx = c.cx.data();
  const std::uint32_t* __restrict cy = c.cy.data();
  const std::uint32_t* __restrict cz = c.cz.data();
  float* __restrict off = c.photon_offset.data();  // the photon's signed distance to each plane
  std::uint32_t* __restrict blockers = c.blockers.data();
  // A segment to a voxel of the photon's filter box stays in the box: only its cells can block.
  const std::uint32_t lx = lo[0], ly = lo[1], lz = lo[2], hx = hi[0], hy = hi[1], hz = hi[2];
  for (std::size_t j = 0; j < m; ++j) {
    const float d = (nx[j] * (ox - px[j]) + ny[j] * (oy - py[j])) + nz[j] * (oz - pz[j]);
    const bool inside = (cx[j] >= lx) & (cx[j] <= hx) & (cy[j] >= ly) & (cy[j] <= hy) & (cz[j] >= lz) & (cz[j] <= hz);
    off[j] = inside ? d : 0.0f;
  }
  std::size_t b = 0;
  for (std::size_t j = 0; j < m; ++j) {
    blockers[b] = static_cast<std::uint32_t>(j);
    b += std::abs(off[j]) > eps;
  }
  if (b == 0) return k;
  // The blocking planes gathered into contiguous arrays (cell corners in leaf units as floats),
  // so the test of one segment against all of them is one branch-free vector loop.
  float* __restrict bx = c.block_f[0].data();
  float* __restrict by = c.block_f[1].data();
  float* __restrict bz = c.block_f[2].data();
  float* __restrict bnx = c.block_f[3].data();
  float* __restrict bny = c.block_f[4].data();
  float* __restrict bnz = c.block_f[5].data();
  float* __restrict boff = c.block_f[6].data();
  float* __restrict bcx = c.block_f[7].data();
  float* __restrict bcy = c.block_f[8].data();
  float* __restrict bcz = c.block_f[9].data();
  for (std::size_t t = 0; t < b; ++t) {
    const std::uint32_t v = blockers[t];
    bx[t] = px[v], by[t] = py[v], bz[t] = pz[v], bnx[t] = nx[v], bny[t] = ny[v], bnz[t] = nz[v], boff[t] = off[v];
    bcx[t] = static_cast<float>(cx[v]), bcy[t] = static_cast<float>(cy[v]), bcz[t] = static_cast<float>(cz[v]);
  }
  const vec3 origin = octree_.origin();
  const float inv_side = 1.0f / octree_.voxel_side();
  // The photon in leaf units: the crossing point is p + s (q - p), compared with the cell.
  const float lox = (ox - origin.x) * inv_side, loy = (oy - origin.y) * inv_side, loz = (oz - origin.z) * inv_side;
  std::uint32_t* __restrict hit = c.accepted.data();
  std::size_t kept = 0;
  for (std::size_t i = 0; i < k; ++i) {
    const std::uint32_t j = hit[i];
    const float qx = px[j], qy = py[j], qz = pz[j];
    const float ex = (qx - ox) * inv_side, ey = (qy - oy) * inv_side, ez = (qz - oz) * inv_side;
    int blocked = 0;
    for (std::size_t t = 0; t < b; ++t) {
      const float a0 = boff[t];
      const float a1 = (bnx[t] * (qx - bx[t]) + bny[t] * (qy - by[t])) + bnz[t] * (qz - bz[t]);
      // Where the segment meets the plane (meaningful only when the ends are on either side).
      const float s = a0 / (a0 - a1);
      const float lx = lox + s * ex, ly = loy + s * ey, lz = loz + s * ez;
      const bool crosses = ((a0 > 0.0f) != (a1 > 0.0f)) & (std::abs(a1) > eps);
      const bool in_cell = (lx >= bcx[t]) & (lx <= bcx[t] + 1.0f) & (ly >= bcy[t]) & (ly <= bcy[t] + 1.0f) &
                           (lz >= bcz[t]) & (lz <= bcz[t] + 1.0f);
      blocked |= crosses & in_cell;
    }
    hit[kept] = j;
    kept += blocked == 0;
  }
  return kept;
}

#if defined(__AVX2__) && !defined(__AVX512F__)
namespace {
// For each 8-bit mask, the positions of its set bits in order, one per byte: AVX2 has no
// compress, so a table lookup and a widening stand in for it.
constexpr std::array<std::uint64_t, 256> kSetBitPositions = [] {
  std::array<std::uint64_t, 256> t{};
  for (unsigned mask = 0; mask < 256; ++mask) {
    int out = 0;
    for (unsigned bit = 0; bit < 8; ++bit)
      if (mask >> bit & 1u) t[mask] |= static_cast<std::uint64_t>(bit) << (8 * out++);
  }
  return t;
}();
}  // namespace
#endif

// The indices first <= j < m with out[j] >= 0, in order, into hit (room for m - first + 16). With AVX-512, 16
// at a time by a register compress (the scalar loop was a fifth of splat_one); the memory form
// of the compress is microcoded on AMD and not used. With AVX2, 8 at a time by a table of the
// 256 masks' set-bit positions.
std::size_t OctreeSplatStore::compact_accepted(const float* out, std::size_t m, std::uint32_t* hit, std::size_t first) {
  std::size_t k = 0, j = first;
#if defined(__AVX512F__)
  __m512i index = _mm512_add_epi32(_mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15),
                                   _mm512_set1_epi32(static_cast<int>(first)));
  for (; j + 16 <= m; j += 16) {
    const __mmask16 keep = _mm512_cmp_ps_mask(_mm512_loadu_ps(out + j), _mm512_setzero_ps(), _CMP_GE_OQ);
    _mm512_storeu_si512(hit + k, _mm512_maskz_compress_epi32(keep, index));
    k += static_cast<std::size_t>(std::popcount(static_cast<unsigned>(keep)));
    index = _mm512_add_epi32(index, _mm512_set1_epi32(16));
  }
#elif defined(__AVX2__)
  for (; j + 8 <= m; j += 8) {
    const unsigned keep = static_cast<unsigned>(
        _mm256_movemask_ps(_mm256_cmp_ps(_mm256_loadu_ps(out + j), _mm256_setzero_ps(), _CMP_GE_OQ)));
    const __m256i positions = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(static_cast<long long>(kSetBitPositions[keep])));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(hit + k),
                        _mm256_add_epi32(positions, _mm256_set1_epi32(static_cast<int>(j))));
    k += static_cast<std::size_t>(std::popcount(keep));
  }
#endif
  for (; j < m; ++j) {
    hit[k] = static_cast<std::uint32_t>(j);
    k += out[j] >= 0.0f;
  }
  return k;
}

// The per-photon test of candidates [b, e) into out (d2 where accepted, else -1): the paper's
// filter volume (the photon's leaf range lo..hi), its facing test and the kernel's reach, with
// kPlane the crease test. The cells compare as signed integers (they are below 2^kMaxDepth):
// AVX2 has no unsigned compare, which GCC emulates with a max and an equality each.
template <bool kPlane>
void OctreeSplatStore::scan_candidates(const SplatPhoton& p, const std::uint32_t lo[3], const std::uint32_t hi[3],
                                       float h2_loose, float tol2, SplatCandidates& c, std::size_t b, std::size_t e) {
  const float* __restrict px = c.px.data();
  const float* __restrict py = c.py.data();
  const float* __restrict pz = c.pz.data();
  const float* __restrict nx = c.nx.data();
  const float* __restrict ny = c.ny.data();
  const float* __restrict nz = c.nz.data();
  // Signed and unsigned variants of one type may alias.
  const std::int32_t* __restrict cx = reinterpret_cast<const std::int32_t*>(c.cx.data());
  const std::int32_t* __restrict cy = reinterpret_cast<const std::int32_t*>(c.cy.data());
  const std::int32_t* __restrict cz = reinterpret_cast<const std::int32_t*>(c.cz.data());
  float* __restrict out = c.d2.data();
  const float ox = p.position.x, oy = p.position.y, oz = p.position.z;
  const float ix = p.incident.x, iy = p.incident.y, iz = p.incident.z;
  // lo - 1 < c < hi + 1: one signed compare each.
  const std::int32_t lx = static_cast<std::int32_t>(lo[0]) - 1, ly = static_cast<std::int32_t>(lo[1]) - 1,
                     lz = static_cast<std::int32_t>(lo[2]) - 1, hx = static_cast<std::int32_t>(hi[0]) + 1,
                     hy = static_cast<std::int32_t>(hi[1]) + 1, hz = static_cast<std::int32_t>(hi[2]) + 1;
  for (std::size_t j = b; j < e; ++j) {
    const float dx = px[j] - ox, dy = py[j] - oy, dz = pz[j] - oz;
    const float d2 = (dx * dx + dy * dy) + dz * dz;
    const float facing = (nx[j] * ix + ny[j] * iy) + nz[j] * iz;
    const bool inside = (cx[j] > lx) & (cx[j] < hx) & (cy[j] > ly) & (cy[j] < hy) & (cz[j] > lz) & (cz[j] < hz);
    bool keep = (facing > 0.0f) & inside & (d2 < h2_loose);
    if constexpr (kPlane) {
      const float plane = (nx[j] * dx + ny[j] * dy) + nz[j] * dz;  // the photon's distance to the voxel's plane
      keep &= plane * plane < tol2;
    }
    out[j] = keep ? d2 : -1.0f;
  }
}

// One photon against its group's candidates: the paper's filter volume (the photon's leaf
// range lo..hi), its facing test and the biweight kernel, accumulated in double. Returns the
// voxels reached.
std::size_t OctreeSplatStore::splat_one(const SplatPhoton& p, const std::uint32_t lo[3], const std::uint32_t hi[3],
                                        const SplatKernel& kernel, SplatCandidates& c) {
  const double inv_h2 = kernel.inv_h2, norm = kernel.norm;
  const float h2_loose = kernel.h2_loose;
  const std::size_t m = c.targets;
  std::size_t b = 0, e = m;
  c.z_range(lo[2], hi[2], b, e);
  float* out = c.d2.data();
  // Without a crease test the plane term is left out: plane^2 < inf holds wherever d2 < h^2 and
  // the facing test do (|plane| <= |n| |d|, and a NaN normal fails the facing test), so the
  // answers are the same.
  if (plane_tol2_ == kInf) scan_candidates<false>(p, lo, hi, h2_loose, plane_tol2_, c, b, e);
  else scan_candidates<true>(p, lo, hi, h2_loose, plane_tol2_, c, b, e);
  // Compact the accepted candidates without a branch, then splat them: the accept test's
  // outcome is data-dependent and would mispredict about once per candidate.
  std::uint32_t* __restrict hit = c.accepted.data();
  std::size_t k = compact_accepted(out, e, hit, b);
  if (occlusion_eps_ > 0.0f && k > 0) k = drop_occluded(p, lo, hi, c, k);
  const dvec3 power(p.power);
  std::size_t accepted = 0;
  for (std::size_t i = 0; i < k; ++i) {
    const std::uint32_t j = hit[i];
    const double t2 = static_cast<double>(out[j]) * inv_h2;
    const double w = t2 < 1.0 ? norm * (1.0 - t2) * (1.0 - t2) : 0.0;
    cells_[c.voxel[j]].accum += power * w;
    accepted += t2 < 1.0;
  }
  return accepted;
}

// The photons listed under region r (cells at `level`, index (z * side + y) * side + x),
// group by group; only voxels inside the region are written. Returns the splats made.
std::size_t OctreeSplatStore::splat_region(const SplatPhoton* photons, const std::uint32_t* members, std::size_t count,
                                           std::size_t r, int level, int group, SplatCandidates& cand,
                                           std::uint8_t* reached) {
  const int rshift = octree_.depth() - level;
  const std::uint32_t rside = 1u << level;
  const std::uint32_t rx = static_cast<std::uint32_t>(r % rside), ry = static_cast<std::uint32_t>((r / rside) % rside),
                      rz = static_cast<std::uint32_t>(r / (static_cast<std::size_t>(rside) * rside));
  const std::uint32_t rlo[3] = {rx << rshift, ry << rshift, rz << rshift};
  const std::uint32_t rhi[3] = {rlo[0] + (1u << rshift) - 1, rlo[1] + (1u << rshift) - 1, rlo[2] + (1u << rshift) - 1};
  const vec3* normals = octree_.normals().data();
  const vec3* points = center_points_.empty() ? octree_.surface_points().data() : center_points_.data();
  std::size_t splats = 0;
  SplatKernel kernel(h_);
  const bool by_rows = (1u << rshift) <= RegionRows::kMaxSide;
  if (by_rows) cand.rows.build(octree_, points, rlo, 1u << rshift);
  for (std::size_t g = 0; g < count;) {
    // The group: members whose photon lies in the same group cell as the first one's.
    std::uint32_t gcell[3] = {0, 0, 0};
    octree_.cell_of(photons[members[g]].position, gcell);
    std::uint32_t ulo[3] = {~0u, ~0u, ~0u}, uhi[3] = {0, 0, 0};
    std::size_t ge = g;
    cand.ranges.clear();
    for (; ge < count; ++ge) {
      const SplatPhoton& p = photons[members[ge]];
      std::uint32_t c[3] = {0, 0, 0};
      octree_.cell_of(p.position, c);
      if (ge > g && ((c[0] ^ gcell[0]) | (c[1] ^ gcell[1]) | (c[2] ^ gcell[2])) >> group) break;
      // A member's filter box meets the cube (it was assigned a region), so range_of holds.
      std::array<std::uint32_t, 6>& lh = cand.ranges.emplace_back();
      octree_.range_of(p.position, p.h, lh.data(), lh.data() + 3);
      for (int a = 0; a < 3; ++a) ulo[a] = std::min(ulo[a], lh[a]), uhi[a] = std::max(uhi[a], lh[3 + a]);
    }
    // Only the region's voxels are splatted (listed first); with occlusion the voxels beyond it
    // follow, as blockers only (a wall on the region's border stops light from both sides).
    const std::uint32_t box_lo[3] = {ulo[0], ulo[1], ulo[2]}, box_hi[3] = {uhi[0], uhi[1], uhi[2]};
    for (int a = 0; a < 3; ++a) ulo[a] = std::max(ulo[a], rlo[a]), uhi[a] = std::min(uhi[a], rhi[a]);
    cand.clear();
    auto list = [&](const std::uint32_t* lo, const std::uint32_t* hi, bool beyond_only) {
      if (lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]) return;
      octree_.for_each_leaf_in_range(lo, hi, [&](std::uint32_t first, std::uint32_t nv, const std::uint32_t* c) {
        if (beyond_only && c[0] >= rlo[0] && c[0] <= rhi[0] && c[1] >= rlo[1] && c[1] <= rhi[1] && c[2] >= rlo[2] &&
            c[2] <= rhi[2])
          return;
        cand.reserve_more(nv);
        for (std::uint32_t v = first; v < first + nv; ++v) cand.push(normals[v], points[v], v, c);
      });
    };
    if (!by_rows) list(ulo, uhi, false);
    else if (ulo[0] <= uhi[0] && ulo[1] <= uhi[1] && ulo[2] <= uhi[2])
      cand.rows.for_each_slice(ulo, uhi, [&](std::uint32_t b, std::uint32_t e) { cand.append(cand.rows, b, e); });
    cand.targets = cand.size();
    if (by_rows && ulo[2] <= uhi[2]) cand.index_z(ulo[2], uhi[2]);
    else cand.z_start.clear();
    if (occlusion_eps_ > 0.0f) list(box_lo, box_hi, true);
    for (std::size_t i = 0; g < ge; ++g, ++i) {
      const std::uint32_t* lh = cand.ranges[i].data();
      const SplatPhoton& p = photons[members[g]];
      if (p.h != kernel.h) kernel = SplatKernel(p.h);  // Morton-sorted photons share their pilot cell's h
      const std::size_t accepted = splat_one(p, lh, lh + 3, kernel, cand);
      splats += accepted;
      if (accepted > 0) std::atomic_ref<std::uint8_t>(reached[members[g]]).store(1, std::memory_order_relaxed);
    }
  }
  return splats;
}

// The level of the splat's regions for a batch: finer regions balance the threads better, but
// list more photons twice (a photon's filter box w leaves wide crosses a border of regions S
// leaves wide with odds about w / S on each of a surface's two axes). The level minimizes the
// pass's time bound for P threads splatting regions of work W_r (total W, largest W_max) in
// any order: (W + duplicates) / P + (1 - 1/P) W_max, work counted as the batch's photons per
// region. The sums do not depend on the level (each voxel receives its photons in photon
// order), so the choice is one of speed alone. Figure 1's pass (2 threads, depth 8, 8 mm
// filter) chose level 2: 14% of its photons listed twice against level 3's 31%.
int OctreeSplatStore::region_level(const SplatPhoton* photons, std::size_t n) const {
  const int threads = std::max(1, threads_);
  const int depth = octree_.depth(), finest = std::min(depth, 5);
  // Regions at most RegionRows::kMaxSide leaves wide list their candidates by rows: at depth 9
  // or more the coarsest levels are left out (a 256-leaf region's border lists under 3% of its
  // photons twice).
  const int coarsest = std::clamp(depth - std::countr_zero(RegionRows::kMaxSide), 0, finest);
  if (threads == 1 || n == 0) return coarsest;  // one region (or as few as the rows allow)
  const std::size_t bins = std::size_t{1} << (3 * finest);
  // Photons per region at the finest level, counted per thread (integers: any thread count sums
  // the same counts), then merged.
  std::vector<std::vector<std::uint32_t>> count(static_cast<std::size_t>(threads));
  // By value, not references into this frame, where the calling thread runs worker 0 (why:
  // region_lists.h).
  parallel_for(n, threads, std::size_t{1} << 14, [&count, &octree = octree_, photons, bins, drop = 3 * (depth - finest)](
                                                     std::size_t b, std::size_t e, int t) {
    std::vector<std::uint32_t>& c = count[static_cast<std::size_t>(t)];
    if (c.empty()) c.assign(bins, 0);
    std::uint32_t* bin = c.data();
    for (std::size_t i = b; i < e; ++i) {
      std::uint32_t cell[3];
      if (octree.cell_of(photons[i].position, cell)) ++bin[VoxelOctree::morton(cell[0], cell[1], cell[2]) >> drop];
    }
  });
  std::vector<std::uint64_t> total(bins, 0);  // Morton order: a region at level L is a run of bins
  for (const auto& c : count)
    for (std::size_t b = 0; b < c.size(); ++b) total[b] += c[b];
  double all = 0;
  for (std::uint64_t t : total) all += static_cast<double>(t);
  if (all == 0) return coarsest;
  const double width = 2.0 * h_ / octree_.voxel_side(), p = threads;
  int best = coarsest;
  double best_cost = coarsest == 0 ? 1.0 : kInf;  // level 0: the whole batch on one thread
  for (int level = std::max(coarsest, 1); level <= finest; ++level) {
    const std::size_t run = std::size_t{1} << (3 * (finest - level));
    std::uint64_t largest = 0;
    for (std::size_t b = 0; b < bins; b += run) {
      std::uint64_t sum = 0;
      for (std::size_t k = b; k < b + run; ++k) sum += total[k];
      largest = std::max(largest, sum);
    }
    const double side = std::ldexp(1.0, depth - level), duplicates = std::min(1.0, 2.0 * width / side);
    const double cost = (1.0 + duplicates) / p + (1.0 - 1.0 / p) * static_cast<double>(largest) / all;
    if (cost < best_cost) best = level, best_cost = cost;
  }
  return best;
}

void OctreeSplatStore::splat_photons(const SplatPhoton* photons, std::size_t n) {
  // Regions: the cells at the batch's region level; a photon is listed under every region its
  // filter box touches, and each region writes only its own voxels.
  const int level = region_level(photons, n);
  const int rshift = octree_.depth() - level;
  const std::uint32_t rside = 1u << level;
  const std::size_t regions = static_cast<std::size_t>(rside) * rside * rside;
  // By value: list_by_region's workers then read these from their own frames.
  const RegionLists lists = list_by_region(n, regions, [photons, rshift, rside, &octree = octree_](std::size_t i, auto&& f) {
    std::uint32_t lo[3], hi[3];
    if (!octree.range_of(photons[i].position, photons[i].h, lo, hi)) return;
    for (std::uint32_t z = lo[2] >> rshift; z <= hi[2] >> rshift; ++z)
      for (std::uint32_t y = lo[1] >> rshift; y <= hi[1] >> rshift; ++y)
        for (std::uint32_t x = lo[0] >> rshift; x <= hi[0] >> rshift; ++x) f((z * rside + y) * rside + x);
  }, threads_);
  const int group = group_shift(n);
  // The largest regions first (then by index): the last regions to finish are small ones, so
  // the threads end together (Graham's LPT order). Any order gives the same sums.
  std::vector<std::uint32_t> order;
  for (std::size_t r = 0; r < regions; ++r)
    if (!lists.empty(r)) order.push_back(static_cast<std::uint32_t>(r));
  auto size_of = [&](std::uint32_t r) { return lists.start[r + 1] - lists.start[r]; };
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return size_of(a) > size_of(b); });
  std::vector<std::size_t> splat_count(regions, 0);
  big_vector<std::uint8_t> reached(n, 0);  // written only as 0 -> 1
  std::vector<SplatCandidates> cand(static_cast<std::size_t>(std::max(1, threads_)));  // per thread, grown once
  parallel_for(order.size(), threads_, 1, [&](std::size_t ob, std::size_t oe, int t) {
    for (std::size_t o = ob; o < oe; ++o) {
      const std::uint32_t r = order[o];
      splat_count[r] = splat_region(photons, lists.members.data() + lists.start[r], size_of(r), r, level, group,
                                    cand[static_cast<std::size_t>(t)], reached.data());
    }
  });
  for (std::size_t r = 0; r < regions; ++r) splats_ += splat_count[r];
  for (std::uint8_t r : reached) lost_ += r == 0;
  photons_ += n;
  ++passes_;
}

}  // namespace octgi
