// octgi_diff: the experiments' error metrics between two EXR files, a false-colour map, exit 2
// when the sizes differ; and the map itself on pixels of known error.
#include <gtest/gtest.h>

#include "experiments/lib/metrics.h"
#include "experiments/render/image_io.h"
#include "tests/test_util.h"

namespace octgi {
namespace {

Image constant(int w, int h, Rgb c) {
  Image img(w, h);
  for (Rgb& p : img.pixels) p = c;
  return img;
}

TEST(OctgiDiff, PrintsTheExperimentsRelMseAndWritesTheMap) {
  const std::string dir = test::temp_dir();
  write_exr(constant(8, 4, Rgb(0.55f)), dir + "/a.exr");
  write_exr(constant(8, 4, Rgb(0.5f)), dir + "/b.exr");
  const test::ToolResult r = test::run_tool("octgi_diff", dir + "/a.exr " + dir + "/b.exr --map " + dir + "/map.png", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  // x = 1.1 r: each term (0.1 r)^2 / (r^2 + 0.01 r^2) = 0.01 / 1.01 (metrics_test's closed form).
  const double relmse = std::stod(r.out.substr(r.out.find("relmse ") + 7));
  EXPECT_NEAR(relmse, 0.01 / 1.01, 1e-6) << r.out;
  EXPECT_NE(r.out.find("bias +0.1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pixels 32 (masked 0)"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(dir + "/map.png"));
}

TEST(OctgiDiff, DifferentSizesExitTwoAndAMissingFileOne) {
  const std::string dir = test::temp_dir();
  write_exr(constant(8, 4, Rgb(0.5f)), dir + "/a.exr");
  write_exr(constant(4, 8, Rgb(0.5f)), dir + "/b.exr");
  const test::ToolResult sizes = test::run_tool("octgi_diff", dir + "/a.exr " + dir + "/b.exr", dir);
  EXPECT_EQ(sizes.code, 2);
  EXPECT_NE(sizes.err.find("sizes differ: " + dir + "/a.exr is 8x4"), std::string::npos) << sizes.err;
  const test::ToolResult missing = test::run_tool("octgi_diff", dir + "/a.exr " + dir + "/none.exr", dir);
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("none.exr: file: cannot open"), std::string::npos) << missing.err;
}

TEST(OctgiDiff, MaskEmittersLeavesOutTheLightsPixels) {
  const std::string dir = test::temp_dir();
  // The Cornell box from its camera at 32x32: its light covers a few pixels at the top.
  Image ref = constant(32, 32, Rgb(0.5f)), img = ref;
  img.pixels[0] = Rgb(5.0f);  // a corner pixel, not the light: counted either way
  write_exr(img, dir + "/a.exr");
  write_exr(ref, dir + "/b.exr");
  const test::ToolResult r = test::run_tool("octgi_diff", dir + "/a.exr " + dir + "/b.exr --mask-emitters " +
                                                              test::scene_path("cornell"), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::size_t masked = std::stoul(r.out.substr(r.out.find("(masked ") + 8));
  EXPECT_GT(masked, 0u) << r.out;
  EXPECT_LT(masked, 40u) << r.out;
}

TEST(OctgiDiff, ErrorMapIsBlackWithoutErrorWhiteAtRelMseOneAndGreyWhereMasked) {
  Image ref = constant(3, 1, Rgb(1.0f)), img = ref;
  img.pixels[1] = Rgb(3.0f);  // term (2^2) / (1 + 0.01) > 1: white
  const Image map = error_map(img, ref, {0, 0, 1});
  EXPECT_EQ(map.pixels[0], Rgb(0.0f));
  EXPECT_EQ(map.pixels[1], Rgb(1.0f));
  EXPECT_NEAR(map.pixels[2].r, 0.214f, 1e-3);  // sRGB 0.5 as a linear value
}

}  // namespace
}  // namespace octgi
