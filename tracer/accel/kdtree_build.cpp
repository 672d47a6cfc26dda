// SAH kd-tree build after Wald & Havran 2006; see kdtree_build.h for the algorithm.
// Cost: O(N log N) time (presort once, then linear work per node per level), O(N) events.
#include "tracer/accel/kdtree_build.h"

#include <algorithm>
#include <array>

namespace octgi {
namespace {

enum EventType : std::uint8_t { kEnd = 0, kPlanar = 1, kStart = 2 };

struct Event {
  float pos;
  std::uint32_t tri;
  std::uint32_t type;
  bool operator<(const Event& o) const { return pos < o.pos || (pos == o.pos && type < o.type); }
};

using EventLists = std::array<std::vector<Event>, 3>;
enum Side : std::uint8_t { kBoth = 0, kLeftOnly = 1, kRightOnly = 2 };

// Sutherland-Hodgman clip of a triangle to a box; returns the bounds of the clipped polygon
// intersected with the box (empty when nothing remains).
Aabb clip_triangle_bounds(const Triangle& t, const Aabb& box) {
  std::array<vec3, 10> a{t.v0, t.v1, t.v2}, b{};
  int n = 3;
  for (int axis = 0; axis < 3 && n > 0; ++axis) {
    for (int side = 0; side < 2 && n > 0; ++side) {
      float plane = side == 0 ? box.lo[axis] : box.hi[axis];
      auto inside = [&](const vec3& p) { return side == 0 ? p[axis] >= plane : p[axis] <= plane; };
      int m = 0;
      for (int i = 0; i < n; ++i) {
        const vec3& p = a[i];
        const vec3& q = a[(i + 1) % n];
        bool pin = inside(p), qin = inside(q);
        if (pin) b[m++] = p;
        if (pin != qin && m < 10) {
          float s = (plane - p[axis]) / (q[axis] - p[axis]);
          vec3 x = p + s * (q - p);
          x[axis] = plane;
          b[m++] = x;
        }
      }
      n = m;
      std::swap(a, b);
    }
  }
  Aabb out;
  for (int i = 0; i < n; ++i) out.extend(a[i]);
  if (n == 0) return out;
  out.lo = glm::max(out.lo, box.lo);
  out.hi = glm::min(out.hi, box.hi);
  return out;
}

void add_events(EventLists& ev, std::uint32_t tri, const Aabb& b) {
  for (int k = 0; k < 3; ++k) {
    if (b.lo[k] == b.hi[k]) {
      ev[k].push_back({b.lo[k], tri, kPlanar});
    } else {
      ev[k].push_back({b.lo[k], tri, kStart});
      ev[k].push_back({b.hi[k], tri, kEnd});
    }
  }
}

class Builder {
 public:
  Builder(const std::vector<Triangle>& tris, const KdBuildParams& p) : tris_(tris), p_(p) {
    p_.leaf_lanes = std::max(1, p_.leaf_lanes);
    if (!(p_.intersect_cost > 0.0f)) p_.intersect_cost = p_.leaf_lanes == 1 ? 0.2f : 0.6f;
    side_.resize(tris.size());
  }

  KdTopology run() {
    KdTopology out;
    Aabb box;
    for (const Triangle& t : tris_) {
      box.extend(t.v0);
      box.extend(t.v1);
      box.extend(t.v2);
    }
    out.bounds = box;
    EventLists ev;
    for (auto& e : ev) e.reserve(tris_.size() * 2);
    for (std::uint32_t i = 0; i < tris_.size(); ++i) {
      Aabb b;
      b.extend(tris_[i].v0);
      b.extend(tris_[i].v1);
      b.extend(tris_[i].v2);
      add_events(ev, i, b);
    }
    for (auto& e : ev) std::sort(e.begin(), e.end());
    max_depth_ = p_.max_depth > 0 ? p_.max_depth
                                  : static_cast<int>(6 + std::log2(std::max<std::size_t>(tris_.size(), 1)));
    max_depth_ = std::min(max_depth_, 60);  // traversal stack holds 64 entries
    out_ = &out;
    recurse(box, std::move(ev), tris_.size(), 0);
    out.nodes = pair_layout(out.nodes);
    return out;
  }

 private:
  struct Split {
    float cost = kInf;
    float pos = 0;
    int axis = -1;
    bool planar_left = true;
  };

  float tests(std::size_t n) const {
    const std::size_t lanes = static_cast<std::size_t>(std::max(1, p_.leaf_lanes));
    return static_cast<float>((n + lanes - 1) / lanes);
  }

  Split find_split(const Aabb& box, const EventLists& ev, std::size_t n) const {
    Split best;
    const float inv_area = 1.0f / box.area();
    const vec3 ext = box.extent();
    for (int k = 0; k < 3; ++k) {
      const auto& e = ev[k];
      std::size_t nl = 0, nr = n;
      const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
      const float cross_area = ext[k1] * ext[k2];
      const float perimeter = ext[k1] + ext[k2];
      for (std::size_t i = 0; i < e.size();) {
        const float pos = e[i].pos;
        std::size_t ends = 0, planars = 0, starts = 0;
        while (i < e.size() && e[i].pos == pos && e[i].type == kEnd) ++ends, ++i;
        while (i < e.size() && e[i].pos == pos && e[i].type == kPlanar) ++planars, ++i;
        while (i < e.size() && e[i].pos == pos && e[i].type == kStart) ++starts, ++i;
        nr -= planars + ends;
        if (pos > box.lo[k] && pos < box.hi[k]) {
          const float area_l = 2.0f * (cross_area + (pos - box.lo[k]) * perimeter);
          const float area_r = 2.0f * (cross_area + (box.hi[k] - pos) * perimeter);
          const float pl = area_l * inv_area, pr = area_r * inv_area;
          auto cost = [&](std::size_t cl, std::size_t cr) {
            float c = p_.traversal_cost + p_.intersect_cost * (pl * tests(cl) + pr * tests(cr));
            return (cl == 0 || cr == 0) ? c * p_.empty_bonus : c;
          };
          const float c_left = cost(nl + planars, nr), c_right = cost(nl, nr + planars);
          const float c = std::min(c_left, c_right);
          if (c < best.cost) best = Split{c, pos, k, c_left <= c_right};
        }
        nl += starts + planars;
      }
    }
    return best;
  }

  void make_leaf(const EventLists& ev) {
    KdNode node;
    node.first_ref = static_cast<std::uint32_t>(out_->refs.size());
    std::size_t count = 0;
    for (const Event& e : ev[0])
      if (e.type != kEnd) out_->refs.push_back(e.tri), ++count;
    node.bits = static_cast<std::uint32_t>(count << 2) | 3u;
    out_->nodes.push_back(node);
    ++out_->leaves;
  }

  void recurse(const Aabb& box, EventLists ev, std::size_t n, int depth) {
    out_->depth = std::max(out_->depth, depth);
    Split s = n > 0 && depth < max_depth_ ? find_split(box, ev, n) : Split{};
    if (s.axis < 0 || s.cost >= p_.intersect_cost * tests(n)) {
      make_leaf(ev);
      return;
    }
    // Classify triangles (Wald & Havran, section 4.3).
    const int k = s.axis;
    for (const Event& e : ev[k]) side_[e.tri] = kBoth;
    for (const Event& e : ev[k]) {
      if (e.type == kEnd && e.pos <= s.pos) side_[e.tri] = kLeftOnly;
      else if (e.type == kStart && e.pos >= s.pos) side_[e.tri] = kRightOnly;
      else if (e.type == kPlanar) {
        if (e.pos < s.pos || (e.pos == s.pos && s.planar_left)) side_[e.tri] = kLeftOnly;
        else side_[e.tri] = kRightOnly;
      }
    }
    Aabb lbox = box, rbox = box;
    lbox.hi[k] = s.pos;
    rbox.lo[k] = s.pos;
    // Straddlers are clipped to each child ("perfect splits") and their new events sorted.
    EventLists new_l, new_r;
    std::size_t nl = 0, nr = 0;
    for (const Event& e : ev[k]) {
      if (e.type == kEnd) continue;  // one visit per triangle: its start or planar event
      if (side_[e.tri] == kLeftOnly) ++nl;
      else if (side_[e.tri] == kRightOnly) ++nr;
      else {
        const Triangle& t = tris_[e.tri];
        Aabb bl = clip_triangle_bounds(t, lbox), br = clip_triangle_bounds(t, rbox);
        if (!bl.empty()) add_events(new_l, e.tri, bl), ++nl;
        if (!br.empty()) add_events(new_r, e.tri, br), ++nr;
      }
    }
    EventLists el, er;
    for (int a = 0; a < 3; ++a) {
      std::sort(new_l[a].begin(), new_l[a].end());
      std::sort(new_r[a].begin(), new_r[a].end());
      std::vector<Event> lo, hi;
      lo.reserve(ev[a].size() / 2 + new_l[a].size());
      hi.reserve(ev[a].size() / 2 + new_r[a].size());
      for (const Event& e : ev[a]) {
        if (side_[e.tri] == kLeftOnly) lo.push_back(e);
        else if (side_[e.tri] == kRightOnly) hi.push_back(e);
      }
      std::vector<Event>().swap(ev[a]);
      el[a].resize(lo.size() + new_l[a].size());
      std::merge(lo.begin(), lo.end(), new_l[a].begin(), new_l[a].end(), el[a].begin());
      er[a].resize(hi.size() + new_r[a].size());
      std::merge(hi.begin(), hi.end(), new_r[a].begin(), new_r[a].end(), er[a].begin());
    }
    const std::size_t self = out_->nodes.size();
    KdNode node;
    node.split = s.pos;
    out_->nodes.push_back(node);
    recurse(lbox, std::move(el), nl, depth + 1);
    // Depth-first form during the build: below child follows, bits hold the above child.
    out_->nodes[self].bits = static_cast<std::uint32_t>(out_->nodes.size() << 2) | static_cast<std::uint32_t>(k);
    recurse(rbox, std::move(er), nr, depth + 1);
  }

  // Depth-first nodes -> treelet-packed children pairs (see KdNode).
  static std::vector<KdNode> pair_layout(const std::vector<KdNode>& df) {
    std::vector<KdNode> out;
    out.reserve(df.size() + df.size() / 4 + 2);
    out.push_back(df[0]);
    out.push_back(KdNode{{0.0f}, 3u});  // pad: pairs start at even indices, inside one line
    struct Pending {
      std::uint32_t old_index, new_index;
    };
    std::vector<Pending> stack;
    if (!df[0].leaf()) stack.push_back({0, 0});
    std::vector<Pending> line;
    while (!stack.empty()) {
      line.assign(1, stack.back());
      stack.pop_back();
      std::size_t placed = 0;
      for (std::size_t q = 0; q < line.size() && placed < 4; ++q, ++placed) {
        const Pending p = line[q];
        const std::uint32_t c = static_cast<std::uint32_t>(out.size());
        const std::uint32_t kids[2] = {p.old_index + 1, df[p.old_index].bits >> 2};
        for (int j = 0; j < 2; ++j) {
          out.push_back(df[kids[j]]);
          if (!df[kids[j]].leaf()) line.push_back({kids[j], c + static_cast<std::uint32_t>(j)});
        }
        out[p.new_index].bits = (c << 2) | (df[p.old_index].bits & 3u);
      }
      for (std::size_t q = line.size(); q-- > placed;) stack.push_back(line[q]);
    }
    return out;
  }

  const std::vector<Triangle>& tris_;
  KdBuildParams p_;
  std::vector<std::uint8_t> side_;
  int max_depth_ = 0;
  KdTopology* out_ = nullptr;
};

}  // namespace

KdTopology build_kdtree(const std::vector<Triangle>& triangles, const KdBuildParams& params) {
  return Builder(triangles, params).run();
}

}  // namespace octgi
