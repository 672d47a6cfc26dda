// Query point files; see query_points.h.
#include "experiments/lib/query_points.h"

#include <cstring>
#include <filesystem>
#include <fstream>

#include "tracer/core/error.h"
#include "tracer/core/atomic_file.h"

namespace octgi {

namespace {
constexpr char kMagic[8] = {'O', 'C', 'T', 'G', 'I', 'Q', 'P', '1'};
}

void write_query_points(const std::string& path, const std::vector<QueryPoint>& points) {
  std::string data(kMagic, 8);
  const std::uint64_t n = points.size();
  data.append(reinterpret_cast<const char*>(&n), sizeof n);
  static_assert(sizeof(QueryPoint) == 24);
  data.append(reinterpret_cast<const char*>(points.data()), points.size() * sizeof(QueryPoint));
  write_text_atomic(path, data);
}

std::vector<QueryPoint> read_query_points(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "file", "cannot open (missing or unreadable)");
  char magic[8];
  std::uint64_t n = 0;
  if (!in.read(magic, 8) || std::memcmp(magic, kMagic, 8) != 0) throw InputError(path, 0, "magic", "not an octgi query point file");
  if (!in.read(reinterpret_cast<char*>(&n), sizeof n)) throw InputError(path, 0, "count", "truncated header");
  const auto size = std::filesystem::file_size(path);
  if (size != 16 + n * sizeof(QueryPoint)) throw InputError(path, 0, "count", "file size does not match the point count (truncated?)");
  std::vector<QueryPoint> points(n);
  in.read(reinterpret_cast<char*>(points.data()), static_cast<std::streamsize>(n * sizeof(QueryPoint)));
  for (std::size_t i = 0; i < n; ++i)
    if (!all_finite(points[i].position) || !all_finite(points[i].normal))
      throw InputError(path, 0, "point #" + std::to_string(i), "NaN or infinite coordinate");
  return points;
}

}  // namespace octgi
