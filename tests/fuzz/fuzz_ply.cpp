// Fuzz target: the PLY reader (ascii and binary headers, lists, NaN and huge counts/indices).
#include "tests/fuzz/fuzz_input.h"
#include "tracer/scene/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = octgi::fuzz::write("in.ply", {reinterpret_cast<const char*>(data), size});
  return octgi::fuzz::run_expecting_input_errors([&] { octgi::load_ply(path); });
}
