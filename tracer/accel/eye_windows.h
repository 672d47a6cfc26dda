// Per-view culling of a leaf's triangles for packets of primary rays. Every primary ray of a
// render leaves one eye E, so each triangle's bounding rectangle on the eye's image plane can
// be computed once per render: for axes (f, r, w), a point p in front of the eye (z = (p-E).f > 0)
// lands at P(p) = ((p-E).r / z, (p-E).w / z). P is a projective map, so a triangle wholly in
// front of the eye lands inside the rectangle of its three vertices' images, and a ray of
// direction d lands at P(E + t d) = (d.r / d.f, d.w / d.f) for every t > 0. A packet's rays give
// a rectangle of their own; a triangle whose rectangle misses it cannot be hit by any of them.
// Why: the packet frustum's spheres (packet_frustum.h) keep 25 triangles of a 4x4 block on
// Figure 1, of which 3 are hit: a sphere is a loose bound for a triangle, and a plane test of a
// sphere passes it near the pyramid's edges. Rectangles are tighter in both respects (15.4
// candidates a block where both apply, of the spheres' 25.4), and a packet tests 8 triangles
// in 4 comparisons, against the sphere test's 25 operations.
// Exactness: a rectangle is widened by what Wald's test may accept outside a triangle (its edge
// slack, 1e-6 of the size plus 4 eps of the distance, inside delta = 1e-5 of the distances)
// carried through P's derivative (|dP| <= delta (1 + |P|) / (z - delta)), and the packet's by
// its rays' rounding (a few eps of 1 + |P| for rays within 60 degrees of f, inside 1e-5). A
// triangle that reaches within 1e-3 of its distance of the eye plane, or behind it, has the
// whole plane as its rectangle. A packet of another origin, or wider than 60 degrees, is
// not culled here (the spheres still are). Computed in float: the projection's rounding is a
// few eps of the same quantities, far inside the margins.
// Cost: per render one pass over the triangles in scene order (3 projections each, 8 lanes at
// a time) and one over the triangle packets, on all threads (1.8-2.1 ms on 2 threads for
// Figure 1's 209k triangles); 16 bytes per triangle lane; per packet tested 4 comparisons.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "tracer/accel/ray_packet.h"
#include "tracer/accel/triangle_packets.h"
#include "tracer/core/huge_pages.h"
#include "tracer/core/parallel.h"
#include "tracer/scene/scene.h"

namespace octgi {

// The image-plane rectangles of one triangle packet's triangles, lane for lane: an unused lane
// has an empty one (lo = +inf, hi = -inf), a triangle near or behind the eye plane the whole
// plane.
struct alignas(64) TriangleWindows {
  TriangleWindows() {}  // uninitialized: the build writes every lane (a zeroing pass was a fifth of it)
  vfloat x_lo, x_hi, y_lo, y_hi;
};

// A packet's rectangle, each bound broadcast to a triangle packet's lanes.
struct PacketWindow {
  vfloat x_lo, x_hi, y_lo, y_hi;
  // Bit j: the rectangle of triangle j overlaps the packet's (touching counts).
  unsigned candidates(const TriangleWindows& t) const {
    return packet::lane_mask((t.x_lo <= x_hi) & (t.x_hi >= x_lo) & (t.y_lo <= y_hi) & (t.y_hi >= y_lo));
  }
};

class EyeWindows {
 public:
  EyeWindows() = default;
  // The rectangles of `packets` triangle packets seen from `eye` along `forward`, with
  // `right` and `down` the image axes (each normalized here); prim_of(i, j) is the triangle
  // of lane j of packet i, kNoPrim where the lane is unused; source: the packets' owner.
  template <class PrimOf>
  EyeWindows(const std::vector<Triangle>& tris, std::size_t packets, PrimOf prim_of, const vec3& eye,
             const vec3& forward, const vec3& right, const vec3& down, int threads, const void* source = nullptr)
      : owner(source), eye_(eye), f_(glm::normalize(forward)), r_(glm::normalize(right)), w_(glm::normalize(down)) {
    // Triangle by triangle in the scene's order first (a stream, kPacketLanes at a time), then
    // lane by lane into the packets: in the packets' order each triangle is a cache miss (the
    // build took 22 ms instead of 1 on Figure 1's 209k triangles).
    big_vector<Window> by_triangle(tris.size());
    const std::size_t groups = (tris.size() + kPacketLanes - 1) / kPacketLanes;
    parallel_for(groups, threads, 1024, [&](std::size_t b, std::size_t e, int) {
      for (std::size_t g = b; g < e; ++g) {
        const std::size_t first = g * kPacketLanes;
        triangle_windows(tris.data() + first, static_cast<int>(std::min<std::size_t>(kPacketLanes, tris.size() - first)),
                         by_triangle.data() + first);
      }
    });
    windows_.resize(packets);
    parallel_for(packets, threads, 2048, [&](std::size_t b, std::size_t e, int) {
      constexpr std::size_t kAhead = 4;  // packets whose triangles are requested before use
      for (std::size_t i = b; i < e; ++i) {
        if (i + kAhead < e)
          for (int j = 0; j < kPacketLanes; ++j)
            if (const std::uint32_t prim = prim_of(i + kAhead, j); prim != kNoPrim) __builtin_prefetch(&by_triangle[prim]);
        TriangleWindows& out = windows_[i];
        for (int j = 0; j < kPacketLanes; ++j) {
          const std::uint32_t prim = prim_of(i, j);
          const Window w = prim != kNoPrim ? by_triangle[prim] : Window{kInf, -kInf, kInf, -kInf};
          out.x_lo[j] = w.x_lo, out.x_hi[j] = w.x_hi, out.y_lo[j] = w.y_lo, out.y_hi[j] = w.y_hi;
        }
      }
    });
  }

  std::size_t packet_count() const { return windows_.size(); }
  // The packets' owner (the kd-tree that built this), so a tree never reads another's windows.
  const void* owner = nullptr;

  const TriangleWindows& operator[](std::size_t packet) const { return windows_[packet]; }

  // The rectangle of the rays in `live`; false where they do not all leave this eye or some
  // ray is more than 60 degrees off the view axis.
  bool packet_window(const RayLanes& rays, unsigned live, PacketWindow& out) const {
    using namespace raypacket;
    if (live == 0) return false;
    const rint in = lanes(live);
    const rint same = (rays.o[0] == eye_.x) & (rays.o[1] == eye_.y) & (rays.o[2] == eye_.z);
    auto dot = [&](const vec3& a) { return (rays.d[0] * a.x + rays.d[1] * a.y) + rays.d[2] * a.z; };
    const rfloat s = dot(f_), len2 = (rays.d[0] * rays.d[0] + rays.d[1] * rays.d[1]) + rays.d[2] * rays.d[2];
    if (bits(same & in & (s > 0.0f) & (4.0f * s * s > len2)) != live) return false;
    const rfloat px = dot(r_) / s, py = dot(w_) / s;
    float x_lo, x_hi, y_lo, y_hi;
    lane_range(px, in, x_lo, x_hi);
    lane_range(py, in, y_lo, y_hi);
    const float margin = 1e-5f * (1.0f + std::max({-x_lo, x_hi, -y_lo, y_hi}));
    out.x_lo = packet::splat(x_lo - margin), out.x_hi = packet::splat(x_hi + margin);
    out.y_lo = packet::splat(y_lo - margin), out.y_hi = packet::splat(y_hi + margin);
    return true;
  }

 private:
  struct Window {
    Window() {}  // uninitialized, as TriangleWindows
    Window(float a, float b, float c, float d) : x_lo(a), x_hi(b), y_lo(c), y_hi(d) {}
    float x_lo, x_hi, y_lo, y_hi;
  };

  // The widened rectangles of count <= kPacketLanes consecutive triangles, lane by lane in
  // vectors; the whole plane for one that reaches near or behind the eye plane. In float: the
  // projections' rounding (a few eps of dist / z (1 + |P|)) is inside delta's margin, and the
  // margin (at least 1e-5 (1 + |P|), as dist >= z) dwarfs the final subtraction's.
  void triangle_windows(const Triangle* t, int count, Window* out) const {
    using namespace packet;
    alignas(64) float v[3][3][kPacketLanes] = {};  // vertex, axis, lane
    for (int j = 0; j < count; ++j) {
      const vec3 corner[3] = {t[j].v0, t[j].v1, t[j].v2};
      for (int k = 0; k < 3; ++k)
        for (int a = 0; a < 3; ++a) v[k][a][j] = corner[k][a] - eye_[a];
    }
    auto load = [](const float* p) {
      vfloat x;
      std::memcpy(&x, p, sizeof x);
      return x;
    };
    const vfloat zero = splat(0.0f);
    vfloat px[3], py[3], z[3], dist = zero;
    for (int k = 0; k < 3; ++k) {
      const vfloat qx = load(v[k][0]), qy = load(v[k][1]), qz = load(v[k][2]);
      const vfloat l1 = (abs(qx) + abs(qy)) + abs(qz);
      dist = l1 > dist ? l1 : dist;
      z[k] = (qx * f_.x + qy * f_.y) + qz * f_.z;
      px[k] = (qx * r_.x + qy * r_.y) + qz * r_.z;
      py[k] = (qx * w_.x + qy * w_.y) + qz * w_.z;
    }
    auto lo3 = [](vfloat a, vfloat b, vfloat c) { const vfloat m = a < b ? a : b; return m < c ? m : c; };
    auto hi3 = [](vfloat a, vfloat b, vfloat c) { const vfloat m = a > b ? a : b; return m > c ? m : c; };
    const vfloat z_min = lo3(z[0], z[1], z[2]);
    const vfloat delta = 1e-5f * (dist + (std::abs(eye_.x) + std::abs(eye_.y) + std::abs(eye_.z)));
    const vint ahead = (z_min > 1e-3f * dist + 2.0f * delta) & (dist < kInf);
    for (int k = 0; k < 3; ++k) {
      const vfloat inv_z = 1.0f / (ahead ? z[k] : splat(1.0f));
      px[k] *= inv_z, py[k] *= inv_z;
    }
    const vfloat x_lo = lo3(px[0], px[1], px[2]), x_hi = hi3(px[0], px[1], px[2]);
    const vfloat y_lo = lo3(py[0], py[1], py[2]), y_hi = hi3(py[0], py[1], py[2]);
    const vfloat extent = hi3(abs(x_lo) > abs(x_hi) ? abs(x_lo) : abs(x_hi), abs(y_lo), abs(y_hi));
    // 1.1: the axes' lengths (unit to a few eps) and this expression's own rounding.
    const vfloat margin = 1.1f * delta * (1.0f + extent) / (ahead ? z_min - delta : splat(1.0f));
    const vfloat inf = splat(kInf);
    const vfloat lx = ahead ? x_lo - margin : -inf, hx = ahead ? x_hi + margin : inf;
    const vfloat ly = ahead ? y_lo - margin : -inf, hy = ahead ? y_hi + margin : inf;
    for (int j = 0; j < count; ++j) out[j] = Window{lx[j], hx[j], ly[j], hy[j]};
  }

  vec3 eye_{0.0f}, f_{0, 0, 1}, r_{1, 0, 0}, w_{0, 1, 0};
  big_vector<TriangleWindows> windows_;
};

}  // namespace octgi
