// run_experiment's command line; see experiment_args.h.
#include "experiments/lib/experiment_args.h"

#include <cstdio>

#include "experiments/lib/command_line.h"
#include "experiments/lib/store_table.h"

namespace octgi {

int parse_experiment_args(int argc, char** argv, ExperimentArgs& a) {
  std::string describe, shard = "0/1";
  bool list_stores = false;
  long long threads = -1;
  CLI::App app{"Runs an experiment config: photons, stores, renders, errors against the reference; writes\n"
               "DIR/runs.csv, EXR and PNG (results/README.md). Example:\n"
               "  run_experiment experiments/configs/figure1.toml --quick\n"
               "  run_experiment experiments/configs/final_gather.toml --set run.octree_splat.depth=[8,9,10] --dry-run",
               "run_experiment"};
  app.add_option("CONFIG", a.config, "experiment config (.toml, experiments/configs/README.md)");
  app.add_option("--set", a.sets,
                 "override a config value: key=value (photons.emitted=1000000), or a run's parameter: "
                 "run.STORE.PARAM=value or run.INDEX.PARAM=value (INDEX counts [[run]] tables from 0; also "
                 "run.INDEX.store, .repeats, .pipeline); repeatable")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--out", a.out, "output folder (default results/EXPERIMENT, --quick: results/quick/EXPERIMENT)");
  app.add_option("--threads", threads, "threads, 0: all cores (default: the config's)")->check(integer_in(0, kMaxThreadsFlag));
  app.add_flag("--quick", a.quick, "smoke run: photons, image and samples cut; rows marked quick");
  app.add_option("--shard", shard, "run every N-th run starting at I (I/N, 0 <= I < N)")->capture_default_str();
  app.add_flag("--dry-run", a.dry_run, "print the expanded runs, one line each, and exit before any work");
  app.add_option("--describe", describe, "print a store's parameters (type, default, valid values, meaning)");
  app.add_flag("--list-stores", list_stores, "print the store names, one per line");
  if (const int rc = parse_command_line(app, argc, argv); rc >= 0) return rc;
  if (list_stores) {
    for (const std::string& n : store_names()) std::printf("%s\n", n.c_str());
    return 0;
  }
  if (!describe.empty()) {
    try {
      std::printf("%s\n%s", describe.c_str(), describe_params(describe).c_str());
      return 0;
    } catch (const ParamError& e) {
      std::fprintf(stderr, "run_experiment: --describe: %s\n", e.what());
      return 2;
    }
  }
  char tail = 0;
  if (std::sscanf(shard.c_str(), "%zu/%zu%c", &a.shard, &a.shards, &tail) != 2 || a.shards == 0 || a.shard >= a.shards ||
      shard[0] == '-') {
    std::fprintf(stderr, "run_experiment: --shard wants I/N with 0 <= I < N, got '%s'\n", shard.c_str());
    return 2;
  }
  a.threads = static_cast<int>(threads);
  if (a.config.empty()) {
    std::fprintf(stderr, "run_experiment: CONFIG is required (see run_experiment --help)\n");
    return 2;
  }
  return -1;
}

}  // namespace octgi
