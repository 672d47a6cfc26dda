// Fuzz target: the OBJ reader with its MTL: the input is OBJ text, then optionally "\n#%MTL\n"
// and the text of in.mtl (an OBJ line "mtllib in.mtl" reaches it).
#include "tests/fuzz/fuzz_input.h"
#include "tracer/scene/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto [obj, mtl] = octgi::fuzz::split({reinterpret_cast<const char*>(data), size}, "\n#%MTL\n");
  octgi::fuzz::write("in.mtl", mtl);
  const std::string path = octgi::fuzz::write("in.obj", obj);
  return octgi::fuzz::run_expecting_input_errors([&] { octgi::load_obj(path); });
}
