// crease = "plane": the kernel mass each voxel's plane test leaves it (not the paper's).
// With the plane test a voxel near an edge receives photons only from its own plane, so its
// kernel disk is cut at the edge and the sum reads low by the share of the disk that lies off
// the surface (octree_variants_error, cornell_bunnies: -15.8% +- 2.7% within one kernel radius
// of edges). Dividing by that share removes the bias. The share is a ratio of two quadratures of
// the kernel over the same nodes: the columns of cells along the voxel's dominant normal axis
// within the kernel, each node the voxel's plane above the column's centre:
//   own  = the nodes whose column holds, where the plane crosses it, a voxel that passes the
//          splat's tests as a photon on it would (facing: dot(n, n') > 0; within half a voxel of
//          this voxel's plane);
//   full = all nodes (an infinite plane through this voxel; not clamped to the octree's cube).
// On a plane's interior every node is reached and the ratio is exactly 1, whatever the
// quadrature's error (the voxel stays bit-identical); at an edge, or where a curved surface
// leaves the plane test, it is the share of kernel mass the photons can reach. The boost is
// capped at 8 (the ratio floored at 1/8; a cube corner's is 1/4), so an isolated voxel cannot
// amplify its few photons without bound.
// Measured (octree_variants_error, cornell_bunnies, depth 9, adaptive filter, filtered lookup, 8
// seeds, 2048 gather hits): within one kernel radius of edges bias -15.8% +- 2.6% -> -1.0% +- 2.1%,
// relMSE 0.0996 +- 0.0119 -> 0.0583 +- 0.0058 (kd_knn k = 50: 0.0807 +- 0.0086); overall 0.0456 ->
// 0.0400 +- 0.0011 (kd_knn 0.0459 +- 0.0015).
// Cost: per voxel (2h/s + 1)^2 columns, each 1-3 leaf lookups; parallel over voxels,
// deterministic. With adaptive widths (up to 32 voxel sides in dark regions) it dominates the
// build there: 7.7 s against 1.1 s without it (2 threads).
#include <algorithm>
#include <cmath>

#include "stores/octree_splat/octree_splat_store.h"
#include "tracer/core/parallel.h"

namespace octgi {

namespace {
constexpr double kMinCoverage = 1.0 / 8.0;
}

void OctreeSplatStore::renormalize_crease_coverage() {
  const std::size_t n = cells_.size();
  const vec3* normals = octree_.normals().data();
  const vec3* points = octree_.surface_points().data();
  const float s = octree_.voxel_side();
  const vec3 origin = octree_.origin();
  parallel_for(n, threads_, 2048, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t v = b; v < e; ++v) {
      const vec3 nv = normals[v], pv = points[v];
      const float h = kernel_radius_at(pv);
      const double inv_h2 = 1.0 / (static_cast<double>(h) * h);
      auto kernel = [&](double d2) {
        const double t = 1.0 - d2 * inv_h2;
        return t > 0.0 ? t * t : 0.0;  // the biweight's shape; its norm cancels in the ratio
      };
      // Columns of cells along nv's dominant axis k. The plane crosses each column once, over at
      // most l1 / |nv_k| + 1 cells found from the plane equation; each column is one quadrature
      // node (the plane's point above the column's centre, the plane's area s^2 / |nv_k| in it,
      // the same for every column, so it cancels). The column counts as reached when one of its
      // voxels there passes the splat's tests for a photon on it. One node per column, not per
      // voxel: a plane on cell faces has voxels in two layers of cells. Not clamped to the cube:
      // a surface on the cube's face (a box's walls) has its edges there.
      int k = 0;
      for (int a = 1; a < 3; ++a)
        if (std::fabs(nv[a]) > std::fabs(nv[k])) k = a;
      const int i = (k + 1) % 3, j = (k + 2) % 3;
      const float l1 = std::fabs(nv.x) + std::fabs(nv.y) + std::fabs(nv.z);
      const float spread = (0.5f * s * l1 + 1e-4f * s) / std::fabs(nv[k]);  // the plane's k-extent per column
      const int cells = 1 << octree_.depth();
      int flo[3], fhi[3];
      for (int a = 0; a < 3; ++a) {
        flo[a] = static_cast<int>(std::floor((pv[a] - h - origin[a]) / s));
        fhi[a] = static_cast<int>(std::floor((pv[a] + h - origin[a]) / s));
      }
      // A photon on one of cell c's voxels would reach voxel v: facing v's side, on v's plane.
      auto cell_reached = [&](const std::uint32_t c[3]) {
        const std::uint32_t entry = octree_.leaf_entry_at(c);
        if (entry == 0) return false;
        for (std::uint32_t u = VoxelOctree::first_voxel(entry), end = u + VoxelOctree::voxel_run(entry); u < end; ++u) {
          const float plane = glm::dot(nv, points[u] - pv);
          if (glm::dot(nv, normals[u]) > 0.0f && plane * plane < plane_tol2_) return true;
        }
        return false;
      };
      double own = 0.0, full = 0.0;
      for (int ci = flo[i]; ci <= fhi[i]; ++ci)
        for (int cj = flo[j]; cj <= fhi[j]; ++cj) {
          vec3 node;
          node[i] = origin[i] + (static_cast<float>(ci) + 0.5f) * s;
          node[j] = origin[j] + (static_cast<float>(cj) + 0.5f) * s;
          node[k] = pv[k] - (nv[i] * (node[i] - pv[i]) + nv[j] * (node[j] - pv[j])) / nv[k];
          const vec3 d = node - pv;
          const double w = kernel(glm::dot(d, d));
          if (w <= 0.0) continue;
          full += w;
          if (ci < 0 || cj < 0 || ci >= cells || cj >= cells) continue;
          const int klo = std::max(0, static_cast<int>(std::floor((node[k] - spread - origin[k]) / s))),
                    khi = std::min(cells - 1, static_cast<int>(std::floor((node[k] + spread - origin[k]) / s)));
          for (int ck = klo; ck <= khi; ++ck) {
            std::uint32_t c[3];
            c[i] = static_cast<std::uint32_t>(ci), c[j] = static_cast<std::uint32_t>(cj), c[k] = static_cast<std::uint32_t>(ck);
            if (cell_reached(c)) {
              own += w;
              break;
            }
          }
        }
      // A plane's interior: every node reached, own == full exactly; left bit-identical.
      if (full > 0.0 && own < full) cells_[v].accum /= std::max(own / full, kMinCoverage);
    }
  });
}

}  // namespace octgi
