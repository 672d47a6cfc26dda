// Fuzz target: the experiment config reader with --set overrides: the input is the config's
// TOML, then each "\n#%SET " starts one --set value. The config may name scene.toml (a valid
// one-triangle scene). Expansion, store parameter checks and the run limit all run.
#include <vector>

#include "experiments/lib/config.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool scene = [] {
    octgi::fuzz::write("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    octgi::fuzz::write("scene.toml", "[camera]\neye = [0.0, 0.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\nfov = 40.0\n"
                                     "[[material]]\nname = \"l\"\nemission = [1.0, 1.0, 1.0]\n"
                                     "[[mesh]]\nfile = \"tri.obj\"\nmaterial = \"l\"\n");
    return true;
  }();
  (void)scene;
  auto [text, rest] = octgi::fuzz::split({reinterpret_cast<const char*>(data), size}, "\n#%SET ");
  std::vector<std::string> sets;
  while (!rest.empty()) {
    auto [one, more] = octgi::fuzz::split(rest, "\n#%SET ");
    sets.emplace_back(one);
    rest = more;
  }
  const std::string path = octgi::fuzz::write("config.toml", text);
  return octgi::fuzz::run_expecting_input_errors([&] { octgi::load_config(path, sets); });
}
