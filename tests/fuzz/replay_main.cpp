// Without libFuzzer (GCC builds, CTest): runs a fuzz target once on every file under the
// folders given, so each corpus input, the regression inputs included, is a test. Exit 0 when
// every input returned (a finding aborts, as under libFuzzer). valid_* files must load and
// regress_* files must be refused with an InputError (fuzz_input.h).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  std::size_t inputs = 0;
  for (int i = 1; i < argc; ++i) {
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::recursive_directory_iterator(argv[i]))
      if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      std::ifstream in(f, std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      const std::string name = f.filename().string();
      octgi::fuzz::expectation = name.rfind("valid_", 0) == 0     ? octgi::fuzz::Expect::loads
                                 : name.rfind("regress_", 0) == 0 ? octgi::fuzz::Expect::refused
                                                                  : octgi::fuzz::Expect::either;
      std::fprintf(stderr, "%s\n", f.string().c_str());
      LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      ++inputs;
    }
  }
  std::printf("replayed %zu inputs\n", inputs);
  return inputs > 0 ? 0 : 1;
}
