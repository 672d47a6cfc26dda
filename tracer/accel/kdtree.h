// KdTree<Test>: the SAH kd-tree of kdtree_build.h with triangle records of one test flavour
// stored in leaf order, so a leaf's triangles are one contiguous run in memory and traversal
// never indirects through a triangle index. The registered tracers ("kd_wald", "kd_mt") test a
// leaf's triangles in packets of kPacketLanes (triangle_packets.h), and the SAH prices a leaf
// by its packet count; the scalar flavours (WaldTest, MtTest) stay for comparison.
// Traversal: iterative front-to-back with an explicit stack (Havran 2000, "TA_B^rec" simplified
// as in pbrt); early exit once the closest hit lies before the current node's entry distance.
// Cost per ray: O(log N) nodes plus the triangles of the leaves pierced.
#pragma once
#include <algorithm>
#include <chrono>
#include <string_view>

#include "tracer/core/huge_pages.h"
#include "tracer/accel/eye_windows.h"
#include "tracer/accel/kdtree_build.h"
#include "tracer/accel/packet_frustum.h"
#include "tracer/accel/triangle_packets.h"

namespace octgi {

// Triangles per record: 1 for the scalar tests, kLanes for packet tests.
template <class Test>
constexpr int lanes_of() {
  if constexpr (requires { Test::kLanes; }) return Test::kLanes;
  else return 1;
}

template <class Test>
class KdTree {
 public:
  using Record = typename Test::Record;
  static constexpr std::string_view name = Test::name;
  static constexpr int kLanes = lanes_of<Test>();
  // Tests of one triangle against a ray packet (WaldPacketTest): packets then cull a leaf's
  // triangles by their frustum first (packet_frustum.h), with a sphere per triangle.
  static constexpr bool kTriangleAgainstPacket =
      requires(const Record& r, const RayLanes& rays, raypacket::rint active, HitLanes& hit) {
        Test::intersect_rays(r, rays, active, hit, 0u);
      };

  explicit KdTree(const Scene& scene, KdBuildParams params = {}) {
    auto t0 = std::chrono::steady_clock::now();
    if (params.leaf_lanes == 0) params.leaf_lanes = kLanes;
    KdTopology topo = build_kdtree(scene.triangles, params);
    nodes_.assign(topo.nodes.begin(), topo.nodes.end());
    bounds_ = topo.bounds;
    depth_ = topo.depth;
    if constexpr (kLanes == 1) {
      records_.reserve(topo.refs.size());
      for (std::uint32_t prim : topo.refs) records_.push_back(Test::make(scene.triangles[prim], prim));
    } else {
      // A leaf's triangles become ceil(count / kLanes) packets; its first_ref then indexes
      // packets. Leaves are packed in reference (depth-first build) order.
      std::vector<std::uint32_t> leaves;
      for (std::uint32_t i = 0; i < nodes_.size(); ++i)
        if (nodes_[i].leaf()) leaves.push_back(i);
      std::sort(leaves.begin(), leaves.end(), [&](auto a, auto b) { return nodes_[a].first_ref < nodes_[b].first_ref; });
      for (std::uint32_t leaf : leaves) {
        KdNode& node = nodes_[leaf];
        const std::uint32_t first = node.first_ref, n = node.count();
        node.first_ref = static_cast<std::uint32_t>(records_.size());
        for (std::uint32_t i = 0; i < n; i += kLanes) {
          const int count = static_cast<int>(std::min<std::uint32_t>(kLanes, n - i));
          records_.push_back(Test::make(scene.triangles, topo.refs.data() + first + i, count));
          if constexpr (kTriangleAgainstPacket) spheres_.push_back(TriangleSpheres::make(scene.triangles, topo.refs.data() + first + i, count));
        }
      }
    }
    build_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    triangle_count_ = scene.triangles.size();
  }

  // Not inlined (nor occluded): each tracer's traversal is then one function whose code layout
  // does not depend on its caller. Inlined into a benchmark loop, the kd_wald / kd_mt ratio
  // moved by 5-10% with the order of the two calls in the source.
  [[gnu::noinline]] Hit intersect(const Ray& ray) const {
    Hit hit;
    hit.t = ray.tmax;
    traverse<false>(ray, hit);
    if (hit.prim == kNoPrim) hit.t = kInf;
    return hit;
  }

  // Up to kRayPacket rays sharing an origin, traced together (kdtree_packets.h); each hit equals
  // intersect()'s. With `eye` (this tree's eye_windows), packets from its eye also skip the
  // triangles whose image-plane rectangle misses theirs.
  void intersect_packet(const Ray* rays, Hit* hits, int n, const EyeWindows* eye = nullptr) const;

  // Every triangle packet's rectangle seen from a camera's eye (eye_windows.h), for the
  // primary rays of one render; tris are the scene's triangles this tree was built from.
  EyeWindows eye_windows(const std::vector<Triangle>& tris, const Camera& cam, int threads) const
    requires kTriangleAgainstPacket
  {
    return EyeWindows(tris, records_.size(), [&](std::size_t i, int j) { return records_[i].prim[j]; }, cam.eye,
                      cam.forward_, cam.right_, cam.down_, threads, this);
  }

  [[gnu::noinline]] bool occluded(const Ray& ray) const {
    Hit hit;
    hit.t = ray.tmax;
    return traverse<true>(ray, hit);
  }

  // Visits every (ray, record) pair the traversal tests; for the triangle-test microbenchmark.
  template <class F>
  void for_each_tested(const Ray& ray, F&& f) const {
    Hit hit;
    hit.t = ray.tmax;
    traverse<false>(ray, hit, &f);
  }

  double build_seconds() const { return build_seconds_; }
  std::size_t memory_bytes() const {
    return nodes_.size() * sizeof(KdNode) + records_.size() * sizeof(Record) + spheres_.size() * sizeof(TriangleSpheres);
  }
  std::size_t node_count() const { return nodes_.size(); }
  std::size_t reference_count() const { return records_.size(); }
  std::size_t triangle_count() const { return triangle_count_; }
  int depth() const { return depth_; }
  const big_vector<Record>& records() const { return records_; }

 private:
  // The rays of one vector packet (up to kRayLanes); intersect_packet cuts its rays into these.
  void intersect_lanes(const Ray* rays, Hit* hits, int n, const EyeWindows* eye) const;

  struct Todo {
    std::uint32_t node;
    float tmin, tmax;
  };

  struct NoVisitor {
    void operator()(const Record&) const {}
  };

  template <bool kAnyHit, class F = NoVisitor>
  bool traverse(const Ray& ray, Hit& hit, F* visit = nullptr) const {
    const float o[3] = {ray.origin.x, ray.origin.y, ray.origin.z};
    const float d[3] = {ray.dir.x, ray.dir.y, ray.dir.z};
    const float inv[3] = {1.0f / d[0], 1.0f / d[1], 1.0f / d[2]};
    // Clip the ray to the scene box (slab test; NaN from 0 * inf fails safe via min/max order).
    float t0 = ray.tmin, t1 = ray.tmax;
    for (int a = 0; a < 3; ++a) {
      float tn = (bounds_.lo[a] - o[a]) * inv[a];
      float tf = (bounds_.hi[a] - o[a]) * inv[a];
      if (tn > tf) std::swap(tn, tf);
      tf *= 1.0f + 4.0f * std::numeric_limits<float>::epsilon();  // pbrt's conservative slab
      t0 = tn > t0 ? tn : t0;
      t1 = tf < t1 ? tf : t1;
      if (t0 > t1) return false;
    }
    Todo stack[64];
    int sp = 0;
    std::uint32_t index = 0;
    for (;;) {
      if (hit.t < t0) break;
      const KdNode& node = nodes_[index];
      if (!node.leaf()) {
        const int a = node.axis();
        const float t_plane = (node.split - o[a]) * inv[a];
        const bool below_first = o[a] < node.split || (o[a] == node.split && d[a] <= 0.0f);
        const std::uint32_t first = node.children() + (below_first ? 0u : 1u);
        const std::uint32_t second = node.children() + (below_first ? 1u : 0u);
        if (t_plane > t1 || t_plane <= 0.0f) {
          index = first;
        } else if (t_plane < t0) {
          index = second;
        } else {
          stack[sp++] = Todo{second, t_plane, t1};
          index = first;
          t1 = t_plane;
        }
        continue;
      }
      const Record* rec = records_.data() + node.first_ref;
      const std::uint32_t n = (node.count() + kLanes - 1) / kLanes;
      for (std::uint32_t i = 0; i < n; ++i) {
        if constexpr (!std::is_same_v<F, NoVisitor>) (*visit)(rec[i]);
        if (Test::intersect(rec[i], o, d, ray.tmin, hit) && kAnyHit) return true;
      }
      if (sp == 0) break;
      --sp;
      index = stack[sp].node;
      t0 = stack[sp].tmin;
      t1 = stack[sp].tmax;
    }
    return hit.prim != kNoPrim;
  }

  // Huge pages (as Embree uses on Linux): gather rays touch nodes and packets all over both
  // arrays, and in 4 KiB pages nearly every packet would be a TLB miss.
  big_vector<KdNode> nodes_;
  big_vector<Record> records_;
  big_vector<TriangleSpheres> spheres_;  // record for record, where packets cull (kTriangleAgainstPacket)
  Aabb bounds_;
  int depth_ = 0;
  std::size_t triangle_count_ = 0;
  double build_seconds_ = 0;
};

// The registered tracers test leaves in packets; the scalar trees remain for the triangle-test
// microbenchmark and for comparison.
using KdWaldTracer = KdTree<WaldPacketTest>;
using KdMtTracer = KdTree<MtPacketTest>;
using KdWaldScalarTracer = KdTree<WaldTest>;
using KdMtScalarTracer = KdTree<MtTest>;

}  // namespace octgi

#include "tracer/accel/kdtree_packets.h"  // KdTree::intersect_packet
