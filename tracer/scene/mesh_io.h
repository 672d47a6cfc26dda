// Mesh readers: Wavefront OBJ (+ MTL Kd/Ke), PLY (ascii, binary little/big endian) and glTF 2.0
// (gltf_import.cpp, through tinygltf).
// Polygons are fan-triangulated. Every error names the file, the line (or element) and the
// field, and throws InputError; NaN or infinite coordinates and out-of-range indices are errors.
// Cost: one pass over the file, O(size).
#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "tracer/core/math.h"

namespace octgi {

struct MtlMaterial {
  Rgb kd{0.8f};
  Rgb ke{0.0f};
  long line = 0;  // where it was defined, for error messages
};

struct MeshData {
  std::vector<vec3> positions;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<int> triangle_group;           // index into group_material, -1 for none
  std::vector<std::string> group_material;   // names from usemtl, in first-use order
  std::vector<long> group_line;              // line of the first usemtl of each name
  std::map<std::string, MtlMaterial> mtl;    // materials from mtllib files
  std::string mtl_file;                      // last mtllib path, for messages
  std::vector<std::string> missing_mtl;      // mtllib files that do not exist
};

MeshData load_obj(const std::string& path);
MeshData load_ply(const std::string& path);
MeshData load_gltf(const std::string& path);  // .gltf / .glb (gltf_import.cpp)
// Dispatch on the extension (.obj, .ply, .gltf, .glb); anything else is an InputError.
MeshData load_mesh(const std::string& path);
std::map<std::string, MtlMaterial> load_mtl(const std::string& path);

}  // namespace octgi
