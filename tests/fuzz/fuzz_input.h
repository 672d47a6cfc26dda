// Shared by the fuzz targets (libFuzzer's LLVMFuzzerTestOneInput, one per reader): the readers
// take paths, so an input becomes a file in a private temp folder; the only acceptable failure
// is InputError (one line naming file and field). Any other exception, a crash, a sanitizer
// report, a hang (> 5 s) or 2 GB of memory is a finding. The same targets run without libFuzzer
// over their corpus as CTest cases (replay_main.cpp), so every regression input stays pinned.
#pragma once
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "tracer/core/error.h"

namespace octgi::fuzz {

// A folder for this process's files (removed at exit by the OS's temp cleaning, small).
inline const std::string& work_dir() {
  static const std::string dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("octgi_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d.string();
  }();
  return dir;
}

inline std::string write(const std::string& name, std::string_view bytes) {
  const std::string path = work_dir() + "/" + name;
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

// What the replay expects of the current input, from its file name: valid_* must load,
// regress_* must be refused with an InputError; libFuzzer's inputs may do either.
enum class Expect { either, loads, refused };
inline Expect expectation = Expect::either;

// Runs f; InputError is the reader doing its job; anything else aborts (a finding), as does an
// outcome the replay's expectation rules out.
template <class F>
int run_expecting_input_errors(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    if (expectation == Expect::loads) {
      std::fprintf(stderr, "fuzz: a valid input was refused: %s\n", e.what());
      std::abort();
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: not an InputError: %s\n", e.what());
    std::abort();
  }
  if (expectation == Expect::refused) {
    std::fprintf(stderr, "fuzz: a regression input loaded without an error\n");
    std::abort();
  }
  return 0;
}

// Splits data at the first occurrence of sep: [head, tail).
inline std::pair<std::string_view, std::string_view> split(std::string_view data, std::string_view sep) {
  const auto at = data.find(sep);
  if (at == std::string_view::npos) return {data, {}};
  return {data.substr(0, at), data.substr(at + sep.size())};
}

}  // namespace octgi::fuzz
