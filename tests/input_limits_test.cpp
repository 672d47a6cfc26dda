// Numbers at the edges of what input may say (issue 16's defects, each pinned): NaN and huge
// values where an index, a count or a float is read, coordinates and light powers beyond what
// float arithmetic carries, sweeps too large to expand. Each is refused with one line naming the
// file and the field, before any cast or allocation, instead of crashing, spinning or writing NaN.
#include <gtest/gtest.h>

#include <chrono>
#include <functional>

#include "experiments/lib/config.h"
#include "tests/test_util.h"
#include "tracer/core/checked_number.h"
#include "tracer/core/error.h"
#include "tracer/scene/mesh_io.h"

namespace octgi {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    return m;
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

const std::string kPlyHeader = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";

TEST(InputLimits, NumberChecksRefuseNanInfinityFractionsAndOverflowWithoutCasting) {
  float f = 0;
  std::uint64_t i = 0;
  EXPECT_TRUE(to_float(3.5e38 / 2, f));
  EXPECT_FALSE(to_float(1e39, f));  // would narrow to inf
  EXPECT_FALSE(to_float(std::nan(""), f));
  EXPECT_TRUE(to_index(2.0, 3, i));
  EXPECT_EQ(i, 2u);
  EXPECT_FALSE(to_index(3.0, 3, i));
  EXPECT_FALSE(to_index(1.5, 3, i));
  EXPECT_FALSE(to_index(-1.0, 3, i));
  EXPECT_FALSE(to_index(std::nan(""), 3, i));
  EXPECT_FALSE(to_index(1e30, ~0ull, i));
  EXPECT_EQ(number_text(1e30), "1e+30");
  EXPECT_EQ(number_text(std::nan("")), "nan");
}

TEST(InputLimits, PlyNanOrHugeFaceIndexIsRefusedWithItsValue) {
  const std::string dir = test::temp_dir();
  const std::string faces = "element face 1\nproperty list uchar float vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
  for (const std::string idx : {"nan", "1e30", "inf", "1.5"}) {
    const std::string path = test::write_file(dir, "f.ply", kPlyHeader + faces + "3 0 1 " + idx + "\n");
    const std::string m = error_of([&] { load_ply(path); });
    EXPECT_NE(m.find("face #0: vertex index " + number_text(std::strtod(idx.c_str(), nullptr)) + " out of range"),
              std::string::npos) << m;
  }
}

TEST(InputLimits, PlyNanListCountIsRefused) {
  const std::string dir = test::temp_dir();
  const std::string path = test::write_file(dir, "c.ply", kPlyHeader +
      "element face 1\nproperty list float int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\nnan 0 1 2\n");
  const std::string m = error_of([&] { load_ply(path); });
  EXPECT_NE(m.find("face #0: bad list length nan"), std::string::npos) << m;
}

TEST(InputLimits, PlyElementWithoutPropertiesAndAHugeCountReadsNothing) {
  const std::string dir = test::temp_dir();
  const std::string path = test::write_file(dir, "e.ply",
      "ply\nformat ascii 1.0\nelement junk 9200000000000000000\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const auto t0 = std::chrono::steady_clock::now();
  const MeshData mesh = load_ply(path);  // spun for ever before: 9.2e18 iterations reading nothing
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  EXPECT_EQ(mesh.triangles.size(), 1u);
  EXPECT_EQ(mesh.positions[1], vec3(1, 0, 0));
}

TEST(InputLimits, PlyDoubleVertexBeyondFloatRangeIsRefused) {
  const std::string dir = test::temp_dir();
  const std::string path = test::write_file(dir, "d.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 1e39 0\n0 1 0\n3 0 1 2\n");
  const std::string m = error_of([&] { load_ply(path); });
  EXPECT_NE(m.find("vertex #1: y is NaN or infinite, or beyond float range (1e+39)"), std::string::npos) << m;
}

std::string box_scene(const std::string& dir, const std::string& emission, const std::string& scale = "1.0",
                      const std::string& extra = "") {
  test::write_file(dir, "q.obj", "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3\nf 1 3 4\n");
  return test::write_file(dir, "s.toml", "[camera]\neye = [0.0, 0.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\nfov = 40.0\n"
                                         "[[material]]\nname = \"l\"\nemission = " + emission +
                                         "\n[[mesh]]\nfile = \"q.obj\"\nmaterial = \"l\"\nscale = " + scale + "\n" + extra);
}

TEST(InputLimits, FiniteButHugeEmissionIsRefusedBeforeItOverflowsThePhotonPowers) {
  const std::string dir = test::temp_dir();
  // 1e37 W/m^2/sr over 4 m^2: 1.3e38 W, finite as a float but inf once summed or scaled.
  const std::string m = error_of([&] { load_scene(box_scene(dir, "[1e37, 1e37, 1e37]")); });
  EXPECT_NE(m.find("s.toml: light: total emitted power"), std::string::npos) << m;
  EXPECT_NO_THROW(load_scene(box_scene(dir, "[1e20, 1e20, 1e20]")));
}

TEST(InputLimits, LightsWithoutPowerAreRefusedNotSampledAsZeroOverZero) {
  const std::string dir = test::temp_dir();
  Scene s = load_scene(box_scene(dir, "[0.0, 0.0, 0.0]", "1.0", "[[point_light]]\nposition = [0.0, 0.0, 1.0]\nintensity = [0.0, 0.0, 0.0]\n"));
  const std::string m = error_of([&] { s.require_lights(); });
  EXPECT_NE(m.find("light: the scene's lights emit no power"), std::string::npos) << m;
}

TEST(InputLimits, CoordinatesBeyondTheSupportedRangeAreRefused) {
  const std::string dir = test::temp_dir();
  const std::string m = error_of([&] { load_scene(box_scene(dir, "[1.0, 1.0, 1.0]", "1e12")); });
  EXPECT_NE(m.find("s.toml: mesh: vertex or light coordinates reach 9.99999996e+11, beyond the supported coordinate range |x| <= 1e+09"), std::string::npos) << m;
  EXPECT_NO_THROW(load_scene(box_scene(dir, "[1e-9, 1e-9, 1e-9]", "1e8")));
  // The camera is named at its line, not reported as "up parallel" by an overflowed cross product.
  test::write_file(dir, "q.obj", "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nf 1 2 3\n");
  const std::string cam = test::write_file(dir, "c.toml", "[camera]\neye = [0.0, 0.0, 1e20]\nlook_at = [0.0, 0.0, 0.0]\n"
                                                         "fov = 40.0\n[[material]]\nname = \"w\"\n[[mesh]]\nfile = \"q.obj\"\nmaterial = \"w\"\n");
  const std::string mc = error_of([&] { load_scene(cam); });
  EXPECT_NE(mc.find("c.toml:2: camera.eye: beyond the supported coordinate range"), std::string::npos) << mc;
}

std::string config_with(const std::string& dir, const std::string& runs) {
  test::write_file(dir, "t.obj", "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nf 1 2 3\n");
  box_scene(dir, "[1.0, 1.0, 1.0]");
  return test::write_file(dir, "c.toml", "experiment = \"x\"\nscene = \"s.toml\"\nseed = 1\n[photons]\nemitted = 1000\n" + runs);
}

TEST(InputLimits, ASweepOfTooManyRunsIsRefusedBeforeItIsExpanded) {
  const std::string dir = test::temp_dir();
  // 10 axes of 8 values: 8^10 = 1.07e9 runs from a few hundred bytes.
  std::string list = "[1, 2, 3, 4, 5, 6, 7, 8]", params;
  for (const char* p : {"k", "depth", "adaptive_k", "a", "b", "c", "d", "e", "f", "g"})
    params += std::string(params.empty() ? "" : ", ") + p + " = " + list;
  const std::string cfg = config_with(dir, "[[run]]\nstore = \"octree_splat\"\nparams = { " + params + " }\n");
  const auto t0 = std::chrono::steady_clock::now();
  const std::string m = error_of([&] { load_config(cfg, {}); });
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  EXPECT_NE(m.find("c.toml:6: run: expands to 1.07374182e+09 runs"), std::string::npos) << m;
}

TEST(InputLimits, AMalformedSetValueNamesTheFlagAndKey) {
  const std::string dir = test::temp_dir();
  const std::string cfg = config_with(dir, "[[run]]\nstore = \"kd_knn\"\n");
  const std::string m = error_of([&] { load_config(cfg, {"render.spp=\"x"}); });
  EXPECT_NE(m.find("--set: render.spp: value '\"x' is neither a TOML value nor a bare word"), std::string::npos) << m;
}

}  // namespace
}  // namespace octgi
