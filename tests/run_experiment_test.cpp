// run_experiment end to end: bad configs give one line naming file, line and key with exit 2;
// sharded runs merged by scripts/merge_results equal the single run in every column but times.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "experiments/lib/provenance.h"
#include "experiments/render/image_io.h"
#include "tests/test_util.h"

namespace octgi {
namespace {

struct Result {
  int code;
  std::string err;
};

Result run_tool(const std::string& args, const std::string& dir) {
  const test::ToolResult r = test::run_tool("run_experiment", args, dir);
  return {r.code, r.err};
}

std::string config_text(const std::string& runs, const std::string& scene = "") {
  return "experiment = \"t\"\nscene = \"" + (scene.empty() ? test::scene_path("cornell") : scene) +
         "\"\nseed = 3\n[photons]\nemitted = 2000\n[render]\nmode = \"direct_visualization\"\nwidth = 16\nheight = 16\n"
         "[reference]\nspp = 4\n" + runs;
}

void expect_config_error(const std::string& runs, const std::string& want, const std::string& scene = "") {
  std::string dir = test::temp_dir();
  std::string cfg = test::write_file(dir, "c.toml", config_text(runs, scene));
  Result r = run_tool(cfg + " --out " + dir + "/out", dir);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(want), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out/runs.csv"));
}

TEST(RunExperiment, UnknownStoreNamesFileLineAndKey) {
  expect_config_error("[[run]]\nstore = \"kd_magic\"\n", "c.toml:13: run.store: unknown store 'kd_magic'");
}

TEST(RunExperiment, UnknownParameterNamesFileLineAndKey) {
  expect_config_error("[[run]]\nstore = \"kd_knn\"\nparams = { kk = 5 }\n", "c.toml:14: run.params.kk: unknown parameter 'kk'");
}

TEST(RunExperiment, WrongParameterTypeNamesFileLineAndKey) {
  expect_config_error("[[run]]\nstore = \"octree_splat\"\nparams = { depth = \"deep\" }\n",
                      "c.toml:14: run.params.depth: parameter 'depth' expects an integer");
}

TEST(RunExperiment, OutOfRangeParameterIsRefusedAtLoadWithItsLine) {
  expect_config_error("[[run]]\nstore = \"octree_splat\"\nparams = { depth = 30 }\n",
                      "c.toml:14: run.params.depth: parameter 'depth' must lie in [1, 20], got 30");
}

TEST(RunExperiment, IntegerThatWouldWrapIsRefusedNotTruncated) {
  // 4294967346 as a 32-bit int is 50: it must be refused, not run as k = 50.
  expect_config_error("[[run]]\nstore = \"kd_knn\"\nparams = { k = [50, 4294967346] }\n",
                      "c.toml:14: run.params.k: parameter 'k' must lie in [1, 1e+06], got 4294967346");
}

TEST(RunExperiment, NonFiniteOrTooLargeFloatParameterIsRefused) {
  expect_config_error("[[run]]\nstore = \"octree_splat\"\nparams = { filter_width = inf }\n",
                      "c.toml:14: run.params.filter_width: parameter 'filter_width' must be finite");
  expect_config_error("[[run]]\nstore = \"kd_knn\"\nparams = { cone_k = nan }\n",
                      "c.toml:14: run.params.cone_k: parameter 'cone_k' must be finite");
}

TEST(RunExperiment, StreamPipelineNeedsAStreamingStore) {
  expect_config_error("[[run]]\nstore = \"kd_knn\"\npipeline = \"stream\"\n",
                      "c.toml:14: run.pipeline: 'stream' needs a store that takes photons while they are traced");
}

TEST(RunExperiment, DecomposedErrorAddsUpToTheRunsRelMse) {
  const std::string dir = test::temp_dir();
  const std::string cfg = test::write_file(
      dir, "c.toml",
      "experiment = \"t\"\nscene = \"" + test::scene_path("cornell") +
          "\"\nseed = 3\n[photons]\nemitted = 20000\n[render]\nmode = \"final_gather\"\nwidth = 16\nheight = 16\n"
          "gather_rays = 16\n[reference]\nspp = 64\n[error]\ndecompose = true\nconverged_spp = 4\n"
          "converged_gather_rays = 64\n[[run]]\nstore = \"kd_knn\"\n");
  ASSERT_EQ(run_tool(cfg + " --out " + dir + "/out", dir).code, 0);
  const auto rows = test::read_csv(dir + "/out/runs.csv");
  ASSERT_EQ(rows.size(), 2u);
  auto value = [&](const char* name) {
    const int c = test::column(rows[0], name);
    EXPECT_GE(c, 0) << name;
    return c < 0 || rows[1][c].empty() ? -1.0 : std::stod(rows[1][c]);
  };
  const double total = value("relmse"), noise = value("noise_relmse"), store = value("store_image_relmse"),
               ref = value("reference_noise"), converged = value("converged_relmse");
  EXPECT_GT(noise, 0.0);
  EXPECT_GT(ref, 0.0);
  EXPECT_LT(converged, total);  // 16x the samples: less noise
  // The parts add up to the whole within the cross terms' and estimates' slack.
  EXPECT_NEAR(store + noise + ref, total, 0.35 * total);
}

TEST(RunExperiment, EverySeedOfASeedListRunsEveryRunAgainstOneReference) {
  std::string dir = test::temp_dir();
  std::string text = config_text("[[run]]\nstore = \"kd_knn\"\n[[run]]\nstore = \"octree_splat\"\nparams = { depth = 5 }\n");
  text.replace(text.find("seed = 3"), 8, "seed = [3, 4]");
  const std::string cfg = test::write_file(dir, "c.toml", text);
  ASSERT_EQ(run_tool(cfg + " --out " + dir + "/out", dir).code, 0);
  const auto rows = test::read_csv(dir + "/out/runs.csv");
  ASSERT_EQ(rows.size(), 5u);
  const int seed = test::column(rows[0], "seed"), store = test::column(rows[0], "store"),
            relmse = test::column(rows[0], "relmse"), key = test::column(rows[0], "reference_key");
  EXPECT_EQ(rows[1][seed], "3");
  EXPECT_EQ(rows[2][seed], "3");
  EXPECT_EQ(rows[3][seed], "4");
  EXPECT_EQ(rows[4][seed], "4");
  EXPECT_EQ(rows[1][store], rows[3][store]);
  EXPECT_NE(rows[1][relmse], rows[3][relmse]);  // other photons, other pixels
  EXPECT_EQ(rows[1][key], rows[4][key]);        // one reference for every seed
}

TEST(RunExperiment, RoundsInterleaveTheRunsAndLaterRoundsNameTheFirstRoundsIdenticalImage) {
  std::string dir = test::temp_dir();
  std::string text = config_text("[[run]]\nstore = \"kd_knn\"\n[[run]]\nstore = \"octree_splat\"\npipeline = \"stream\"\n"
                                 "params = { depth = 5 }\n");
  text.replace(text.find("seed = 3"), 8, "seed = 3\nrounds = 3");
  const std::string cfg = test::write_file(dir, "c.toml", text);
  Result r = run_tool(cfg + " --out " + dir + "/out", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = test::read_csv(dir + "/out/runs.csv");
  ASSERT_EQ(rows.size(), 7u);  // header and 2 runs x 3 rounds
  const int store = test::column(rows[0], "store"), round = test::column(rows[0], "round"),
            image = test::column(rows[0], "image"), relmse = test::column(rows[0], "relmse");
  const std::vector<std::pair<std::string, std::string>> want = {
      {"kd_knn", "0"}, {"octree_splat", "0"}, {"kd_knn", "1"}, {"octree_splat", "1"}, {"kd_knn", "2"}, {"octree_splat", "2"}};
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(rows[i + 1][store], want[i].first);
    EXPECT_EQ(rows[i + 1][round], want[i].second);
    // The same photons and pixels every round (the list traced anew): the same image, so the
    // row names round 0's file and no copy is written.
    EXPECT_EQ(rows[i + 1][image], rows[1 + i % 2][image]);
    EXPECT_EQ(rows[i + 1][relmse], rows[1 + i % 2][relmse]);
  }
  EXPECT_NE(rows[1][image], rows[2][image]);
  std::size_t images = 0;
  for (const auto& f : std::filesystem::directory_iterator(dir + "/out/images")) images += f.path().extension() == ".png";
  EXPECT_EQ(images, 2u);
}

TEST(RunExperiment, PixelSampleAndGatherRayListsAreSwept) {
  std::string dir = test::temp_dir();
  std::string text = config_text("[[run]]\nstore = \"kd_knn\"\n");
  text.replace(text.find("mode = \"direct_visualization\""), 29, "mode = \"final_gather\"\nspp = [1, 4]\ngather_rays = [4, 32]");
  const std::string cfg = test::write_file(dir, "c.toml", text);
  Result r = run_tool(cfg + " --out " + dir + "/out", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = test::read_csv(dir + "/out/runs.csv");
  ASSERT_EQ(rows.size(), 5u);
  const int spp = test::column(rows[0], "spp"), rays = test::column(rows[0], "gather_rays"),
            relmse = test::column(rows[0], "relmse");
  const std::vector<std::pair<std::string, std::string>> want = {{"1", "4"}, {"1", "32"}, {"4", "4"}, {"4", "32"}};
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(rows[i + 1][spp], want[i].first);
    EXPECT_EQ(rows[i + 1][rays], want[i].second);
  }
  EXPECT_LT(std::stod(rows[4][relmse]), std::stod(rows[1][relmse]));  // 32x the samples: less noise
}

TEST(RunExperiment, StoreErrorOverSeedsSplitsIntoBiasVarianceAndReferenceNoisePerBin) {
  std::string dir = test::temp_dir();
  std::string text = config_text("[store_error]\nat = \"gather_hits\"\npoints = 64\nsamples = 16\n"
                                 "[[run]]\nstore = \"kd_knn\"\n[[run]]\nstore = \"octree_splat\"\nparams = { depth = 5 }\n");
  text.replace(text.find("seed = 3"), 8, "seed = [3, 4, 5]");
  text.replace(text.find("mode = \"direct_visualization\""), 29, "mode = \"none\"");
  const std::string cfg = test::write_file(dir, "c.toml", text);
  Result r = run_tool(cfg + " --out " + dir + "/out", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = test::read_csv(dir + "/out/store_error.csv");
  ASSERT_EQ(rows.size(), 1u + 2 * 4);  // two configurations x (all + three bins)
  const auto col = [&](const char* name) { return test::column(rows[0], name); };
  const int store = col("store"), bin = col("bin"), seeds = col("seeds"), list = col("seed_list"), points = col("points"),
            relmse = col("relmse"), bias2 = col("bias2"), variance = col("variance"), ref = col("reference_noise"),
            at = col("points_at");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i][seeds], "3");
    EXPECT_EQ(rows[i][list], "3;4;5");
    EXPECT_EQ(rows[i][at], "gather_hits");
    const char* const bins[] = {"all", "r0_1", "r1_3", "r3_"};
    EXPECT_EQ(rows[i][bin], bins[(i - 1) % 4]);
    if (rows[i][relmse].empty()) continue;
    const double parts = std::stod(rows[i][bias2]) + std::stod(rows[i][variance]) + std::stod(rows[i][ref]);
    EXPECT_NEAR(parts, std::stod(rows[i][relmse]), 1e-5 * std::stod(rows[i][relmse]) + 1e-9);
    EXPECT_GT(std::stod(rows[i][variance]), 0.0);  // 2000 photons: noisy
  }
  EXPECT_EQ(rows[1][store], "kd_knn");
  EXPECT_EQ(rows[5][store], "octree_splat");
  EXPECT_EQ(rows[1][points], "64");
  int binned = 0;
  for (int b = 2; b <= 4; ++b) binned += std::stoi(rows[b][points]);
  EXPECT_LE(binned, 64);
  EXPECT_GT(binned, 0);
}

TEST(RunExperiment, UnknownStoreErrorPlacementIsRefused) {
  expect_config_error("[store_error]\nat = \"everywhere\"\npoints = 8\n[[run]]\nstore = \"kd_knn\"\n",
                      "store_error.at");
}

TEST(RunExperiment, RepeatedSeedIsRefused) {
  std::string dir = test::temp_dir();
  std::string text = config_text("[[run]]\nstore = \"kd_knn\"\n");
  text.replace(text.find("seed = 3"), 8, "seed = [3, 3]");
  const std::string cfg = test::write_file(dir, "c.toml", text);
  Result r = run_tool(cfg + " --out " + dir + "/out", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("c.toml:3: seed: seed 3 appears twice"), std::string::npos) << r.err;
}

TEST(RunExperiment, MissingSceneNamesFileLineAndKey) {
  expect_config_error("[[run]]\nstore = \"kd_knn\"\n", "c.toml:2: scene: scene file '/no/such/scene.toml' not found",
                      "/no/such/scene.toml");
}

TEST(RunExperiment, MissingConfigFileIsOneLine) {
  std::string dir = test::temp_dir();
  Result r = run_tool(dir + "/none.toml", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("none.toml: file: cannot open"), std::string::npos) << r.err;
}

TEST(RunExperiment, MergedShardsEqualTheSingleRunExceptTimes) {
  std::string dir = test::temp_dir();
  std::string cfg = test::write_file(
      dir, "c.toml",
      config_text("[[run]]\nstore = \"kd_knn\"\nparams = { k = [10, 20], engine = [\"own\", \"flann\"] }\n"
                  "[[run]]\nstore = \"octree_splat\"\nparams = { depth = [5, 6] }\n"));
  ASSERT_EQ(run_tool(cfg + " --out " + dir + "/all", dir).code, 0);
  ASSERT_EQ(run_tool(cfg + " --shard 0/2 --out " + dir + "/s0", dir).code, 0);
  ASSERT_EQ(run_tool(cfg + " --shard 1/2 --out " + dir + "/s1 --threads 1", dir).code, 0);
  std::string merge = std::string(OCTGI_SOURCE_DIR) + "/scripts/merge_results " + dir + "/merged.csv " + dir +
                      "/s1/runs.csv " + dir + "/s0/runs.csv > /dev/null";
  ASSERT_EQ(std::system(merge.c_str()), 0);
  auto a = test::read_csv(dir + "/all/runs.csv"), b = test::read_csv(dir + "/merged.csv");
  ASSERT_EQ(a.size(), 7u);  // header + 6 runs
  ASSERT_EQ(a.size(), b.size());
  const std::vector<std::string> times = {"trace_s", "build_s", "render_s", "ns_per_query", "detail", "threads",
                                          "rss_before_bytes", "rss_peak_bytes"};  // measured, not computed
  for (std::size_t c = 0; c < a[0].size(); ++c) {
    if (std::find(times.begin(), times.end(), a[0][c]) != times.end()) continue;
    for (std::size_t r = 1; r < a.size(); ++r) {
      if (a[0][c] == "image") {  // rewritten to resolve from merged.csv's folder, to the same file name
        EXPECT_TRUE(std::filesystem::exists(dir + "/" + b[r][c])) << b[r][c];
        EXPECT_EQ(std::filesystem::path(a[r][c]).filename(), std::filesystem::path(b[r][c]).filename());
        EXPECT_EQ(b[r][c].substr(0, 3), r % 2 ? "s0/" : "s1/") << b[r][c];
        continue;
      }
      EXPECT_EQ(a[r][c], b[r][c]) << "column " << a[0][c] << " row " << r;
    }
  }
}

// Issue 16 item 8: a point light shut in a closed box; every reference point outside is dark.
TEST(RunExperiment, AllDarkReferencePointsLeaveStoreErrorEmptyNotNan) {
  const std::string dir = test::temp_dir();
  // Floor, and a closed box whose faces all face out: every reference point (one per face side
  // its normal gives) is outside the box, so dark.
  const std::string obj =
      "v 0 0 0\nv 10 0 0\nv 10 0 10\nv 0 0 10\nf 1 3 2\nf 1 4 3\n"
      "v 4 0.5 4\nv 6 0.5 4\nv 6 0.5 6\nv 4 0.5 6\nv 4 2.5 4\nv 6 2.5 4\nv 6 2.5 6\nv 4 2.5 6\n"
      "f 5 6 7\nf 5 7 8\nf 9 11 10\nf 9 12 11\nf 5 10 6\nf 5 9 10\nf 6 11 7\nf 6 10 11\nf 7 12 8\nf 7 11 12\n"
      "f 8 9 5\nf 8 12 9\n";
  test::write_file(dir, "dark.obj", obj);
  const std::string scene = test::write_file(dir, "dark.toml",
      "[camera]\neye = [5.0, 5.0, -10.0]\nlook_at = [5.0, 0.0, 5.0]\nfov = 40.0\nresolution = [16, 16]\n"
      "[[material]]\nname = \"w\"\n[[mesh]]\nfile = \"dark.obj\"\nmaterial = \"w\"\n"
      "[[point_light]]\nposition = [5.0, 1.5, 5.0]\nintensity = [10.0, 10.0, 10.0]\n");
  const std::string cfg = test::write_file(dir, "c.toml", config_text("[store_error]\npoints = 32\nsamples = 16\n"
                                                                      "[[run]]\nstore = \"kd_knn\"\n", scene));
  ASSERT_EQ(run_tool(cfg + " --out " + dir + "/out", dir).code, 0);
  const auto csv = test::read_csv(dir + "/out/runs.csv");
  EXPECT_EQ(csv[1][test::column(csv[0], "store_points")], "0");
  EXPECT_EQ(csv[1][test::column(csv[0], "store_unreachable")], "32");
  for (const char* col : {"store_relmse", "store_bias", "store_bias_edges"}) EXPECT_EQ(csv[1][test::column(csv[0], col)], "") << col;
  for (const auto& cell : csv[1]) EXPECT_EQ(cell.find("nan"), std::string::npos) << cell;
}

TEST(RunExperiment, EveryExrCarriesItsProvenance) {
  const std::string dir = test::temp_dir();
  const std::string cfg = test::write_file(dir, "c.toml", config_text("[[run]]\nstore = \"kd_knn\"\nparams = { k = 12 }\n"));
  ASSERT_EQ(run_tool(cfg + " --set render.error_map=true --out " + dir + "/out", dir).code, 0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/out/images/0_kd_knn_error.png"));
  const auto csv = test::read_csv(dir + "/out/runs.csv");
  EXPECT_EQ(csv[1][test::column(csv[0], "error_map")], "images/0_kd_knn_error.png");
  std::map<std::string, std::string> attr;
  for (const auto& [k, v] : read_exr_attributes(dir + "/out/images/0_kd_knn.exr")) attr[k] = v;
  EXPECT_EQ(attr["octgi_store"], "kd_knn");
  EXPECT_EQ(attr["octgi_params"], "k=12");
  EXPECT_EQ(attr["octgi_seed"], "3");
  EXPECT_EQ(attr["octgi_spp"], "1");
  EXPECT_EQ(attr["octgi_config"], cfg);
  EXPECT_EQ(attr["octgi_scene"], test::scene_path("cornell"));
  EXPECT_EQ(attr["octgi_commit"], source_commit());
}

}  // namespace
}  // namespace octgi
