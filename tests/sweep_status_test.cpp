// A results folder is marked unfinished (runs.incomplete) from a sweep's start until its last row,
// so a killed or failed sweep never passes for a finished one; killed writers' temp files are
// cleaned at the next start; a full disk leaves no temp file behind.
#include <gtest/gtest.h>

#include <csignal>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "experiments/lib/sweep_status.h"
#include "tests/test_util.h"
#include "tracer/core/atomic_file.h"

namespace octgi {
namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(SweepStatus, MarkStaysUntilTheLastRowAndSaysWhyAFailedSweepStopped) {
  const std::string dir = test::temp_dir() + "/out";
  {
    SweepStatus s(dir, "c.toml", 3);
    s.run_done();
    const std::string mark = read_all(SweepStatus::mark_path(dir));
    EXPECT_NE(mark.find("status = running"), std::string::npos) << mark;
    EXPECT_NE(mark.find("runs_written = 1\nruns_planned = 3"), std::string::npos) << mark;
    s.failed("disk full");
    const std::string failed = read_all(SweepStatus::mark_path(dir));
    EXPECT_NE(failed.find("status = failed"), std::string::npos) << failed;
    EXPECT_NE(failed.find("error = disk full"), std::string::npos) << failed;
  }
  SweepStatus done(dir, "c.toml", 1);
  done.run_done();
  done.complete();
  EXPECT_FALSE(std::filesystem::exists(SweepStatus::mark_path(dir)));
}

// An output folder that cannot be made (its parent is a file): refused before any compute, one
// line naming it. (A read-only folder cannot be tested as root, whom chmod does not stop; the
// same first write refuses it.)
TEST(SweepStatus, AnUnusableOutputFolderIsRefusedBeforeAnyCompute) {
  const std::string dir = test::temp_dir();
  test::write_file(dir, "file", "x");
  EXPECT_THROW(SweepStatus(dir + "/file/out", "c.toml", 1), std::runtime_error);
  const std::string cfg = test::write_file(dir, "c.toml", "experiment = \"t\"\nscene = \"" + test::scene_path("cornell_bunnies") +
      "\"\nseed = 3\n[photons]\nemitted = 2000\n[render]\nmode = \"direct_visualization\"\nwidth = 16\nheight = 16\n"
      "[reference]\nspp = 4\n[[run]]\nstore = \"kd_knn\"\n");
  const test::ToolResult r = test::run_tool("run_experiment", cfg + " --out " + dir + "/file/out", dir);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("output folder " + dir + "/file/out: cannot create"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("triangles"), std::string::npos) << "the scene was loaded first: " << r.err;
}

TEST(SweepStatus, StartRemovesTempFilesOfDeadWritersOnly) {
  const std::string dir = test::temp_dir();
  const pid_t child = fork();
  if (child == 0) _exit(0);
  ASSERT_GT(child, 0);
  waitpid(child, nullptr, 0);  // now a pid no process has (a reuse within the test is negligible)
  const std::string dead = test::write_file(dir, "runs.csv.tmp." + std::to_string(child), "half a row");
  const std::string live = test::write_file(dir, "a.png.tmp." + std::to_string(getpid()), "being written");
  const std::string other = test::write_file(dir, "notes.tmp.txt", "not a temp of ours");
  SweepStatus s(dir, "c.toml", 1);
  EXPECT_FALSE(std::filesystem::exists(dead));
  EXPECT_TRUE(std::filesystem::exists(live));
  EXPECT_TRUE(std::filesystem::exists(other));
}

TEST(SweepStatus, AFullDiskLeavesNeitherTheFileNorItsTemp) {
  const std::string dir = test::temp_dir();
  // A file size limit fails the write exactly as ENOSPC would (EFBIG), deterministically.
  std::signal(SIGXFSZ, SIG_IGN);
  rlimit old{};
  getrlimit(RLIMIT_FSIZE, &old);
  rlimit small = old;
  small.rlim_cur = 4096;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  bool threw = false;
  try {
    write_text_atomic(dir + "/runs.csv", std::string(1 << 20, 'x'));
  } catch (const std::runtime_error&) {
    threw = true;
  }
  setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, SIG_DFL);
  EXPECT_TRUE(threw);
  EXPECT_TRUE(std::filesystem::is_empty(dir)) << "a temp file was left behind";
}

TEST(SweepStatus, RunExperimentMarksAFailedSweepAndClearsAFinishedOne) {
  const std::string dir = test::temp_dir();
  const std::string base = "experiment = \"t\"\nscene = \"" + test::scene_path("cornell") +
                           "\"\nseed = 3\n[photons]\nemitted = 2000\n[render]\nmode = \"direct_visualization\"\n"
                           "width = 16\nheight = 16\n[[run]]\nstore = \"kd_knn\"\n";
  const std::string ok = test::write_file(dir, "ok.toml", base + "[reference]\nspp = 4\n");
  const test::ToolResult r = test::run_tool("run_experiment", ok + " --out " + dir + "/ok", dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir + "/ok/runs.csv"));
  EXPECT_FALSE(std::filesystem::exists(SweepStatus::mark_path(dir + "/ok")));
  // 16 is not a multiple of 3: found once the scene is loaded, after the mark is written.
  const std::string bad = test::write_file(dir, "bad.toml", base + "[reference]\nspp = 4\ndownscale = 3\n");
  const test::ToolResult f = test::run_tool("run_experiment", bad + " --out " + dir + "/ok", dir);
  EXPECT_EQ(f.code, 2) << f.err;
  EXPECT_NE(f.err.find("reference.downscale: 3 does not divide the render size 16x16"), std::string::npos) << f.err;
  const std::string mark = read_all(SweepStatus::mark_path(dir + "/ok"));
  EXPECT_NE(mark.find("status = failed"), std::string::npos) << mark;
  EXPECT_NE(mark.find("downscale"), std::string::npos) << mark;
}

}  // namespace
}  // namespace octgi
