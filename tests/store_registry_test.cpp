// The registry end to end, through the minimal store (fixed_radius: one folder plus its line in
// stores/store_list.h): a config selects it, its parameters become CSV columns, --describe
// lists them, bench_stores --only measures it; each results folder keeps the config it ran,
// and running that copy reproduces the rows.
#include <gtest/gtest.h>

#include <filesystem>

#include "tests/test_util.h"

namespace octgi {
namespace {

std::string config_text(const std::string& runs) {
  return "experiment = \"t\"\nscene = \"" + test::scene_path("cornell") +
         "\"\nseed = 5\n[photons]\nemitted = 3000\n[render]\nmode = \"direct_visualization\"\nwidth = 16\nheight = 16\n"
         "[reference]\nspp = 4\n" + runs;
}

const std::string kRuns =
    "[[run]]\nstore = \"fixed_radius\"\nparams = { radius = [20.0, 60.0] }\n"
    "[[run]]\nstore = \"octree_splat\"\nparams = { depth = 5 }\n";

TEST(StoreRegistry, MinimalStoreRunsFromAConfigAndEveryParameterIsAColumn) {
  const std::string dir = test::temp_dir();
  const std::string cfg = test::write_file(dir, "c.toml", config_text(kRuns));
  const test::ToolResult r = test::run_tool("run_experiment", cfg + " --out " + dir + "/out", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = test::read_csv(dir + "/out/runs.csv");
  ASSERT_EQ(rows.size(), 4u);  // header + 3 runs
  const auto& h = rows[0];
  const int store = test::column(h, "store"), radius = test::column(h, "param_radius"),
            depth = test::column(h, "param_depth"), normal_cos = test::column(h, "param_normal_cos"),
            engine = test::column(h, "engine"), relmse = test::column(h, "relmse");
  ASSERT_GE(radius, 0);
  ASSERT_GE(depth, 0);
  EXPECT_EQ(rows[1][store], "fixed_radius");
  EXPECT_EQ(rows[1][radius], "20");
  EXPECT_EQ(rows[2][radius], "60");
  EXPECT_EQ(rows[1][normal_cos], "0.5");  // the default, not written in the config, still recorded
  EXPECT_EQ(rows[1][depth], "");           // fixed_radius has no depth
  EXPECT_EQ(rows[1][engine], "-");
  EXPECT_EQ(rows[3][store], "octree_splat");
  EXPECT_EQ(rows[3][depth], "5");
  EXPECT_EQ(rows[3][radius], "");
  EXPECT_EQ(rows[3][engine], "depth5");
  EXPECT_NE(rows[1][relmse], "");
  EXPECT_NE(rows[1][relmse], rows[2][relmse]);  // the radius reached the store
}

TEST(StoreRegistry, TheKeptConfigCopyReproducesTheRows) {
  const std::string dir = test::temp_dir();
  const std::string cfg = test::write_file(dir, "c.toml", config_text(kRuns));
  ASSERT_EQ(test::run_tool("run_experiment", cfg + " --set seed=7 --out " + dir + "/a", dir).code, 0);
  ASSERT_TRUE(std::filesystem::exists(dir + "/a/config.toml"));
  const test::ToolResult again = test::run_tool("run_experiment", dir + "/a/config.toml --out " + dir + "/b", dir);
  ASSERT_EQ(again.code, 0) << again.err;
  const auto a = test::read_csv(dir + "/a/runs.csv"), b = test::read_csv(dir + "/b/runs.csv");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a[0], b[0]);
  const int seed = test::column(a[0], "seed");
  EXPECT_EQ(a[1][seed], "7");  // the override is in the copy
  for (std::size_t c = 0; c < a[0].size(); ++c) {
    const std::string& name = a[0][c];
    if (name.ends_with("_s") || name.starts_with("rss_") || name == "ns_per_query" || name == "detail" || name == "config")
      continue;  // times and memory readings are measured, not computed
    for (std::size_t r = 1; r < a.size(); ++r) EXPECT_EQ(a[r][c], b[r][c]) << "column " << name << " row " << r;
  }
}

TEST(StoreRegistry, DescribeListsTheMinimalStoresParameters) {
  const std::string dir = test::temp_dir();
  const test::ToolResult r = test::run_tool("run_experiment", "--describe fixed_radius", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("radius         float  0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("normal_cos"), std::string::npos) << r.out;
  const test::ToolResult bad = test::run_tool("run_experiment", "--describe no_such_store", dir);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("unknown store 'no_such_store' (valid: "), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("fixed_radius"), std::string::npos) << bad.err;
}

TEST(StoreRegistry, BenchStoresOnlyMeasuresTheNamedStoreAndRefusesUnknownNames) {
  const std::string dir = test::temp_dir();
  const std::string small = " --csv --scene " + test::scene_path("cornell") + " --emitted 20000 --query-image 8 --rounds 1 --min-pass-ms 0";
  const test::ToolResult r = test::run_tool("bench_stores", "--only fixed_radius" + small, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = test::read_csv(dir + "/out.txt");
  ASSERT_EQ(rows.size(), 2u) << r.out;
  EXPECT_EQ(rows[1][test::column(rows[0], "store")], "fixed_radius");
  EXPECT_GT(std::stod(rows[1][test::column(rows[0], "checksum")]), 0.0);
  const test::ToolResult bad = test::run_tool("bench_stores", "--only no_such_store" + small, dir);
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("unknown store 'no_such_store'"), std::string::npos) << bad.err;
}

// --same-build keeps one build of each store and interleaves only the query passes: the stores
// and their answers must be those of the default mode, which rebuilds every round.
TEST(StoreRegistry, BenchStoresSameBuildAnswersAsRebuildingEveryRound) {
  const std::string dir = test::temp_dir();
  const std::string small = " --csv --scene " + test::scene_path("cornell") +
                            " --emitted 20000 --query-image 8 --rounds 2 --only fixed_radius,kd_precomputed";
  const test::ToolResult rebuilt = test::run_tool("bench_stores", small + " --min-pass-ms 0", dir);
  ASSERT_EQ(rebuilt.code, 0) << rebuilt.err;
  const auto every = test::read_csv(dir + "/out.txt");
  const test::ToolResult kept =
      test::run_tool("bench_stores", small + " --same-build --ratio-to fixed_radius/- --min-pass-ms 2 --floor", dir);
  ASSERT_EQ(kept.code, 0) << kept.err;
  const auto once = test::read_csv(dir + "/out.txt");
  ASSERT_EQ(every.size(), 3u) << rebuilt.out;
  ASSERT_EQ(once.size(), every.size() + 1) << kept.out;  // and the floor's row, last
  EXPECT_EQ(kept.err.find("answers differ"), std::string::npos) << kept.err;
  const std::vector<std::string>& floor = once.back();
  EXPECT_EQ(floor[test::column(once[0], "store")], "memory_floor");
  EXPECT_EQ(floor[test::column(once[0], "engine")], "random_line");
  EXPECT_GE(std::stod(floor[test::column(once[0], "memory_bytes")]), 64.0 * (1 << 20));
  // One cold read per point is the least any store does: kd_precomputed reads several.
  EXPECT_LT(std::stod(floor[test::column(once[0], "ns_per_query_batched")]),
            std::stod(once[1][test::column(once[0], "ns_per_query_batched")]));
  for (std::size_t r = 1; r < every.size(); ++r) {
    for (const char* col : {"store", "engine", "photons_stored", "queries", "checksum", "memory_bytes", "rounds"})
      EXPECT_EQ(once[r][test::column(once[0], col)], every[r][test::column(every[0], col)]) << col << " of row " << r;
    EXPECT_EQ(every[r][test::column(every[0], "builds")], "every_round");
    EXPECT_EQ(once[r][test::column(once[0], "builds")], "once");
    EXPECT_GT(std::stod(once[r][test::column(once[0], "ns_per_query_single")]), 0.0);
    EXPECT_EQ(once[r][test::column(once[0], "ratio_to")], "fixed_radius/-");
  }
  // Rows come in registry order (kd_precomputed first, the default ratio_to); a row's per-round
  // ratio to itself is 1 in every round.
  EXPECT_EQ(every[1][test::column(every[0], "ratio_to")], "kd_precomputed/own");
  EXPECT_EQ(std::stod(every[1][test::column(every[0], "single_vs_ratio_to")]), 1.0);
  ASSERT_EQ(once[2][test::column(once[0], "store")], "fixed_radius");
  EXPECT_EQ(std::stod(once[2][test::column(once[0], "single_vs_ratio_to")]), 1.0);
  EXPECT_EQ(std::stod(once[2][test::column(once[0], "batched_vs_ratio_to")]), 1.0);
  EXPECT_NE(std::stod(once[1][test::column(once[0], "single_vs_ratio_to")]), 1.0);
  // The spread columns bracket the median: the lowest and highest round, 1 for the row itself.
  for (const char* path : {"single", "batched"}) {
    const std::string med = std::string(path) + "_vs_ratio_to";
    auto at = [&](std::size_t row, const std::string& col) { return std::stod(once[row][test::column(once[0], col)]); };
    EXPECT_EQ(at(2, med + "_min"), 1.0) << path;
    EXPECT_EQ(at(2, med + "_max"), 1.0) << path;
    EXPECT_LE(at(1, med + "_min"), at(1, med)) << path;
    EXPECT_GE(at(1, med + "_max"), at(1, med)) << path;
    EXPECT_GT(at(1, med + "_min"), 0.0) << path;
  }
  // A round is one pass with --min-pass-ms 0; otherwise a pass shorter than half the span is
  // repeated (the floor's pass of 4096 points takes well under 1 ms, the span is 2 ms), at most 64.
  for (const char* path : {"single", "batched"}) {
    const std::string col = std::string(path) + "_repeats";
    for (std::size_t r = 1; r < every.size(); ++r) EXPECT_EQ(every[r][test::column(every[0], col)], "1") << col << " of row " << r;
    for (std::size_t r = 1; r < once.size(); ++r) {
      const double pass_s = 1e-9 * std::stod(once[r][test::column(once[0], "ns_per_query_" + std::string(path))]) *
                            std::stod(once[r][test::column(once[0], "queries")]);
      const int repeats = std::stoi(once[r][test::column(once[0], col)]);
      if (pass_s < 0.001) EXPECT_GT(repeats, 1) << col << " of row " << r << " (pass " << pass_s << " s)";
      EXPECT_LE(repeats, 64) << col << " of row " << r;
    }
  }
  const test::ToolResult bad = test::run_tool("bench_stores", small + " --ratio-to kd_precomputed/nosuch", dir);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--ratio-to: 'kd_precomputed/nosuch' is not a selected store/engine"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace octgi
