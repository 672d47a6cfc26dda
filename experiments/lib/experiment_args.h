// run_experiment's command line (CLI11, the rules of command_line.h): CONFIG, --set (config
// values and run overrides, experiments/lib/config.h), --out, --threads, --quick, --shard I/N,
// --dry-run, and the answers that need no config: --help, --list-stores, --describe STORE.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

namespace octgi {

struct ExperimentArgs {
  std::string config;
  std::vector<std::string> sets;
  std::string out;
  int threads = -1;  // -1: the config's
  bool quick = false, dry_run = false;
  std::size_t shard = 0, shards = 1;
};

// Returns -1 to go on with a, else the exit code (0: help, store list or description printed;
// 2: a bad command line, its one line printed).
int parse_experiment_args(int argc, char** argv, ExperimentArgs& a);

}  // namespace octgi
