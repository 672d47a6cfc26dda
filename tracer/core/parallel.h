// parallel_for over [0, n) in fixed-size chunks handed out by an atomic counter.
// Work items must not depend on which thread runs them; then results are identical for any
// thread count. Exceptions in workers are re-thrown on the calling thread.
#pragma once
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace octgi {

inline int default_threads() { return std::max(1u, std::thread::hardware_concurrency()); }

// f(begin, end, thread_index) is called for disjoint chunks covering [0, n).
template <class F>
void parallel_for(std::size_t n, int threads, std::size_t chunk, F&& f) {
  threads = std::max(1, threads);
  chunk = std::max<std::size_t>(1, chunk);
  if (threads == 1 || n <= chunk) {
    for (std::size_t b = 0; b < n; b += chunk) f(b, std::min(n, b + chunk), 0);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&](int tid) {
    try {
      for (;;) {
        std::size_t b = next.fetch_add(chunk);
        if (b >= n) break;
        f(b, std::min(n, b + chunk), tid);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next = n;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker, t);
  worker(0);
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace octgi
