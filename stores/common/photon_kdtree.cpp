// Left-balanced heap-order kd-tree build; see photon_kdtree.h.
#include "stores/common/photon_kdtree.h"

#include <thread>

namespace octgi {
namespace {

// Size of the left subtree of a left-balanced (complete) binary tree with n nodes.
std::size_t left_size(std::size_t n) {
  if (n <= 1) return 0;
  std::size_t h = 0;
  while ((std::size_t{2} << h) <= n) ++h;  // 2^(h+1) <= n: h = floor(log2 n)
  const std::size_t full = (std::size_t{1} << h) - 1;        // nodes above the last level
  const std::size_t last = n - full;                         // nodes on the last level
  const std::size_t half = std::size_t{1} << (h - 1);        // last-level slots under the left child
  return (half - 1) + std::min(last, half);
}

struct Builder {
  const big_vector<vec3>& pts;
  big_vector<std::uint32_t>& idx;
  big_vector<std::uint32_t>& order;
  big_vector<std::uint32_t>& axis;

  void run(std::size_t lo, std::size_t hi, std::size_t heap, int spare_threads) {
    while (lo < hi) {
      const std::size_t n = hi - lo;
      Aabb box;
      for (std::size_t i = lo; i < hi; ++i) box.extend(pts[idx[i]]);
      const int a = box.longest_axis();
      const std::size_t m = lo + left_size(n);
      std::nth_element(idx.begin() + lo, idx.begin() + m, idx.begin() + hi,
                       [&](std::uint32_t x, std::uint32_t y) {
                         return pts[x][a] < pts[y][a] || (pts[x][a] == pts[y][a] && x < y);
                       });
      order[heap] = idx[m];
      axis[heap] = static_cast<std::uint32_t>(a);
      if (spare_threads > 0 && n > 100000) {
        std::thread left([&, lo, m, heap, spare_threads] { run(lo, m, 2 * heap + 1, spare_threads / 2); });
        run(m + 1, hi, 2 * heap + 2, (spare_threads - 1) / 2);
        left.join();
        return;
      }
      run(lo, m, 2 * heap + 1, 0);
      lo = m + 1;
      heap = 2 * heap + 2;
    }
  }
};

}  // namespace

big_vector<std::uint32_t> PhotonKdTree::build(const big_vector<vec3>& points, int threads) {
  const std::size_t n = points.size();
  big_vector<std::uint32_t> idx(n), order(n), axis(n);
  for (std::size_t i = 0; i < n; ++i) idx[i] = static_cast<std::uint32_t>(i);
  Builder{points, idx, order, axis}.run(0, n, 0, threads - 1);
  nodes_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const vec3& p = points[order[i]];
    nodes_[i] = Node{p.x, p.y, p.z, axis[i]};
  }
  return order;
}

}  // namespace octgi
