// Every tool's command line, through CLI11 (Debian libcli11-dev), with one set of rules:
// --help prints usage on stdout and exits 0 before any work; an unknown flag, a malformed or
// out-of-range number, a missing argument is refused with one line on stderr and exit 2.
// Numbers are read as signed 64-bit and range-checked before they narrow (CLI11 reads "-5"
// into an unsigned as 18446744073709551611), so counts use long long plus a CLI::Range.
// Google Benchmark's own --benchmark_* flags are set aside for benchmark::Initialize.
#pragma once
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace octgi {

inline constexpr long long kMaxThreadsFlag = 1024;  // 0 means all cores

// An integer in [lo, hi], written as one (no "1e3", "5.5", "abc", no trailing text), checked
// before it is stored: "expected an integer in [lo, hi], got 'x'".
CLI::Validator integer_in(long long lo, long long hi);

// Parses args (argv[0] excluded); returns -1 to go on, else the exit code to return:
// 0 after --help (usage printed), 2 after an error (its one line printed as "TOOL: ...").
int parse_command_line(CLI::App& app, const std::vector<std::string>& args);
int parse_command_line(CLI::App& app, int argc, char** argv);

// Splits argv into Google Benchmark's flags (argv[0] first, then every --benchmark_*), returned,
// and the rest (argv[0] excluded), stored in `ours`.
std::vector<char*> take_benchmark_flags(int argc, char** argv, std::vector<std::string>& ours);

}  // namespace octgi
