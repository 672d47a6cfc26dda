// Run-time git commit and machine name; see provenance.h.
#include "experiments/lib/provenance.h"

#include <sys/utsname.h>

#include <cstdio>

#include "tracer/core/parallel.h"

namespace octgi {
namespace {
std::string run(const std::string& cmd) {
  std::string out;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    if (pclose(p) != 0) return "";
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}
}  // namespace

std::string source_commit() {
  const std::string git = std::string("git -C '") + OCTGI_SOURCE_DIR + "' ";
  std::string id = run(git + "rev-parse --short=12 HEAD 2>/dev/null");
  if (id.empty()) return OCTGI_COMMIT;
  // Only tracked source changes make a tree dirty; results/ is output.
  if (!run(git + "status --porcelain --untracked-files=no -- . ':!results' 2>/dev/null").empty()) id += "-dirty";
  return id;
}

std::string provenance_columns(const std::string& scene_path, std::uint64_t seed) {
  return source_commit() + "," + scene_path.substr(scene_path.find_last_of('/') + 1) + "," + std::to_string(seed);
}

std::string machine_name() {
  utsname u{};
  uname(&u);
#if defined(__AVX512F__)
  const char* isa = "avx512";
#elif defined(__AVX2__)
  const char* isa = "avx2";
#elif defined(__SSE2__)
  const char* isa = "sse2";
#else
  const char* isa = "scalar";
#endif
  return std::string(u.nodename) + "/" + std::to_string(default_threads()) + "cpu/" + isa;
}

}  // namespace octgi
