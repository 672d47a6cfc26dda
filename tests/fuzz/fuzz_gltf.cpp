// Fuzz target: the glTF 2.0 importer (tinygltf plus our checks): binary .glb when the input
// starts with the "glTF" magic, else JSON .gltf (buffers may be data: URIs).
#include "tests/fuzz/fuzz_input.h"
#include "tracer/scene/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const std::string path = octgi::fuzz::write(bytes.substr(0, 4) == "glTF" ? "in.glb" : "in.gltf", bytes);
  return octgi::fuzz::run_expecting_input_errors([&] { octgi::load_gltf(path); });
}
