// SAH kd-tree construction in O(N log N) (Wald & Havran 2006, "On building fast kd-trees for
// ray tracing, and on doing that in O(N log N)"): one presort of split events per axis, a linear
// sweep per node for the cheapest plane, "perfect splits" by clipping straddling triangles to the
// child boxes, and event lists split (not resorted) into the children.
// The result is a compact 8-byte-node topology shared by every triangle-test flavour.
#pragma once
#include <cstdint>
#include <vector>

#include "tracer/core/math.h"
#include "tracer/scene/scene.h"

namespace octgi {

struct KdBuildParams {
  float traversal_cost = 1.0f;   //!< SAH cost of one traversal step
  float intersect_cost = 0.0f;   //!< SAH cost of one triangle (packet) test; 0: 0.2 for a
                                 //!< scalar test, 0.6 for a packet (tuned by gather rays/s,
                                 //!< flat within 10% over 0.1-0.5 scalar, 0.5-0.8 packets)
  float empty_bonus = 0.8f;      //!< cost factor for splits that cut off empty space
  int max_depth = 0;             //!< 0: 6 + log2(N), at most 60
  int leaf_lanes = 0;            //!< triangles tested together (packets; 0: the test's): a leaf of n costs
                                 //!< ceil(n / leaf_lanes) tests
};

// Interior: bits 0-1 axis, bits 2-31 index of the children pair (below at c, above at c + 1).
// Leaf: bits 0-1 == 3, bits 2-31 primitive count; first_ref indexes the leaf reference array.
// Pairs are packed four to a 64-byte line in treelets (a pair, then its children's pairs
// breadth-first), so a descent touches about one cache line per two levels.
struct KdNode {
  union {
    float split;
    std::uint32_t first_ref;
  };
  std::uint32_t bits;
  bool leaf() const { return (bits & 3u) == 3u; }
  int axis() const { return static_cast<int>(bits & 3u); }
  std::uint32_t children() const { return bits >> 2; }
  std::uint32_t count() const { return bits >> 2; }
};
static_assert(sizeof(KdNode) == 8);

struct KdTopology {
  std::vector<KdNode> nodes;
  std::vector<std::uint32_t> refs;  // triangle ids, leaf by leaf
  Aabb bounds;
  int depth = 0;
  std::size_t leaves = 0;
};

KdTopology build_kdtree(const std::vector<Triangle>& triangles, const KdBuildParams& params = {});

}  // namespace octgi
