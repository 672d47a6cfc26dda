// References cannot be stale: the cache key follows every change to what is rendered (a mesh
// file's geometry, an MTL's emission) and nothing else (a comment), a cached file is reused only
// when its header carries the key, and a copied scene with a brighter light gets a reference of
// its own. Reference noise from two halves has the closed form of reference_cache.h.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "experiments/lib/reference_cache.h"
#include "tests/test_util.h"

namespace octgi {
namespace {

namespace fs = std::filesystem;

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A copy of the Cornell box (scene file, OBJ, MTL) in dir, with one text replacement applied to
// the file named `edit` (empty: none).
std::string copy_cornell(const std::string& dir, const std::string& edit = "", const std::string& from = "",
                         const std::string& to = "") {
  const std::string src = std::string(OCTGI_SOURCE_DIR) + "/experiments/scenes/";
  fs::create_directories(dir);
  for (const char* f : {"cornell.toml", "cornell.obj", "cornell.mtl"}) {
    std::string text = read_text(src + f);
    if (edit == f) {
      const auto at = text.find(from);
      EXPECT_NE(at, std::string::npos) << from;
      text.replace(at, from.size(), to);
    }
    test::write_file(dir, f, text);
  }
  return dir + "/cornell.toml";
}

std::string key_of(const std::string& scene_path) {
  return reference_key(load_scene(scene_path), ReferenceSpec{64, 64, 16, 1});
}

TEST(ReferenceCache, KeyFollowsWhatIsRenderedAndNothingElse) {
  const std::string base = test::temp_dir();
  const std::string k0 = key_of(copy_cornell(base + "/a"));
  EXPECT_EQ(k0, key_of(copy_cornell(base + "/b")));  // same content elsewhere: same key
  EXPECT_EQ(k0, key_of(copy_cornell(base + "/c", "cornell.obj", "# The original", "# A comment, the original")));
  EXPECT_NE(k0, key_of(copy_cornell(base + "/d", "cornell.mtl", "Ke 17 12 4", "Ke 170 120 40")));  // brighter light
  EXPECT_NE(k0, key_of(copy_cornell(base + "/e", "cornell.mtl", "Kd 0.725 0.71 0.68", "Kd 0.5 0.71 0.68")));
  EXPECT_NE(k0, key_of(copy_cornell(base + "/f", "cornell.toml", "fov = 39.3077", "fov = 40")));
  Scene moved = load_scene(copy_cornell(base + "/g"));
  moved.triangles[3].v0.x += 1.0f;  // one vertex of the mesh
  EXPECT_NE(k0, reference_key(moved, ReferenceSpec{64, 64, 16, 1}));
  const Scene s = load_scene(base + "/a/cornell.toml");
  EXPECT_NE(k0, reference_key(s, ReferenceSpec{64, 64, 32, 1}));
  EXPECT_NE(k0, reference_key(s, ReferenceSpec{64, 64, 16, 2}));
  EXPECT_NE(k0, reference_key(s, ReferenceSpec{32, 64, 16, 1}));
}

TEST(ReferenceCache, FileWithAnotherKeyInItsHeaderIsNotReused) {
  const std::string dir = test::temp_dir();
  Reference r;
  r.image = Image(4, 4);
  r.key = "00000000deadbeef";
  r.path = dir + "/x.exr";
  r.noise = 0.25;
  write_cached_reference(r);
  Reference got;
  EXPECT_TRUE(read_cached_reference(r.path, "00000000deadbeef", got));
  EXPECT_EQ(got.noise, 0.25);
  EXPECT_FALSE(read_cached_reference(r.path, "00000000cafef00d", got));
  Image plain(4, 4);
  write_exr(plain, dir + "/plain.exr");  // no key at all (a reference from before keys)
  EXPECT_FALSE(read_cached_reference(dir + "/plain.exr", "00000000deadbeef", got));
}

TEST(ReferenceCache, TwoHalfNoiseHasTheClosedForm) {
  // Halves r + d and r - d of equal weight: the mean's variance per sample is (2d)^2 / 4 = d^2,
  // so the noise is d^2 / (r^2 + 0.01 r^2) for a constant r.
  Image a(8, 8), b(8, 8);
  for (std::size_t i = 0; i < a.pixels.size(); ++i) a.pixels[i] = Rgb(1.1f), b.pixels[i] = Rgb(0.9f);
  EXPECT_NEAR(combine_halves(a, 8, b, 8, {}).noise, 0.01 / 1.01, 1e-6);
  EXPECT_EQ(combine_halves(a, 8, a, 8, {}).noise, 0.0);
}

TEST(ReferenceCache, CopiedSceneWithABrighterLightGetsANewReference) {
  const std::string dir = test::temp_dir();
  auto config = [&](const std::string& scene) {
    return test::write_file(dir, "c.toml",
                            "experiment = \"t\"\nscene = \"" + scene +
                                "\"\nseed = 3\n[photons]\nemitted = 20000\n[render]\nmode = \"direct_visualization\"\n"
                                "width = 16\nheight = 16\n[reference]\nspp = 16\n[[run]]\nstore = \"kd_knn\"\n");
  };
  // Both copies are called cornell.toml: the stem alone would share one cached reference.
  ASSERT_EQ(test::run_tool("run_experiment", config(copy_cornell(dir + "/dim")) + " --out " + dir + "/dim_out", dir).code, 0);
  ASSERT_EQ(test::run_tool("run_experiment",
                           config(copy_cornell(dir + "/bright", "cornell.mtl", "Ke 17 12 4", "Ke 170 120 40")) +
                               " --out " + dir + "/bright_out",
                           dir)
                .code,
            0);
  const auto dim = test::read_csv(dir + "/dim_out/runs.csv"), bright = test::read_csv(dir + "/bright_out/runs.csv");
  const int key = test::column(dim[0], "reference_key"), relmse = test::column(dim[0], "relmse"),
            noise = test::column(dim[0], "reference_noise");
  ASSERT_GE(key, 0);
  EXPECT_NE(dim[1][key], bright[1][key]);
  std::size_t references = 0;
  for (const auto& e : fs::directory_iterator(dir))
    references += e.path().extension() == ".exr";
  EXPECT_EQ(references, 2u);
  // The bright run is compared with its own reference: the same relative error, not the
  // factor-of-ten miss a reused dim reference would give.
  EXPECT_NEAR(std::stod(bright[1][relmse]), std::stod(dim[1][relmse]), 0.5 * std::stod(dim[1][relmse]));
  EXPECT_GT(std::stod(dim[1][noise]), 0.0);
}

}  // namespace
}  // namespace octgi
