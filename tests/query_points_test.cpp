// Recorded query point files round-trip exactly, and damaged files are refused with a message.
#include <gtest/gtest.h>

#include <cstring>

#include "experiments/lib/query_points.h"
#include "tests/test_util.h"
#include "tracer/core/error.h"

namespace octgi {
namespace {

TEST(QueryPoints, FileRoundTripsExactlyAndTruncationIsRefused) {
  std::string dir = test::temp_dir();
  std::vector<QueryPoint> pts;
  for (int i = 0; i < 1000; ++i) pts.push_back({vec3(i, -i * 0.5f, 1e-7f * i), glm::normalize(vec3(1, i, 2))});
  write_query_points(dir + "/q.bin", pts);
  auto back = read_query_points(dir + "/q.bin");
  ASSERT_EQ(back.size(), pts.size());
  EXPECT_EQ(0, std::memcmp(back.data(), pts.data(), pts.size() * sizeof(QueryPoint)));
  std::filesystem::resize_file(dir + "/q.bin", 16 + 10 * sizeof(QueryPoint) + 3);
  try {
    read_query_points(dir + "/q.bin");
    ADD_FAILURE() << "truncated file accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("q.bin: count:"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_query_points(dir + "/missing.bin"), InputError);
}

}  // namespace
}  // namespace octgi
