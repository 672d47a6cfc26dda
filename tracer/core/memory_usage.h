// The process's resident memory, read from /proc/self/status (Linux): now (VmRSS) and its
// high-water mark (VmHWM), which writing "5" to /proc/self/clear_refs resets, so a phase's peak
// can be measured alone. 0 where the numbers are unavailable. Cost: one small file read.
#pragma once
#include <cstddef>
#include <fstream>
#include <string>

namespace octgi {

namespace memory_detail {
inline std::size_t status_kib(const char* field) {
  std::ifstream in("/proc/self/status");
  std::string key;
  std::size_t kib = 0;
  while (in >> key) {
    if (key == field) {
      in >> kib;
      return kib;
    }
    std::getline(in, key);
  }
  return 0;
}
}  // namespace memory_detail

inline std::size_t resident_bytes() { return memory_detail::status_kib("VmRSS:") * 1024; }
inline std::size_t peak_resident_bytes() { return memory_detail::status_kib("VmHWM:") * 1024; }
// Starts a new high-water mark at the current resident size; false if the kernel refuses.
inline bool reset_peak_resident() {
  std::ofstream out("/proc/self/clear_refs");
  out << "5";
  out.flush();
  return static_cast<bool>(out);
}

}  // namespace octgi
