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

// A point with its input index, partitioned in place: the median selection reads contiguous
// 16-byte entries instead of gathering positions through an index array (a cache miss per
// comparison once the subsets outgrow the caches). The order, coordinate then index, is total,
// so each subset's median and the sets either side of it are those of the indirect build: the
// same tree.
struct Entry {
  vec3 p;
  std::uint32_t index;
};

struct Builder {
  big_vector<Entry>& work;
  big_vector<std::uint32_t>& order;
  big_vector<std::uint32_t>& axis;

  void run(std::size_t lo, std::size_t hi, std::size_t heap, int spare_threads) {
    while (lo < hi) {
      const std::size_t n = hi - lo;
      Aabb box;
      for (std::size_t i = lo; i < hi; ++i) box.extend(work[i].p);
      const int a = box.longest_axis();
      const std::size_t m = lo + left_size(n);
      std::nth_element(work.begin() + lo, work.begin() + m, work.begin() + hi, [a](const Entry& x, const Entry& y) {
        return x.p[a] < y.p[a] || (x.p[a] == y.p[a] && x.index < y.index);
      });
      order[heap] = work[m].index;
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
  big_vector<std::uint32_t> order(n), axis(n);
  big_vector<Entry> work(n);
  for (std::size_t i = 0; i < n; ++i) work[i] = Entry{points[i], static_cast<std::uint32_t>(i)};
  Builder{work, order, axis}.run(0, n, 0, threads - 1);
  nodes_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const vec3& p = points[order[i]];
    nodes_[i] = Node{p.x, p.y, p.z, axis[i]};
  }
  return order;
}

}  // namespace octgi
