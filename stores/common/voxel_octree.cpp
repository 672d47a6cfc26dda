// Voxelization and the octree's depth-first block layout; see voxel_octree.h.
#include "stores/common/voxel_octree.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <unistd.h>

#include "stores/common/radix_sort.h"
#include "stores/common/region_lists.h"
#include "stores/common/tri_box.h"
#include "tracer/core/parallel.h"

namespace octgi {
namespace {

std::uint32_t compact_bits(std::uint64_t x) {  // every third bit -> 21 bits (inverse of spread_bits)
  x &= 0x1249249249249249ull;
  x = (x | x >> 2) & 0x10c30c30c30c30c3ull;
  x = (x | x >> 4) & 0x100f00f00f00f00full;
  x = (x | x >> 8) & 0x1f0000ff0000ffull;
  x = (x | x >> 16) & 0x1f00000000ffffull;
  x = (x | x >> 32) & 0x1fffff;
  return static_cast<std::uint32_t>(x);
}

struct Pair {
  std::uint64_t cell;
  std::uint32_t tri;
  bool operator<(const Pair& o) const { return cell < o.cell || (cell == o.cell && tri < o.tri); }
};

struct Geometry {
  vec3 origin;
  float side;  // cube side
  int depth;
  float voxel_side;  // side / 2^depth
  float cos45;       // the 45-degree clustering threshold
};

// The children of cell (x, y, z) at `level` that triangle t overlaps, tested 8 at once
// (triangle_boxes_overlap: each child's answer is triangle_box_overlap's), then descended in
// octant order: the pairs come out as a child-by-child recursion gives them.
void voxelize_children(const Geometry& g, const Triangle& t, std::uint32_t tri, const std::uint32_t lo[3],
                       const std::uint32_t hi[3], std::uint32_t x, std::uint32_t y, std::uint32_t z, int level,
                       big_vector<Pair>& out) {
  const int child_level = level + 1, s = g.depth - child_level;
  unsigned in_range = 0;
  alignas(32) float fx[8], fy[8], fz[8];
  for (std::uint32_t o = 0; o < 8; ++o) {
    const std::uint32_t cx = 2 * x + (o & 1u), cy = 2 * y + ((o >> 1) & 1u), cz = 2 * z + (o >> 2);
    const bool inside = !(cx < lo[0] >> s || cx > hi[0] >> s || cy < lo[1] >> s || cy > hi[1] >> s ||
                          cz < lo[2] >> s || cz > hi[2] >> s);
    in_range |= static_cast<unsigned>(inside) << o;
    fx[o] = static_cast<float>(cx), fy[o] = static_cast<float>(cy), fz[o] = static_cast<float>(cz);
  }
  if (in_range == 0) return;
  unsigned overlap = in_range;
  // A leaf that is the whole range holds the triangle without a test.
  const bool whole = s == 0 && lo[0] == hi[0] && lo[1] == hi[1] && lo[2] == hi[2];
  if (!whole) {
    const float cell = g.side / static_cast<float>(1u << child_level);
    tribox::f8 cx, cy, cz;
    std::memcpy(&cx, fx, sizeof cx), std::memcpy(&cy, fy, sizeof cy), std::memcpy(&cz, fz, sizeof cz);
    // The scalar test's centre, g.origin + (cell coordinates + 0.5) * cell, lane by lane.
    cx = g.origin.x + (cx + 0.5f) * cell, cy = g.origin.y + (cy + 0.5f) * cell, cz = g.origin.z + (cz + 0.5f) * cell;
    // A hair larger than the cell, so geometry exactly on a cell face is in both neighbours.
    const vec3 half(cell * (0.5f + 1e-5f));
    overlap &= triangle_boxes_overlap(cx, cy, cz, half, t.v0, t.v1, t.v2);
  }
  for (; overlap != 0; overlap &= overlap - 1) {
    const std::uint32_t o = static_cast<std::uint32_t>(__builtin_ctz(overlap));
    const std::uint32_t cx = 2 * x + (o & 1u), cy = 2 * y + ((o >> 1) & 1u), cz = 2 * z + (o >> 2);
    if (child_level == g.depth) out.push_back({VoxelOctree::morton(cx, cy, cz), tri});
    else voxelize_children(g, t, tri, lo, hi, cx, cy, cz, child_level, out);
  }
}

// SAT descent of one triangle from cell (x, y, z) at `level`, the deepest cell holding lo..hi,
// the leaf range of the triangle's padded bounds (so the cell is in range by construction).
// When that cell is a leaf, the range is that one leaf and holds the triangle without a test.
void voxelize_triangle(const Geometry& g, const Triangle& t, std::uint32_t tri, const std::uint32_t lo[3],
                       const std::uint32_t hi[3], std::uint32_t x, std::uint32_t y, std::uint32_t z, int level,
                       big_vector<Pair>& out) {
  if (level == g.depth) {
    out.push_back({VoxelOctree::morton(x, y, z), tri});
    return;
  }
  const float cell = g.side / static_cast<float>(1u << level);
  const vec3 center = g.origin + (vec3(x, y, z) + 0.5f) * cell;
  const vec3 half(cell * (0.5f + 1e-5f));
  if (triangle_box_overlap(center, half, t.v0, t.v1, t.v2)) voxelize_children(g, t, tri, lo, hi, x, y, z, level, out);
}

struct CellVoxels {
  std::uint64_t cell;
  std::uint32_t count;
  vec3 normal_sum[VoxelOctree::kMaxVoxelsPerCell];
  vec3 point_sum[VoxelOctree::kMaxVoxelsPerCell];
  std::uint32_t members[VoxelOctree::kMaxVoxelsPerCell];
};

// The voxelization's output for a run of regions, in region order. Own cache lines: the
// threads push_back to theirs constantly.
struct alignas(64) ChunkOut {
  big_vector<std::uint64_t> cells;
  big_vector<std::uint8_t> counts;
  big_vector<vec3> normals, points;
  std::size_t pairs = 0;
};

// Leaf cells a triangle of area A and perimeter L covers at voxel side s: about
// 2A/s^2 + 2L/s + 1 (the 2 covers tilted planes). Per triangle, into cells (on all threads);
// returns the sum, taken in triangle order (the same for any thread count).
double estimate_cells(const Scene& scene, double s, std::vector<float>& cells, int threads) {
  cells.resize(scene.triangles.size());
  parallel_for(cells.size(), threads, std::size_t{1} << 14, [tris = scene.triangles.data(), out = cells.data(), s](std::size_t b, std::size_t e, int) {
    for (std::size_t i = b; i < e; ++i) {
      const Triangle& t = tris[i];
      const double area = 0.5 * glm::length(glm::cross(dvec3(t.v1 - t.v0), dvec3(t.v2 - t.v0)));
      const double perim = glm::length(dvec3(t.v1 - t.v0)) + glm::length(dvec3(t.v2 - t.v1)) + glm::length(dvec3(t.v0 - t.v2));
      out[i] = static_cast<float>(2.0 * area / (s * s) + 2.0 * perim / s + 1.0);
    }
  });
  double estimate = 0;
  for (const float c : cells) estimate += c;
  return estimate;
}

// Refuses a depth whose voxels cannot fit, before allocating: each cell costs about 160 bytes
// across build and store.
void check_memory_budget(double estimated_cells, int depth) {
  const double budget = 0.6 * static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
  if (estimated_cells * 160.0 > budget)
    throw std::length_error("octree depth " + std::to_string(depth) + " needs about " +
                            std::to_string(static_cast<long long>(estimated_cells * 160.0 / (1 << 30))) + " GiB for ~" +
                            std::to_string(static_cast<long long>(estimated_cells)) + " voxels (budget " +
                            std::to_string(static_cast<long long>(budget / (1 << 30))) + " GiB); lower the depth");
}

// Chunk c takes regions [split[c], split[c + 1]): contiguous runs balanced by expected cells.
std::vector<std::size_t> balance_chunks(const std::vector<double>& region_work, double total, std::size_t chunks) {
  const std::size_t regions = region_work.size();
  std::vector<std::size_t> split(chunks + 1, regions);
  split[0] = 0;
  double work = 0;
  for (std::size_t r = 0, c = 1; r < regions && c < chunks; ++r) {
    work += region_work[r];
    while (c < chunks && work >= total * static_cast<double>(c) / static_cast<double>(chunks)) split[c++] = r + 1;
  }
  return split;
}

// The voxels of one leaf cell from its (cell, triangle) pairs [i, end): normals clustered in
// triangle order, a new voxel when a normal is more than 45 degrees from every voxel so far.
void cluster_cell(const Scene& scene, const Geometry& g, bool two_sided, const big_vector<Pair>& pairs, std::size_t i,
                  std::size_t end, ChunkOut& o) {
  const float cos45 = g.cos45, voxel_side = g.voxel_side;
  CellVoxels cv;
  vec3 unit[VoxelOctree::kMaxVoxelsPerCell];
  cv.cell = pairs[i].cell;
  cv.count = 0;
  const std::uint32_t xyz[3] = {compact_bits(cv.cell), compact_bits(cv.cell >> 1), compact_bits(cv.cell >> 2)};
  const vec3 centre = g.origin + (vec3(xyz[0], xyz[1], xyz[2]) + 0.5f) * voxel_side;
  for (; i < end; ++i) {
    const std::uint32_t tri = pairs[i].tri;
    for (int side = 0; side < (two_sided ? 2 : 1); ++side) {
      const vec3 n = side == 0 ? scene.normals[tri] : -scene.normals[tri];
      int best = -1;
      float best_dot = -2.0f;
      for (std::uint32_t v = 0; v < cv.count; ++v) {
        const float d = glm::dot(unit[v], n);
        if (d > best_dot) best_dot = d, best = static_cast<int>(v);
      }
      if (best < 0 || (best_dot <= cos45 && cv.count < VoxelOctree::kMaxVoxelsPerCell)) {
        best = static_cast<int>(cv.count++);
        cv.normal_sum[best] = vec3(0.0f);
        cv.point_sum[best] = vec3(0.0f);
        cv.members[best] = 0;
      }
      cv.normal_sum[best] += n;
      cv.point_sum[best] += centre - glm::dot(centre - scene.triangles[tri].v0, n) * n;
      ++cv.members[best];
      const float len = glm::length(cv.normal_sum[best]);
      unit[best] = len > 1e-6f ? cv.normal_sum[best] / len : n;
    }
  }
  o.cells.push_back(cv.cell);
  o.counts.push_back(static_cast<std::uint8_t>(cv.count));
  for (std::uint32_t v = 0; v < cv.count; ++v) {
    const float len = glm::length(cv.normal_sum[v]);
    // A sum that cancelled (opposite faces merged by the per-cell cap) points along +z.
    o.normals.push_back(len > 1e-6f ? cv.normal_sum[v] / len : vec3(0, 0, 1));
    o.points.push_back(cv.point_sum[v] / static_cast<float>(cv.members[v]));
  }
}

// One region r (a cell at region_level, Morton index r): its triangles' (cell, triangle) pairs
// by SAT descent, sorted, then clustered cell by cell into o.
void voxelize_region(const Scene& scene, const Geometry& g, bool two_sided, int region_level, std::size_t r,
                     const std::uint32_t* tris, std::size_t count, const std::vector<std::array<std::uint32_t, 6>>& tri_range,
                     big_vector<Pair>& pairs, big_vector<std::uint64_t>& keys, ChunkOut& o) {
  const int depth = g.depth, rshift = depth - region_level;
  const std::uint32_t rc[3] = {compact_bits(r), compact_bits(r >> 1), compact_bits(r >> 2)};  // r is a Morton index
  pairs.clear();
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint32_t tri = tris[k];
    std::uint32_t lo[3] = {tri_range[tri][0], tri_range[tri][1], tri_range[tri][2]};
    std::uint32_t hi[3] = {tri_range[tri][3], tri_range[tri][4], tri_range[tri][5]};
    for (int a = 0; a < 3; ++a) {  // clip to the region
      lo[a] = std::max(lo[a], rc[a] << rshift);
      hi[a] = std::min(hi[a], ((rc[a] + 1) << rshift) - 1);
    }
    int level = depth;  // deepest cell (inside the region) holding the clipped range
    while (level > region_level && ((lo[0] >> (depth - level)) != (hi[0] >> (depth - level)) ||
                                    (lo[1] >> (depth - level)) != (hi[1] >> (depth - level)) ||
                                    (lo[2] >> (depth - level)) != (hi[2] >> (depth - level))))
      --level;
    const int s = depth - level;
    voxelize_triangle(g, scene.triangles[tri], tri, lo, hi, lo[0] >> s, lo[1] >> s, lo[2] >> s, level, pairs);
  }
  if (3 * depth <= 32) {
    // Pairs arrive in triangle order; a stable radix sort on the cell code alone gives the
    // comparison sort's (cell, triangle) order in three linear passes.
    keys.resize(pairs.size());
    for (std::size_t i = 0; i < pairs.size(); ++i) keys[i] = pairs[i].cell << 32 | pairs[i].tri;
    radix_sort_bits(keys, 32, 32 + 3 * depth);
    for (std::size_t i = 0; i < pairs.size(); ++i) pairs[i] = Pair{keys[i] >> 32, static_cast<std::uint32_t>(keys[i])};
  } else {
    std::sort(pairs.begin(), pairs.end());
  }
  o.pairs += pairs.size();
  for (std::size_t i = 0; i < pairs.size();) {
    std::size_t end = i;
    while (end < pairs.size() && pairs[end].cell == pairs[i].cell) ++end;
    cluster_cell(scene, g, two_sided, pairs, i, end, o);
    i = end;
  }
}

}  // namespace

VoxelizeStats VoxelOctree::build(const Scene& scene, const VoxelizeParams& params) {
  if (params.depth < 1 || params.depth > kMaxDepth)
    throw std::invalid_argument("depth must lie in [1, " + std::to_string(kMaxDepth) + "]");
  auto t0 = std::chrono::steady_clock::now();
  const int threads = params.threads > 0 ? params.threads : default_threads();
  fit_cube(scene, params.depth);
  const Geometry g{origin_, cube_side_, depth_, voxel_side_, std::cos(glm::radians(45.0f))};
  std::vector<float> tri_cells;  // per triangle, to balance the threads
  const double estimate = estimate_cells(scene, voxel_side_, tri_cells, threads);
  check_memory_budget(estimate, depth_);

  // 1. Regions: the cells at level R, numbered in Morton order (so concatenating them keeps the
  // cells sorted); every triangle is listed in each region its (slightly padded) bounds touch.
  const int region_level = std::min(depth_, 3);
  const int rshift = depth_ - region_level;
  const std::size_t regions = std::size_t{1} << (3 * region_level);
  const std::vector<std::array<std::uint32_t, 6>> tri_range = triangle_leaf_ranges(scene, threads);
  // By value: list_by_region's workers then read these from their own frames (region_lists.h).
  auto for_each_region_of = [ranges = tri_range.data(), rshift](std::size_t i, auto&& f) {
    const std::array<std::uint32_t, 6>& lh = ranges[i];
    for (std::uint32_t z = lh[2] >> rshift; z <= lh[5] >> rshift; ++z)
      for (std::uint32_t y = lh[1] >> rshift; y <= lh[4] >> rshift; ++y)
        for (std::uint32_t x = lh[0] >> rshift; x <= lh[3] >> rshift; ++x) f(static_cast<std::size_t>(morton(x, y, z)));
  };
  const RegionLists region_tris = list_by_region(scene.triangles.size(), regions, for_each_region_of, threads);
  // Expected work per region: each triangle's cell estimate shared evenly among its regions
  // (the work is cells, not triangles: a wall of two triangles outweighs a bunny), summed per
  // region over its list, in triangle order.
  std::vector<double> region_work(regions, 0.0);
  parallel_for(regions, threads, 8, [&region_tris, work = region_work.data(), ranges = tri_range.data(), cells = tri_cells.data(), rshift](std::size_t b, std::size_t e, int) {
    for (std::size_t r = b; r < e; ++r) {
      double sum = 0;
      for (std::uint32_t k = region_tris.start[r]; k < region_tris.start[r + 1]; ++k) {
        const std::uint32_t i = region_tris.members[k];
        double touched = 1.0;
        for (int a = 0; a < 3; ++a) touched *= static_cast<double>((ranges[i][3 + a] >> rshift) - (ranges[i][a] >> rshift) + 1);
        sum += cells[i] / touched;
      }
      work[r] = sum;
    }
  });

  // 2. Per region, voxels into one growing buffer per chunk of regions (huge pages: per-region
  // vectors would fault in 4 KiB pages, which costs more than the voxelization on this kind of
  // VM). A chunk is a contiguous run of regions balanced by expected cells, four per thread,
  // handed out as threads come free: one chunk per thread left the threads 5-35 ms apart on
  // Figure 1's 100 ms. The chunk buffers then concatenate in region order by appending to the
  // first.
  const std::size_t chunks = threads > 1 ? 4 * static_cast<std::size_t>(threads) : 1;
  std::vector<ChunkOut> chunk_out(chunks);
  const std::vector<std::size_t> split = balance_chunks(region_work, estimate, chunks);
  {  // sized from the estimate, so the buffers rarely regrow (each regrowth is fresh memory);
     // the first takes everything in the end (reserved, untouched pages cost nothing)
    const std::size_t sides = params.two_sided ? 2 : 1;
    for (std::size_t c = 0; c < chunks; ++c) {
      double work = 0;
      for (std::size_t r = split[c]; r < split[c + 1]; ++r) work += region_work[r];
      const std::size_t n = static_cast<std::size_t>(1.25 * (c == 0 ? estimate : work)) + 1024;
      chunk_out[c].cells.reserve(n);
      chunk_out[c].counts.reserve(n);
      chunk_out[c].normals.reserve(n * sides);
      chunk_out[c].points.reserve(n * sides);
    }
  }
  // Per thread, on its own cache lines: the pair and key buffers are reused chunk to chunk.
  struct alignas(64) Scratch {
    big_vector<Pair> pairs;
    big_vector<std::uint64_t> keys;
  };
  std::vector<Scratch> scratch(static_cast<std::size_t>(threads));
  parallel_for(chunks, threads, 1, [&](std::size_t cb, std::size_t ce, int t) {
    Scratch& own = scratch[static_cast<std::size_t>(t)];
    for (std::size_t chunk = cb; chunk < ce; ++chunk)
      for (std::size_t r = split[chunk]; r < split[chunk + 1]; ++r)
        if (!region_tris.empty(r))
          voxelize_region(scene, g, params.two_sided, region_level, r, region_tris.members.data() + region_tris.start[r],
                          region_tris.start[r + 1] - region_tris.start[r], tri_range, own.pairs, own.keys, chunk_out[chunk]);
  });
  scratch.clear();

  // 3. Concatenate in region order, which is Morton order.
  ChunkOut& all = chunk_out[0];
  for (std::size_t c = 1; c < chunks; ++c) {
    ChunkOut& o = chunk_out[c];
    all.cells.insert(all.cells.end(), o.cells.begin(), o.cells.end());
    all.counts.insert(all.counts.end(), o.counts.begin(), o.counts.end());
    all.normals.insert(all.normals.end(), o.normals.begin(), o.normals.end());
    all.points.insert(all.points.end(), o.points.begin(), o.points.end());
    all.pairs += o.pairs;
    o = ChunkOut{};
  }
  const std::size_t cells = all.cells.size(), voxels = all.normals.size(), total = all.pairs;
  if (voxels >= (1u << 29) - 1) throw std::length_error("octree: too many voxels for 29-bit indices; lower the depth");
  big_vector<std::uint64_t> cell_code = std::move(all.cells);
  big_vector<std::uint8_t> counts = std::move(all.counts);
  normals_ = std::move(all.normals);
  surface_points_ = std::move(all.points);
  chunk_out.clear();

  // 4. The node blocks, then 5. the dense top table.
  build_blocks(cell_code, counts);
  build_top_table();

  VoxelizeStats s;
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.triangles = scene.triangles.size();
  s.pairs = total;
  s.leaves = cells;
  s.voxels = voxels;
  s.nodes = nodes_.size();
  return s;
}

// The cube: the scene's bounds made cubic, a hair larger so geometry on the box faces lies
// strictly inside, cut into 2^depth leaves per side.
void VoxelOctree::fit_cube(const Scene& scene, int depth) {
  depth_ = depth;
  Aabb box;
  for (const Triangle& t : scene.triangles) box.extend(t.v0), box.extend(t.v1), box.extend(t.v2);
  if (box.empty()) box = Aabb{vec3(0.0f), vec3(1.0f)};
  const vec3 center = 0.5f * (box.lo + box.hi);
  cube_side_ = std::max(max_component(box.extent()), 1e-6f * std::max(1.0f, max_component(glm::abs(center))));
  cube_side_ *= 1.0f + 1e-3f;
  origin_ = center - vec3(0.5f * cube_side_);
  voxel_side_ = cube_side_ / static_cast<float>(1u << depth_);
  inv_voxel_side_ = 1.0f / voxel_side_;
}

// Each triangle's leaf range (lo xyz, hi xyz) of its bounds padded by 1e-5 voxel, computed once:
// the region passes and the SAT descent share it.
std::vector<std::array<std::uint32_t, 6>> VoxelOctree::triangle_leaf_ranges(const Scene& scene, int threads) const {
  std::vector<std::array<std::uint32_t, 6>> range(scene.triangles.size());
  parallel_for(range.size(), threads, std::size_t{1} << 14, [tris = scene.triangles.data(), out = range.data(), pad = 1e-5f * voxel_side_,
                                                            lim = static_cast<float>((1u << depth_) - 1), o = origin_, inv = inv_voxel_side_](std::size_t b, std::size_t e, int) {
    for (std::size_t i = b; i < e; ++i) {
      const Triangle& t = tris[i];
      Aabb tb;
      tb.extend(t.v0), tb.extend(t.v1), tb.extend(t.v2);
      for (int a = 0; a < 3; ++a) {
        out[i][a] = static_cast<std::uint32_t>(std::clamp(std::floor((tb.lo[a] - pad - o[a]) * inv), 0.0f, lim));
        out[i][3 + a] = static_cast<std::uint32_t>(std::clamp(std::floor((tb.hi[a] + pad - o[a]) * inv), 0.0f, lim));
      }
    }
  });
  return range;
}

// Blocks of 8 siblings in depth-first pre-order, in one pass over the sorted cells: a cell
// opens new nodes from the first level where its Morton code differs from the previous cell's.
// The root's children are block 0.
void VoxelOctree::build_blocks(const big_vector<std::uint64_t>& cell_code, const big_vector<std::uint8_t>& counts) {
  const std::size_t cells = cell_code.size();
  auto first_new_level = [&](std::size_t c) {
    if (c == 0) return 1;
    const std::uint64_t diff = cell_code[c] ^ cell_code[c - 1];
    const int bit = 63 - __builtin_clzll(diff);
    return depth_ - bit / 3;
  };
  std::size_t blocks = 1;
  for (std::size_t c = 0; c < cells; ++c) blocks += static_cast<std::size_t>(depth_ - first_new_level(c));
  nodes_.clear();
  nodes_.reserve(8 * blocks);
  nodes_.assign(8, 0);
  std::uint32_t path_block[kMaxDepth + 2] = {0, 0};
  auto octant = [&](std::uint64_t code, int level) { return static_cast<std::uint32_t>((code >> (3 * (depth_ - level))) & 7u); };
  std::uint32_t first = 0;  // the cell's first voxel: the prefix sum of counts
  for (std::size_t c = 0; c < cells; first += counts[c], ++c) {
    const std::uint64_t code = cell_code[c];
    for (int level = first_new_level(c); level < depth_; ++level) {
      const std::uint32_t block = static_cast<std::uint32_t>(nodes_.size());
      nodes_[path_block[level] + octant(code, level)] = block;
      nodes_.resize(nodes_.size() + 8, 0);
      path_block[level + 1] = block;
    }
    nodes_[path_block[depth_] + octant(code, depth_)] = ((first + 1) << 3) | (counts[c] - 1u);
  }
}

// The entries at level T for direct indexing. Three levels below it stay sparse; small trees
// are all table (T = D up to 5); the table is capped at 8 MiB (T = 7).
void VoxelOctree::build_top_table() {
  top_level_ = std::clamp(depth_ - 3, std::min(depth_, 5), 7);
  const std::uint32_t top_side = 1u << top_level_;
  top_.assign(std::size_t{top_side} * top_side * top_side, 0);
  for (std::uint32_t z = 0; z < top_side; ++z)
    for (std::uint32_t y = 0; y < top_side; ++y)
      for (std::uint32_t x = 0; x < top_side; ++x) {
        const std::uint32_t c[3] = {x, y, z};
        std::uint32_t v = 0;  // block 0 holds the root's children
        for (int shift = top_level_ - 1; shift >= 0; --shift)
          if ((v = nodes_[v + octant_of(c, shift)]) == 0) break;
        top_[(std::size_t{z} * top_side + y) * top_side + x] = v;
      }
}

}  // namespace octgi
