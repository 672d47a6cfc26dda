// Shared command-line rules; see command_line.h.
#include "experiments/lib/command_line.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>

namespace octgi {

CLI::Validator integer_in(long long lo, long long hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        errno = 0;
        char* end = nullptr;
        const long long v = std::strtoll(text.c_str(), &end, 10);
        if (text.empty() || *end != '\0' || errno == ERANGE || v < lo || v > hi)
          return "expected an integer in " + range + ", got '" + text + "'";
        return "";
      },
      "INT in " + range);
}

int parse_command_line(CLI::App& app, const std::vector<std::string>& args) {
  std::vector<std::string> argv_text{app.get_name()};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());  // messages list arguments in their order
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::fputs(app.help("", CLI::AppFormatMode::All).c_str(), stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "%s: %s (see %s --help)\n", app.get_name().c_str(), what.c_str(), app.get_name().c_str());
    return 2;
  }
  return -1;
}

int parse_command_line(CLI::App& app, int argc, char** argv) {
  return parse_command_line(app, std::vector<std::string>(argv + 1, argv + argc));
}

std::vector<char*> take_benchmark_flags(int argc, char** argv, std::vector<std::string>& ours) {
  std::vector<char*> bench{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--benchmark_", 0) == 0) bench.push_back(argv[i]);
    else ours.push_back(a);
  }
  return bench;
}

}  // namespace octgi
