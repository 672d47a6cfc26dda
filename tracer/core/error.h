// InputError: the one exception type for bad user input (scene, mesh, config).
// Its message is always one line, "file:line: field: what is wrong", so a tool can print it and
// exit non-zero; nothing in the hot paths throws.
#pragma once
#include <cstdio>
#include <stdexcept>
#include <string>

namespace octgi {

class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, long line, const std::string& field, const std::string& what)
      : std::runtime_error(format(file, line, field, what)) {}

 private:
  static std::string format(const std::string& file, long line, const std::string& field,
                            const std::string& what) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    if (!field.empty()) s += ": " + field;
    s += ": " + what;
    for (char& c : s)
      if (c == '\n' || c == '\r') c = ' ';
    return s;
  }
};

// Input that loads but carries what the harness does not model: one line on stderr, the run goes on.
inline void input_warning(const std::string& file, const std::string& what) {
  std::fprintf(stderr, "warning: %s: %s\n", file.c_str(), what.c_str());
}

}  // namespace octgi
