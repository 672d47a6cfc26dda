// Progress: one self-overwriting stderr line with percent, rate and ETA, for long loops.
// Silent when stderr is not a terminal (CI logs, pipes). Thread-safe add(); the printing is
// rate-limited to a few updates per second so it never shows in a profile.
#pragma once
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>
#include <unistd.h>

namespace octgi {

class Progress {
 public:
  Progress(std::string label, std::size_t total, const char* unit = "items")
      : label_(std::move(label)), unit_(unit), total_(total),
        enabled_(isatty(fileno(stderr)) != 0), start_(clock::now()), last_(start_) {}
  ~Progress() { finish(); }

  void add(std::size_t n) {
    if (!enabled_) return;  // quiet: not even the shared counter, which threads would contend for
    std::size_t done = done_.fetch_add(n) + n;
    auto now = clock::now();
    if (now - last_.load() < std::chrono::milliseconds(250)) return;
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock()) return;
    last_ = now;
    print(done, now, false);
  }

  void finish() {
    if (!enabled_ || finished_) return;
    finished_ = true;
    print(done_.load(), clock::now(), true);
  }

 private:
  using clock = std::chrono::steady_clock;
  void print(std::size_t done, clock::time_point now, bool final) {
    double secs = std::chrono::duration<double>(now - start_).count();
    double rate = secs > 0 ? static_cast<double>(done) / secs : 0.0;
    double eta = rate > 0 && total_ > done ? static_cast<double>(total_ - done) / rate : 0.0;
    double pct = total_ ? 100.0 * static_cast<double>(done) / static_cast<double>(total_) : 100.0;
    std::fprintf(stderr, "\r%s: %5.1f%%  %.3g %s/s  ETA %.0fs   %s", label_.c_str(), pct, rate, unit_,
                 eta, final ? "\n" : "");
    std::fflush(stderr);
  }
  std::string label_;
  const char* unit_;
  std::size_t total_;
  bool enabled_;
  bool finished_ = false;
  std::atomic<std::size_t> done_{0};
  clock::time_point start_;
  std::atomic<clock::time_point> last_;
  std::mutex mutex_;
};

}  // namespace octgi
