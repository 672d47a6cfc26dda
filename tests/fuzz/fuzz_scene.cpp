// Fuzz target: the TOML scene loader (camera, materials, meshes with transforms, point lights,
// the limits of checked_number.h, the lights check). Meshes the input may name: tri.obj (one
// triangle, usemtl white, mtllib tri.mtl) and tri.ply.
#include "tests/fuzz/fuzz_input.h"
#include "tracer/scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool meshes = [] {
    octgi::fuzz::write("tri.mtl", "newmtl white\nKd 0.5 0.5 0.5\nKe 1 1 1\n");
    octgi::fuzz::write("tri.obj", "mtllib tri.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl white\nf 1 2 3\n");
    octgi::fuzz::write("tri.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                  "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                                  "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    return true;
  }();
  (void)meshes;
  const std::string path = octgi::fuzz::write("scene.toml", {reinterpret_cast<const char*>(data), size});
  return octgi::fuzz::run_expecting_input_errors([&] {
    octgi::Scene s = octgi::load_scene(path);
    s.require_lights();
  });
}
