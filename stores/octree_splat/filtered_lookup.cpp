// octree_splat's lookup = "filtered" (not the paper's): the brick map's trilinear lookup
// (Christensen & Batali 2004, section 4.3) restricted to one surface. The query x sits among 8
// voxel centres (the cells whose centres bound it); each cell offers its first voxel of x's
// surface: normal within query_cos of n (the paper's test) and its plane within one voxel side
// of x, so a parallel surface one cell away, or the far side of a thin wall, never mixes in.
// Weights are the trilinear ones of x against the centres, renormalized over the cells that
// offered a voxel: irradiance is continuous across voxel boundaries wherever the surface's
// voxels continue. Where none of the 8 offers one (x in an empty cell at a triangle's edge, or
// a cell whose voxel normals all disagree with n), the nearest voxel of x's surface among the
// 27 cells around x's own answers instead of black; failing that, the nearest facing x's side
// (normal cosine > 0) within the same reach. Cost: 8 leaf descents sharing their upper
// levels (27 in the fallback), no allocation.
#include "stores/octree_splat/octree_splat_store.h"

#include <cmath>

namespace octgi {

Rgb OctreeSplatStore::filtered_lookup(const vec3& x, const vec3& n) const {
  if (!finished_) return Rgb(0.0f);
  const float side = octree_.voxel_side();
  std::uint32_t own[3];  // x's own cell
  if (!octree_.cell_of(x, own)) return Rgb(0.0f);
  const vec3 f = (x - octree_.origin()) / side;  // leaf coordinates; centres at integer + 0.5
  const big_vector<vec3>& plane_points = octree_.surface_points();
  const std::int64_t top = static_cast<std::int64_t>(1u << octree_.depth()) - 1;
  // The first voxel of cell c on x's surface (normal cosine above min_cos), or -1.
  auto surface_voxel = [&](std::int64_t cx, std::int64_t cy, std::int64_t cz, float min_cos) -> std::int64_t {
    if (cx < 0 || cy < 0 || cz < 0 || cx > top || cy > top || cz > top) return -1;
    const std::uint32_t c[3] = {static_cast<std::uint32_t>(cx), static_cast<std::uint32_t>(cy), static_cast<std::uint32_t>(cz)};
    const std::uint32_t entry = octree_.leaf_entry_at(c);  // check(): lookup = filtered needs index = octree
    if (entry == 0) return -1;
    const std::uint32_t first = VoxelOctree::first_voxel(entry);
    for (std::uint32_t i = first, e = first + VoxelOctree::voxel_run(entry); i < e; ++i) {
      const vec3& vn = cells_[i].voxel.normal;
      if (glm::dot(vn, n) > min_cos && std::abs(glm::dot(vn, x - plane_points[i])) <= side) return i;
    }
    return -1;
  };
  const vec3 g = f - 0.5f;  // in centre coordinates: cell k's centre at k
  const vec3 base = glm::floor(g), t = g - base;
  const std::int64_t bx = static_cast<std::int64_t>(base.x), by = static_cast<std::int64_t>(base.y),
                     bz = static_cast<std::int64_t>(base.z);
  dvec3 sum(0.0);
  double weights = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    const int ox = corner & 1, oy = (corner >> 1) & 1, oz = corner >> 2;
    const std::int64_t v = surface_voxel(bx + ox, by + oy, bz + oz, query_cos_);
    if (v < 0) continue;
    const double w = static_cast<double>(ox ? t.x : 1.0f - t.x) * (oy ? t.y : 1.0f - t.y) * (oz ? t.z : 1.0f - t.z);
    sum += w * dvec3(cells_[v].voxel.irradiance);
    weights += w;
  }
  if (weights > 0.0) return Rgb(sum / weights);
  // Fallback: the nearest voxel of x's surface (by its plane point) in the 27 cells around x's.
  const std::int64_t cx = own[0], cy = own[1], cz = own[2];
  // A voxel whose average normal is more than acos(query_cos) from every triangle normal in it
  // (a cell where several orientations average out, on curved or creased meshes) fails the
  // normal test for every query there; the second pass takes any voxel facing x's side.
  for (const float min_cos : {query_cos_, 0.0f}) {
    float best = kInf;
    std::int64_t nearest = -1;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::int64_t v = surface_voxel(cx + dx, cy + dy, cz + dz, min_cos);
          if (v < 0) continue;
          const vec3 d = plane_points[v] - x;
          const float d2 = glm::dot(d, d);
          if (d2 < best) best = d2, nearest = v;
        }
    if (nearest >= 0) return cells_[nearest].voxel.irradiance;
    if (query_cos_ <= 0.0f) break;
  }
  return Rgb(0.0f);
}

}  // namespace octgi
