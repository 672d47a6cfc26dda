// Experiment configs (TOML, format in experiments/configs/README.md): a scene, a seed, photon
// counts, a render mode and size, a reference, and a list of runs (a store and its parameters).
// Lists in [photons].emitted and in a run's params expand into the cartesian product; repeats
// repeat. Every error is an InputError naming the config file, the line and the key.
#pragma once
#include <string>
#include <vector>

#include "experiments/lib/store_table.h"

namespace octgi {

enum class RenderKind { direct_visualization, final_gather, reference, none };

struct ExpandedRun {
  std::size_t index = 0;        // position in the expanded sweep (the shard key)
  std::string store;
  std::string pipeline = "list";  // list | stream (octree_splat: splat while tracing)
  ParamMap params;
  std::string params_text;      // "k=50;fraction=0.25", for the CSV
  std::size_t emitted = 0;
  std::uint64_t seed = 1;       // photon and pixel seed of this run (one of the config's seeds)
  int spp = 1, gather_rays = 64;  // this run's pixel samples and gather rays (lists in [render] sweep)
  int repeat = 0;
  int round = 0;                // `rounds = N`: the interleaved round (every run once per round)
  long line = 0;                // [[run]] line in the config
};

// Most runs one config may expand to: far above any sweep here (the largest shipped sweep: 128 runs), far below
// what exhausts memory in the expansion itself (a 1.5 KB config can name 2e8).
inline constexpr std::size_t kMaxRuns = 100000;

struct ExperimentConfig {
  std::string path, name, scene_path, tracer = "kd_wald";
  std::uint64_t seed = 1;              // the first seed: the reference's and the store-error points'
  std::vector<std::uint64_t> seeds{1};  // `seed = [1, 2, 3, 4]`: every run once per seed (intervals)
  // `rounds = N`: every run N times, round by round (run 1, run 2, ..., run 1, run 2, ...), so a
  // speed ratio between runs is measured N times in one process on an equally drifting machine.
  int rounds = 1;
  int threads = 0;
  RenderKind render = RenderKind::direct_visualization;
  bool error_map = false;  // [render] error_map: a false-colour error map beside each image (metrics.h)
  int width = 0, height = 0, spp = 1, gather_rays = 64, direct_samples = 1;  // spp, gather_rays: the first
  std::vector<int> spp_list{1}, gather_rays_list{64};  // [render] spp / gather_rays may be lists: swept
  bool reference_enabled = true;
  int reference_spp = 256, reference_downscale = 1;
  int store_error_points = 0, store_error_samples = 256;  // [store_error]: 0 points = off
  std::string store_error_at = "surface";  // surface (area-uniform) | gather_hits (where the final gather queries)
  // [error]: decompose each run's image error into store error, Monte Carlo noise and reference
  // noise (two more renders per run: one with another pixel seed, one converged).
  bool decompose = false;
  int converged_spp = 16, converged_gather_rays = 256;
  std::string output_dir;
  std::string effective_toml;  // the config as run (overrides applied), kept beside its results
  std::vector<ExpandedRun> runs;
};

// Parses and expands; `overrides` are "dotted.key=toml_value" strings applied first.
ExperimentConfig load_config(const std::string& path, const std::vector<std::string>& overrides);

// --quick: fewer photons, smaller images, fewer samples (for tests and smoke runs).
void make_quick(ExperimentConfig& c);

}  // namespace octgi
