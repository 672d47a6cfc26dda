// Bad scene and mesh input: each gives one line naming the file, the line and the field, and the
// tools exit non-zero without crashing.
#include <gtest/gtest.h>

#include <cstdlib>

#include "tests/test_util.h"
#include "tracer/core/error.h"
#include "tracer/scene/mesh_io.h"

namespace octgi {
namespace {

// Loads and returns the InputError message; fails the test if loading succeeds.
std::string load_error(const std::string& scene) {
  try {
    load_scene(scene);
  } catch (const InputError& e) {
    std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    return m;
  }
  ADD_FAILURE() << "no error for " << scene;
  return "";
}

const char* kCamera = R"([camera]
eye = [0.0, 0.0, 5.0]
look_at = [0.0, 0.0, 0.0]
fov = 40.0
resolution = [16, 16]
)";

std::string scene_with(const std::string& dir, const std::string& mesh_file, const std::string& extra = "") {
  return test::write_file(dir, "scene.toml", std::string(kCamera) + R"(
[[material]]
name = "white"
albedo = [0.5, 0.5, 0.5]
emission = [1.0, 1.0, 1.0]

[[mesh]]
file = ")" + mesh_file + "\"\nmaterial = \"white\"\n" + extra);
}

TEST(SceneInput, MissingMeshFileNamesTheFile) {
  std::string dir = test::temp_dir();
  std::string m = load_error(scene_with(dir, "nope.obj"));
  EXPECT_NE(m.find("nope.obj"), std::string::npos) << m;
  EXPECT_NE(m.find("cannot open"), std::string::npos) << m;
}

TEST(SceneInput, MissingSceneFileNamesTheFile) {
  std::string m = load_error("/nonexistent/dir/scene.toml");
  EXPECT_NE(m.find("/nonexistent/dir/scene.toml"), std::string::npos) << m;
}

TEST(SceneInput, MalformedObjLineNamesFileLineAndField) {
  std::string dir = test::temp_dir();
  test::write_file(dir, "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 zero\nf 1 2 3\n");
  std::string m = load_error(scene_with(dir, "bad.obj"));
  EXPECT_NE(m.find("bad.obj:3: v: not a number"), std::string::npos) << m;
}

TEST(SceneInput, ObjIndexOutOfRangeIsAnError) {
  std::string dir = test::temp_dir();
  test::write_file(dir, "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  std::string m = load_error(scene_with(dir, "bad.obj"));
  EXPECT_NE(m.find("bad.obj:4: f: vertex index 4 out of range"), std::string::npos) << m;
}

TEST(SceneInput, NanOrInfiniteCoordinateIsAnError) {
  std::string dir = test::temp_dir();
  test::write_file(dir, "nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
  test::write_file(dir, "inf.obj", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n");
  EXPECT_NE(load_error(scene_with(dir, "nan.obj")).find("nan.obj:2: v: NaN or infinite"), std::string::npos);
  EXPECT_NE(load_error(scene_with(dir, "inf.obj")).find("inf.obj:3: v: NaN or infinite"), std::string::npos);
}

TEST(SceneInput, MalformedPlyNamesTheElement) {
  std::string dir = test::temp_dir();
  test::write_file(dir, "bad.ply",
                   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                   "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  std::string m = load_error(scene_with(dir, "bad.ply"));
  EXPECT_NE(m.find("bad.ply"), std::string::npos) << m;
  EXPECT_NE(m.find("face #0"), std::string::npos) << m;
  EXPECT_NE(m.find("out of range"), std::string::npos) << m;
  test::write_file(dir, "nan.ply",
                   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                   "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n");
  EXPECT_NE(load_error(scene_with(dir, "nan.ply")).find("vertex #1: y is NaN or infinite"), std::string::npos);
}

TEST(SceneInput, BinaryPlyLoadsLikeAscii) {
  std::string dir = test::temp_dir();
  std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  bin.append(reinterpret_cast<const char*>(v), sizeof(v));
  unsigned char n = 3;
  int idx[3] = {0, 1, 2};
  bin.append(reinterpret_cast<const char*>(&n), 1);
  bin.append(reinterpret_cast<const char*>(idx), sizeof(idx));
  std::string path = test::write_file(dir, "tri.ply", bin);
  MeshData m = load_ply(path);
  ASSERT_EQ(m.triangles.size(), 1u);
  EXPECT_EQ(m.positions[1], vec3(1, 0, 0));
}

TEST(SceneInput, UnknownMaterialNamesTheUsemtlLine) {
  std::string dir = test::temp_dir();
  test::write_file(dir, "m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl nosuch\nf 1 2 3\n");
  std::string scene = test::write_file(dir, "scene.toml", std::string(kCamera) + "[[mesh]]\nfile = \"m.obj\"\n");
  std::string m = load_error(scene);
  EXPECT_NE(m.find("m.obj:4: usemtl: unknown material 'nosuch'"), std::string::npos) << m;
  std::string s2 = test::write_file(dir, "scene2.toml", std::string(kCamera) + "[[mesh]]\nfile = \"m.obj\"\nmaterial = \"ghost\"\n");
  EXPECT_NE(load_error(s2).find("scene2.toml:8: mesh.material: unknown material 'ghost'"), std::string::npos);
}

TEST(SceneInput, MissingMtlIsAWarningWhenTheSceneFileDefinesItsMaterials) {
  std::string dir = test::temp_dir();
  test::write_file(dir, "m.obj", "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n");
  // The scene file defines "red": the missing MTL does not matter, the scene loads.
  std::string ok = test::write_file(dir, "ok.toml", std::string(kCamera) +
                                                       "[[material]]\nname = \"red\"\nalbedo = [0.5, 0.1, 0.1]\n"
                                                       "emission = [1.0, 1.0, 1.0]\n[[mesh]]\nfile = \"m.obj\"\n");
  const Scene s = load_scene(ok);
  ASSERT_EQ(s.triangles.size(), 1u);
  EXPECT_FLOAT_EQ(s.material(0).albedo.r, 0.5f);
  // Nothing defines it: an error at the usemtl line that names the missing MTL.
  std::string bad = test::write_file(dir, "bad.toml", std::string(kCamera) + "[[mesh]]\nfile = \"m.obj\"\n");
  const std::string m = load_error(bad);
  EXPECT_NE(m.find("m.obj:5: usemtl: unknown material 'red'"), std::string::npos) << m;
  EXPECT_NE(m.find("gone.mtl"), std::string::npos) << m;
}

TEST(SceneInput, UnknownKeyNamesTheKeyAndLine) {
  std::string dir = test::temp_dir();
  test::write_file(dir, "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  std::string m = load_error(scene_with(dir, "t.obj", "colour = 3\n"));
  EXPECT_NE(m.find("scene.toml:15: mesh.colour: unknown key"), std::string::npos) << m;
}

TEST(SceneInput, AlbedoOutsideZeroOneIsAnError) {
  std::string dir = test::temp_dir();
  test::write_file(dir, "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  for (const char* albedo : {"[-0.1, 0.5, 0.5]", "[0.5, 1.2, 0.5]"}) {
    std::string scene = test::write_file(dir, "s.toml", std::string(kCamera) + "[[material]]\nname = \"w\"\nalbedo = " +
                                                            albedo + "\n[[mesh]]\nfile = \"t.obj\"\nmaterial = \"w\"\n");
    std::string m = load_error(scene);
    EXPECT_NE(m.find("s.toml:8: material.albedo: albedo must lie in [0, 1]"), std::string::npos) << m;
  }
  test::write_file(dir, "k.mtl", "newmtl w\nKd 1.5 0 0\n");
  test::write_file(dir, "k.obj", "mtllib k.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl w\nf 1 2 3\n");
  std::string scene = test::write_file(dir, "k.toml", std::string(kCamera) + "[[mesh]]\nfile = \"k.obj\"\n");
  EXPECT_NE(load_error(scene).find("k.mtl:2: Kd: albedo must lie in [0, 1]"), std::string::npos);
}

TEST(SceneInput, CameraWithZeroLengthDirectionIsAnError) {
  std::string dir = test::temp_dir();
  test::write_file(dir, "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  std::string scene = test::write_file(dir, "c.toml", "[camera]\neye = [1.0, 2.0, 3.0]\nlook_at = [1.0, 2.0, 3.0]\nfov = 40.0\n"
                                                      "[[material]]\nname = \"w\"\n[[mesh]]\nfile = \"t.obj\"\nmaterial = \"w\"\n");
  std::string m = load_error(scene);
  EXPECT_NE(m.find("c.toml:3: camera.look_at: equals camera.eye"), std::string::npos) << m;
}

TEST(SceneInput, MtlEmissionMakesAnAreaLight) {
  Scene s = load_scene(test::scene_path("cornell"));
  EXPECT_EQ(s.triangles.size(), 32u);
  EXPECT_EQ(s.emitters.size(), 2u);
  // Published light quad is 130 x 105 mm.
  EXPECT_NEAR(s.emitter_area_total, 130.0f * 105.0f, 1.0f);
  EXPECT_LT(s.normals[s.emitters[0]].y, -0.99f);  // emits downward
}

// The tools turn every input error into one line on stderr and a non-zero exit.
TEST(SceneInput, RenderToolExitsNonZeroWithOneLineOnBadInput) {
  std::string dir = test::temp_dir();
  test::write_file(dir, "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  std::string dark = test::write_file(dir, "dark.toml", std::string(kCamera) +
                                                           "[[material]]\nname = \"w\"\n[[mesh]]\nfile = \"t.obj\"\nmaterial = \"w\"\n");
  std::string render = std::string(OCTGI_BINARY_DIR) + "/render";
  for (const std::string& scene : {dark, dir + "/missing.toml"}) {
    std::string cmd = render + " " + scene + " --out " + dir + "/x.png 2>" + dir + "/err.txt";
    int rc = std::system(cmd.c_str());
    EXPECT_NE(rc, 0) << cmd;
    std::ifstream in(dir + "/err.txt");
    std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(std::count(all.begin(), all.end(), '\n'), 1) << all;
    EXPECT_NE(all.find(scene), std::string::npos) << all;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.png"));
}

}  // namespace
}  // namespace octgi
