// glTF 2.0 import (tracer/scene/gltf_import.cpp): node transforms reach the world positions,
// materials map as documented, and malformed files (index out of range, missing buffer,
// infinite values, recursive nodes, accessors past their buffer) are refused with one line that
// names the file and the glTF field. Files are written by the tests (a .gltf plus its .bin), and
// the malformed samples of Debian's assimp-testmodels are read where scripts/setup installed them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "tests/test_util.h"
#include "tracer/core/error.h"
#include "tracer/scene/mesh_io.h"

namespace octgi {
namespace {

// One triangle (3 float positions, then 3 uint16 indices) in tri.bin; positions may be altered.
std::string write_bin(const std::string& dir, const float (&pos)[9], const std::uint16_t (&idx)[3]) {
  std::string bytes(36 + 6, '\0');
  std::memcpy(bytes.data(), pos, 36);
  std::memcpy(bytes.data() + 36, idx, 6);
  return test::write_file(dir, "tri.bin", bytes);
}

const float kTriangle[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
const std::uint16_t kIndices[3] = {0, 1, 2};

// A glTF whose buffer is tri.bin; `nodes` and `materials` are JSON arrays, `scene_nodes` the
// scene's root list, `extra_accessor` replaces the indices accessor when given.
std::string gltf_text(const std::string& nodes, const std::string& materials, const std::string& scene_nodes = "[0]",
                      const std::string& index_accessor = R"({"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"})",
                      const std::string& uri = "tri.bin") {
  return R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": )" + scene_nodes + R"(}],
  "nodes": )" + nodes + R"(,
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
  "materials": )" + materials + R"(,
  "buffers": [{"uri": ")" + uri + R"(", "byteLength": 42}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}, )" + index_accessor + R"(]})";
}

const char* kWhite = R"([{"name": "white", "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.25, 1.0, 1.0], "metallicFactor": 0.0}}])";

std::string load_error(const std::string& path) {
  try {
    load_mesh(path);
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_NE(m.find(path), std::string::npos) << m;
    return m;
  }
  ADD_FAILURE() << "no error for " << path;
  return "";
}

TEST(GltfImport, NodeHierarchyTransformsReachTheWorldPositions) {
  const std::string dir = test::temp_dir();
  write_bin(dir, kTriangle, kIndices);
  // Root: translate (1, 2, 3) and scale 2; child: rotate 90 degrees about z (quaternion x y z w).
  const std::string nodes = R"([{"translation": [1, 2, 3], "scale": [2, 2, 2], "children": [1]},
                                {"rotation": [0, 0, 0.7071067811865476, 0.7071067811865476], "mesh": 0}])";
  const MeshData m = load_mesh(test::write_file(dir, "h.gltf", gltf_text(nodes, kWhite)));
  ASSERT_EQ(m.triangles.size(), 1u);
  // Vertex (1, 0, 0): rotated to (0, 1, 0), scaled to (0, 2, 0), moved to (1, 4, 3).
  const vec3 v1 = m.positions[m.triangles[0][1]];
  EXPECT_NEAR(v1.x, 1.0f, 1e-5f);
  EXPECT_NEAR(v1.y, 4.0f, 1e-5f);
  EXPECT_NEAR(v1.z, 3.0f, 1e-5f);
  const vec3 v2 = m.positions[m.triangles[0][2]];  // (0, 1, 0) -> (-1, 0, 0) -> (-2, 0, 0) -> (-1, 2, 3)
  EXPECT_NEAR(v2.x, -1.0f, 1e-5f);
  EXPECT_NEAR(v2.y, 2.0f, 1e-5f);
}

TEST(GltfImport, MirroringTransformKeepsTheFrontSide) {
  const std::string dir = test::temp_dir();
  write_bin(dir, kTriangle, kIndices);
  const MeshData plain = load_mesh(test::write_file(dir, "a.gltf", gltf_text(R"([{"mesh": 0}])", kWhite)));
  const MeshData mirror = load_mesh(test::write_file(dir, "b.gltf", gltf_text(R"([{"mesh": 0, "scale": [-1, 1, 1]}])", kWhite)));
  auto normal = [](const MeshData& m) {
    const auto& t = m.triangles[0];
    return glm::cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]);
  };
  EXPECT_GT(normal(plain).z, 0.0f);
  EXPECT_GT(normal(mirror).z, 0.0f);  // the mirror flips x; the winding swap keeps the normal at +z
}

TEST(GltfImport, MaterialsMapBaseColourAndEmissionTimesStrength) {
  const std::string dir = test::temp_dir();
  write_bin(dir, kTriangle, kIndices);
  const std::string mats = R"([{"name": "lamp", "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.25, 1.0, 1.0]},
      "emissiveFactor": [1.0, 0.5, 0.25], "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4.0}}}])";
  const MeshData m = load_mesh(test::write_file(dir, "m.gltf", gltf_text(R"([{"mesh": 0}])", mats)));
  ASSERT_EQ(m.group_material.size(), 1u);
  const MtlMaterial& lamp = m.mtl.at(m.group_material[0]);
  EXPECT_EQ(m.group_material[0], "lamp");
  EXPECT_FLOAT_EQ(lamp.kd.g, 0.25f);
  EXPECT_FLOAT_EQ(lamp.ke.r, 4.0f);
  EXPECT_FLOAT_EQ(lamp.ke.b, 1.0f);
  // A primitive without material: albedo 0.8, not glTF's perfect-reflector default.
  std::string text = gltf_text(R"([{"mesh": 0}])", "[]");
  text.replace(text.find(R"(, "material": 0)"), 15, "");
  const MeshData d = load_mesh(test::write_file(dir, "d.gltf", text));
  EXPECT_FLOAT_EQ(d.mtl.at(d.group_material[0]).kd.r, 0.8f);
}

TEST(GltfImport, SceneFileLoadsAGltfMeshWithItsMaterials) {
  const std::string dir = test::temp_dir();
  write_bin(dir, kTriangle, kIndices);
  const std::string mats = R"([{"name": "lamp", "emissiveFactor": [1.0, 1.0, 1.0]}])";
  test::write_file(dir, "m.gltf", gltf_text(R"([{"mesh": 0, "translation": [0, 0, -1]}])", mats));
  const std::string scene = test::write_file(dir, "s.toml", R"([camera]
eye = [0.0, 0.0, 5.0]
look_at = [0.0, 0.0, 0.0]
fov = 40.0
[[mesh]]
file = "m.gltf"
)");
  const Scene s = load_scene(scene);
  ASSERT_EQ(s.triangles.size(), 1u);
  EXPECT_TRUE(s.material(0).emissive());
}

TEST(GltfImport, ClashingMaterialNamesGetUniqueNames) {
  const std::string dir = test::temp_dir();
  write_bin(dir, kTriangle, kIndices);
  // Material 2 is called "a" like material 1, and "a#2" is taken by material 0.
  std::string text = gltf_text(R"([{"mesh": 0}])", R"([{"name": "a#2"}, {"name": "a"}, {"name": "a"}])");
  text.replace(text.find(R"({"attributes": {"POSITION": 0}, "indices": 1, "material": 0})"), 60,
               R"({"attributes": {"POSITION": 0}, "indices": 1, "material": 0}, )"
               R"({"attributes": {"POSITION": 0}, "indices": 1, "material": 1}, )"
               R"({"attributes": {"POSITION": 0}, "indices": 1, "material": 2})");
  const MeshData m = load_mesh(test::write_file(dir, "c.gltf", text));
  ASSERT_EQ(m.group_material.size(), 3u);
  EXPECT_EQ(m.group_material[0], "a#2");
  EXPECT_EQ(m.group_material[1], "a");
  EXPECT_EQ(m.group_material[2], "a#2.1");
}

TEST(GltfImport, IndexOutOfRangeNamesTheAccessor) {
  const std::string dir = test::temp_dir();
  const std::uint16_t bad[3] = {0, 1, 7};
  write_bin(dir, kTriangle, bad);
  const std::string e = load_error(test::write_file(dir, "i.gltf", gltf_text(R"([{"mesh": 0}])", kWhite)));
  EXPECT_NE(e.find("accessors[1]"), std::string::npos) << e;
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
}

TEST(GltfImport, MissingBufferFileIsOneLine) {
  const std::string dir = test::temp_dir();
  const std::string e = load_error(
      test::write_file(dir, "b.gltf", gltf_text(R"([{"mesh": 0}])", kWhite, "[0]",
                                                R"({"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"})", "gone.bin")));
  EXPECT_NE(e.find("gone.bin"), std::string::npos) << e;
}

TEST(GltfImport, InfinitePositionOrTransformIsRefused) {
  const std::string dir = test::temp_dir();
  float pos[9];
  std::memcpy(pos, kTriangle, sizeof pos);
  pos[4] = INFINITY;
  write_bin(dir, pos, kIndices);
  EXPECT_NE(load_error(test::write_file(dir, "p.gltf", gltf_text(R"([{"mesh": 0}])", kWhite))).find("NaN or infinite"),
            std::string::npos);
  write_bin(dir, kTriangle, kIndices);
  // A finite transform that overflows float in world space is refused the same way.
  EXPECT_NE(load_error(test::write_file(dir, "s.gltf", gltf_text(R"([{"mesh": 0, "scale": [1e300, 1, 1]}])", kWhite)))
                .find("NaN or infinite"),
            std::string::npos);
}

TEST(GltfImport, RecursiveNodesAreRefused) {
  const std::string dir = test::temp_dir();
  write_bin(dir, kTriangle, kIndices);
  const std::string e = load_error(test::write_file(dir, "r.gltf", gltf_text(R"([{"mesh": 0, "children": [1]}, {"children": [0]}])", kWhite)));
  EXPECT_NE(e.find("reached twice"), std::string::npos) << e;
}

TEST(GltfImport, AccessorPastItsBufferViewIsRefused) {
  const std::string dir = test::temp_dir();
  write_bin(dir, kTriangle, kIndices);
  const std::string e = load_error(test::write_file(
      dir, "a.gltf", gltf_text(R"([{"mesh": 0}])", kWhite, "[0]",
                               R"({"bufferView": 1, "componentType": 5123, "count": 300000000, "type": "SCALAR"})")));
  EXPECT_NE(e.find("accessors[1]"), std::string::npos) << e;
}

// Debian's assimp-testmodels ship malformed glTF samples; every one is refused with one line.
TEST(GltfImport, MalformedSamplesFromAssimpTestModelsAreRefused) {
  const std::string root = "/usr/share/assimp/models/glTF2/";
  if (!std::filesystem::exists(root)) GTEST_SKIP() << "assimp-testmodels not installed (scripts/setup installs it)";
  for (const char* f : {"IndexOutOfRange/IndexOutOfRange.gltf", "IndexOutOfRange/AllIndicesOutOfRange.gltf",
                        "MissingBin/BoxTextured.gltf", "RecursiveNodes/RecursiveNodes.gltf",
                        "BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb"})
    load_error(root + f);
}

// 2CylinderEngine.glb: 121496 triangles over its node instances, the count Debian's assimp 5.2
// also gives (its 75730 unique faces, summed over the nodes that instance them).
TEST(GltfImport, EngineSampleLoadsEveryTriangle) {
  const std::string path = "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "assimp-testmodels not installed (scripts/setup installs it)";
  const MeshData m = load_mesh(path);
  EXPECT_EQ(m.triangles.size(), 121496u);
  for (const vec3& p : m.positions) ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
}

}  // namespace
}  // namespace octgi
