// Every tool's command line follows one set of rules (experiments/lib/command_line.h): --help
// prints usage and exits 0 before any work; an unknown flag, a malformed or out-of-range number
// is one line on stderr and exit 2; run overrides (--set run.STORE.PARAM) reach [[run]] tables.
#include <gtest/gtest.h>

#include "experiments/lib/command_line.h"
#include "experiments/lib/config.h"
#include "tests/test_util.h"
#include "tracer/core/error.h"

namespace octgi {
namespace {

int parse_threads(const std::vector<std::string>& args, long long& threads) {
  CLI::App app{"t", "tool"};
  app.add_option("--threads", threads)->check(integer_in(0, 1024));
  testing::internal::CaptureStderr();
  testing::internal::CaptureStdout();
  const int rc = parse_command_line(app, args);
  testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  if (rc == 2) {
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  }
  return rc;
}

TEST(CommandLine, IntegersAreReadStrictlyAndRangeCheckedBeforeTheyNarrow) {
  long long t = -1;
  EXPECT_EQ(parse_threads({"--threads", "2"}, t), -1);
  EXPECT_EQ(t, 2);
  for (const char* bad : {"abc", "-3", "1025", "1e3", "5.5", "2x", "", "99999999999999999999", "4294967298"}) {
    t = -1;
    EXPECT_EQ(parse_threads({"--threads", bad}, t), 2) << bad;
    EXPECT_EQ(t, -1) << bad << " was stored";
  }
}

TEST(CommandLine, HelpExitsZeroAndAnUnknownFlagTwo) {
  long long t = 0;
  EXPECT_EQ(parse_threads({"--help"}, t), 0);
  EXPECT_EQ(parse_threads({"--thread", "2"}, t), 2);
  EXPECT_EQ(parse_threads({"--threads"}, t), 2);  // missing value
}

// Each binary: --help before any work (bench_stores' workload would trace photons for ~40 s,
// so a scene that does not exist proves nothing was loaded), an unknown flag and a bad number.
TEST(CommandLine, EveryToolRefusesBadFlagsWithOneLineAndAnswersHelpAtOnce) {
  const std::string dir = test::temp_dir();
  for (const std::string tool : {"render", "run_experiment", "bench_stores", "bench_tracers", "octgi_diff"}) {
    const std::string no_scene = tool.rfind("bench_", 0) == 0 ? " --scene /nonexistent.toml" : "";
    const test::ToolResult help = test::run_tool(tool, "--help" + no_scene, dir);
    EXPECT_EQ(help.code, 0) << tool << ": " << help.err;
    EXPECT_NE(help.out.find("Usage: " + tool), std::string::npos) << tool << ": " << help.out;
    EXPECT_NE(help.out.find("Example:"), std::string::npos) << tool;
    const test::ToolResult unknown = test::run_tool(tool, "--no-such-flag", dir);
    EXPECT_EQ(unknown.code, 2) << tool;
    EXPECT_EQ(std::count(unknown.err.begin(), unknown.err.end(), '\n'), 1) << tool << ": " << unknown.err;
    EXPECT_NE(unknown.err.find("--no-such-flag"), std::string::npos) << tool << ": " << unknown.err;
  }
  const test::ToolResult spp = test::run_tool("render", test::scene_path("cornell") + " --spp 0 --out " + dir + "/x.png", dir);
  EXPECT_EQ(spp.code, 2);
  EXPECT_NE(spp.err.find("--spp: expected an integer in [1, 1048576], got '0'"), std::string::npos) << spp.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.png"));
  const test::ToolResult threads = test::run_tool("bench_stores", "--csv --threads abc", dir);
  EXPECT_EQ(threads.code, 2) << threads.err;
  EXPECT_NE(threads.err.find("--threads: expected an integer in [1, 1024], got 'abc'"), std::string::npos) << threads.err;
  const test::ToolResult only = test::run_tool("bench_stores", "--csv --only nosuchstore --scene /nonexistent.toml", dir);
  EXPECT_EQ(only.code, 2) << only.err;
  EXPECT_NE(only.err.find("--only: unknown store 'nosuchstore'"), std::string::npos) << only.err;
  const test::ToolResult bench_flag = test::run_tool("bench_tracers", "--benchmark_no_such=1 --scene /nonexistent.toml", dir);
  EXPECT_EQ(bench_flag.code, 2) << bench_flag.err;
}

std::string sweep_config(const std::string& dir) {
  return test::write_file(dir, "c.toml", "experiment = \"t\"\nscene = \"" + test::scene_path("cornell") +
                                             "\"\nseed = 1\n[photons]\nemitted = 1000\n"
                                             "[[run]]\nstore = \"kd_knn\"\nparams = { k = 50 }\n"
                                             "[[run]]\nstore = \"octree_splat\"\n"
                                             "[[run]]\nstore = \"kd_knn\"\nparams = { k = 20 }\n");
}

TEST(CommandLine, SetReachesRunsByStoreNameOrIndex) {
  const std::string cfg = sweep_config(test::temp_dir());
  const ExperimentConfig by_store = load_config(cfg, {"run.kd_knn.k=[5, 7]"});
  ASSERT_EQ(by_store.runs.size(), 5u);  // both kd_knn runs become two each, octree_splat stays one
  EXPECT_EQ(by_store.runs[0].params_text, "k=5");
  EXPECT_EQ(by_store.runs[1].params_text, "k=7");
  EXPECT_EQ(by_store.runs[4].params_text, "k=7");
  const ExperimentConfig by_index = load_config(cfg, {"run.1.depth=10", "run.2.store=kd_precomputed", "run.2.k=8"});
  ASSERT_EQ(by_index.runs.size(), 3u);
  EXPECT_EQ(by_index.runs[1].params_text, "depth=10");
  EXPECT_EQ(by_index.runs[2].store, "kd_precomputed");
  EXPECT_EQ(by_index.runs[2].params_text, "k=8");
  auto error_of = [&](const std::string& set) {
    try {
      load_config(cfg, {set});
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("run.kd_to_octree.k=3").find("--set: run.kd_to_octree.k: no [[run]] with store or index 'kd_to_octree' "
                                                   "(the config's: 0: kd_knn, 1: octree_splat, 2: kd_knn)"),
            std::string::npos);
  EXPECT_NE(error_of("run.kd_knn=3").find("a run override is run.STORE.PARAM=value"), std::string::npos);
  EXPECT_NE(error_of("run.1.k=3").find("run.params.k: unknown parameter 'k' for store 'octree_splat'"), std::string::npos);
}

TEST(CommandLine, DryRunPrintsOneLinePerExpandedRunAndWritesNothing) {
  const std::string dir = test::temp_dir();
  const std::string cfg = sweep_config(dir);
  const test::ToolResult r = test::run_tool("run_experiment", cfg + " --dry-run --set run.octree_splat.depth=[8,9] --out " + dir + "/out", dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 4) << r.out;
  EXPECT_NE(r.out.find("run 2: store=octree_splat params=depth=9 pipeline=list emitted=1000 seed=1"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out"));
  const test::ToolResult stores = test::run_tool("run_experiment", "--list-stores", dir);
  EXPECT_EQ(stores.code, 0);
  EXPECT_NE(stores.out.find("octree_splat\n"), std::string::npos) << stores.out;
}

}  // namespace
}  // namespace octgi
