// bench_tracers --csv end to end on a small scene: the columns scripts read, one row per tracer,
// ray kind and thread count, and the same hit counts from every tracer on the same rays.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/test_util.h"

namespace octgi {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
  return out;
}

TEST(BenchTracersCsv, RowsCarryTheDocumentedColumnsAndEveryTracerHitsTheSameRays) {
  const std::string cmd = std::string(OCTGI_BINARY_DIR) + "/bench_tracers --csv --scene " + test::scene_path("cornell") +
                          " --gather 20000 --primary 64x64 2>/dev/null";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string text;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) text.append(buf, n);
  ASSERT_EQ(pclose(pipe), 0) << text;

  std::stringstream in(text);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  const std::vector<std::string> header = split(line);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const char* name : {"tracer", "ray_kind", "threads", "mrays_per_s", "build_s", "bytes_per_triangle", "rays", "hits",
                           "commit", "scene", "seed"})
    ASSERT_TRUE(col.count(name)) << "missing column " << name;

  std::map<std::string, std::string> hits;  // ray kind -> hit count of the first tracer seen
  std::map<std::string, int> rows;          // tracer/kind -> rows (one per thread count)
  while (std::getline(in, line)) {
    const std::vector<std::string> f = split(line);
    ASSERT_EQ(f.size(), header.size()) << line;
    const std::string& kind = f[col["ray_kind"]];
    if (kind == "triangle_test") continue;
    ASSERT_TRUE(kind == "primary" || kind == "gather" || kind == "primary_packet" || kind == "primary_eye") << line;
    const double rate = std::stod(f[col["mrays_per_s"]]);
    EXPECT_TRUE(std::isfinite(rate) && rate > 0) << line;
    EXPECT_GT(std::stod(f[col["bytes_per_triangle"]]), 0) << line;
    EXPECT_EQ(f[col["scene"]], "cornell.toml");
    ++rows[f[col["tracer"]] + "/" + kind];
    // Packets trace the primary rays: the same hits.
    auto [it, first] = hits.emplace(kind == "primary_packet" || kind == "primary_eye" ? "primary" : kind, f[col["hits"]]);
    if (!first) {
      EXPECT_EQ(f[col["hits"]], it->second) << line;
    }
  }
  for (const char* tracer : {"kd_wald", "kd_mt", "embree"})
    for (const char* kind : {"primary", "gather"}) EXPECT_EQ((rows[std::string(tracer) + "/" + kind]), 2) << tracer << kind;
  // Packet rows for the tracers with a packet path only.
  EXPECT_EQ(rows["kd_wald/primary_packet"], 2);
  EXPECT_EQ(rows["kd_mt/primary_packet"], 2);
  EXPECT_EQ(rows["embree/primary_packet"], 0);
  EXPECT_EQ(rows["kd_wald/primary_eye"], 2);  // the tracers with eye windows
  EXPECT_EQ(rows["kd_mt/primary_eye"], 0);
  EXPECT_EQ(rows["embree/primary_eye"], 0);
}

}  // namespace
}  // namespace octgi
