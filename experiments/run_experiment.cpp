// run_experiment CONFIG.toml [--set key=value ...] [--out DIR] [--threads N] [--quick] [--shard I/N]
// run_experiment --describe STORE: the store's parameter table (name, type, default, valid, doc).
// Runs every expanded run of an experiment config: traces photons (or splats them while tracing),
// builds the store, renders, measures error against a cached path-traced reference, and writes
// DIR/runs.csv (schema: results/README.md) plus EXR and PNG images, all atomically. Progress on
// stderr (terminals only), a one-screen summary on stdout. Bad input: one line, exit 2.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <unistd.h>

#include "experiments/lib/config.h"
#include "experiments/lib/experiment_args.h"
#include "experiments/lib/csv.h"
#include "experiments/lib/metrics.h"
#include "experiments/lib/provenance.h"
#include "experiments/lib/reference_cache.h"
#include "experiments/lib/store_error.h"
#include "experiments/lib/seed_table.h"
#include "experiments/lib/sweep_status.h"
#include "experiments/render/gather.h"
#include "experiments/render/path_tracer.h"
#include "tracer/core/atomic_file.h"
#include "tracer/core/error.h"
#include "tracer/core/memory_usage.h"
#include "tracer/core/progress.h"
#include "tracer/photons/photon_tracer.h"

using namespace octgi;
namespace fs = std::filesystem;

namespace {

// The fixed columns (results/README.md); csv_columns() appends the parameters.
const std::vector<std::string> kColumns = {
    // what ran, and where it came from
    "experiment", "scene", "store", "engine", "params", "pipeline", "seed", "threads", "commit", "machine", "config",
    "run_index", "repeat", "round", "tracer", "render_mode", "width", "height", "spp", "gather_rays", "photons_emitted",
    // speed and memory
    "photons_stored", "trace_s", "build_s", "render_s", "queries", "ns_per_query", "memory_bytes", "rss_before_bytes",
    "rss_peak_bytes",
    // image error, and its decomposition
    "rmse", "relmse", "relmse_trimmed", "bias", "smape", "black_pixels", "error_map", "noise_relmse", "converged_relmse", "store_image_relmse",
    // store error at fixed points, also by distance to other geometry in kernel radii
    "store_relmse", "store_relmse_trimmed", "store_bias", "store_bias_interior", "store_bias_edges", "store_points",
    "store_unreachable", "store_leak", "store_relmse_r0_1", "store_relmse_r1_3", "store_relmse_r3_", "store_bias_r0_1",
    "store_bias_r1_3", "store_bias_r3_", "store_points_r0_1", "store_points_r1_3", "store_points_r3_",
    // the reference, the image, store counters
    "reference", "reference_key", "reference_noise", "quick", "image", "detail"};

// The CSV's columns: the fixed schema (results/README.md), then param_<name> for every
// parameter of every registered store (empty where the row's store has no such parameter).
std::vector<std::string> with_param_columns(std::vector<std::string> c) {
  for (const auto& p : all_param_names()) c.push_back("param_" + p);
  return c;
}
std::vector<std::string> csv_columns() { return with_param_columns(kColumns); }

const char* render_mode_name(RenderKind k) {
  switch (k) {
    case RenderKind::final_gather: return "final_gather";
    case RenderKind::reference: return "reference";
    case RenderKind::none: return "none";
    default: return "direct_visualization";
  }
}

// Everything a run shares with the other runs of its experiment.
struct Session {
  ExperimentConfig cfg;
  int threads = 1;
  std::string root, out, scene_name, commit, machine;
  Scene scene;
  int width = 0, height = 0;
  std::optional<Image> reference;
  std::vector<std::uint8_t> mask;  // emitters, at the reference's resolution
  std::string reference_dir, reference_path, reference_key;
  double reference_noise = 0;
  bool quick = false;
  std::vector<ReferencePoint> ref_points;
  // Photon lists are traced once per emitted count and reused by the next runs.
  std::size_t cached_emitted = 0;
  std::uint64_t cached_seed = 0;
  int cached_round = 0;
  // For store error bins of stores without their own kernel radius: a k-NN map of the same
  // photons (k: the store's own k, else 50), rebuilt when the photons or k change.
  std::unique_ptr<KdKnnStore> radius_map;
  std::size_t radius_emitted = 0;
  std::uint64_t radius_seed = 0;
  int radius_k = 0;
  PhotonList photons;
  PhotonStats photon_stats;
  std::unique_ptr<SeedErrorTable> seed_table;  // store_error.csv, with [store_error]
  // rounds > 1: a run renders the same image in every round (results do not depend on timing);
  // each round-0 image's pixel hash and file stem, by run identity, so a later round whose
  // pixels hash the same names that file instead of writing a copy.
  std::map<std::string, std::pair<std::uint64_t, std::string>> round_images;
};

// What a run is, without its seed and round: the seed table splits a configuration's seeds
// under it (with the round), and a run's rounds share it (with the seed).
std::string run_key(const ExpandedRun& run) {
  return run.store + "|" + run.params_text + "|" + run.pipeline + "|" + std::to_string(run.emitted) + "|" +
         std::to_string(run.spp) + "|" + std::to_string(run.gather_rays) + "|" + std::to_string(run.repeat);
}

std::uint64_t pixel_hash(const Image& img) {  // FNV-1a over the pixels' bytes
  std::uint64_t h = 0xcbf29ce484222325ull;
  const auto* b = reinterpret_cast<const unsigned char*>(img.pixels.data());
  for (std::size_t i = 0, n = img.pixels.size() * sizeof(Rgb); i < n; ++i) h = (h ^ b[i]) * 0x100000001b3ull;
  return h ^ (static_cast<std::uint64_t>(img.width) << 32 | static_cast<std::uint32_t>(img.height));
}

// Adds one run's estimates to its configuration's seed split and rewrites store_error.csv.
void add_seed_estimates(Session& s, const ExpandedRun& run, const std::map<std::string, std::string>& row,
                        const StoreEstimates& est) {
  const std::string key = run_key(run) + "|" + std::to_string(run.round);
  if (!s.seed_table)
    s.seed_table = std::make_unique<SeedErrorTable>(s.ref_points, kEdgeProbeReach * glm::length(s.scene.bounds.extent()),
                                                    with_param_columns(SeedErrorTable::fixed_columns()),
                                                    s.cfg.store_error_at, s.cfg.store_error_samples);
  s.seed_table->add(key, run.seed, row, est);
  s.seed_table->write(s.out + "/store_error.csv");
}

// The path-traced reference (experiments/lib/reference_cache.h), at the render size divided
// by the reference's downscale.
void prepare_reference(Session& s, const EmbreeTracer& ref_tracer) {
  const ExperimentConfig& cfg = s.cfg;
  if (!cfg.reference_enabled || cfg.render == RenderKind::none) return;
  if (s.width % cfg.reference_downscale != 0 || s.height % cfg.reference_downscale != 0)
    throw InputError(cfg.path, 0, "reference.downscale",
                     std::to_string(cfg.reference_downscale) + " does not divide the render size " + std::to_string(s.width) +
                         "x" + std::to_string(s.height));
  const ReferenceSpec spec{s.width / cfg.reference_downscale, s.height / cfg.reference_downscale, cfg.reference_spp, cfg.seed};
  auto t0 = std::chrono::steady_clock::now();
  Reference r = load_or_render_reference(s.scene, ref_tracer, s.reference_dir, s.scene_name, spec, s.threads);
  if (r.rendered)
    std::fprintf(stderr, "reference %dx%d, %d spp (two halves): %.1f s, noise relMSE %.3g -> %s\n", spec.width, spec.height,
                 spec.spp, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), r.noise,
                 r.path.c_str());
  s.reference = std::move(r.image);
  s.reference_path = r.path;
  s.reference_key = r.key;
  s.reference_noise = r.noise;
  s.mask = std::move(r.mask);
}

struct RunResult {
  BuildStats build;
  double trace_s = 0;
  Image image;
  GatherStats gather;
  // [error] decompose: the same render with another pixel seed, and a converged one.
  Image other_seed, converged;
  double samples_ratio = 0;  // the run's samples per pixel over the converged render's
  // Resident memory before the photon phase and its peak during tracing and build: the photon
  // list (pipeline list) counts in the peak when this run traced it, in `before` when a
  // previous run did; the streaming pipeline never holds one.
  std::size_t rss_before = 0, rss_peak = 0;
};

// Photons into the store: splatted while they are traced (pipeline "stream", for a streaming
// store), or traced into a list (cached across runs) and then built from.
template <class Tr, class S>
void trace_and_build(Session& s, const ExpandedRun& run, const Tr& tracer, S& store, const typename S::Params& params,
                     RunResult& r) {
  PhotonParams pp;
  pp.emitted = run.emitted;
  pp.seed = run.seed;
  pp.threads = s.threads;
  const BuildContext ctx{s.threads};
  if constexpr (StreamingIrradianceStore<S>) {
    if (run.pipeline == "stream") {
      auto t0 = std::chrono::steady_clock::now();
      store.prepare(s.scene, params, ctx);
      trace_photons(s.scene, tracer, pp, [&](PhotonList& chunk) { store.add_photons(chunk); });
      r.build = store.finish();
      const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      r.trace_s = total - r.build.build_s;  // build_s: what the store did (voxelize + splat)
      return;
    }
  }
  // A new round traces anew (the same photons), so each round's trace time is its own.
  if (s.cached_emitted != run.emitted || s.cached_seed != run.seed || s.cached_round != run.round) {
    s.photons = trace_photon_list(s.scene, tracer, pp, &s.photon_stats);
    s.cached_emitted = run.emitted;
    s.cached_seed = run.seed;
    s.cached_round = run.round;
  }
  r.trace_s = s.photon_stats.seconds;
  r.build = store.build(s.scene, s.photons, params, ctx);
}

RunResult execute(Session& s, const ExpandedRun& run, AnyStore& any, const AnyTracer& tracer) {
  RunResult r;
  const ExperimentConfig& cfg = s.cfg;
  with_tracer(tracer, [&](const auto& tr) {
    with_store(any, [&](auto& store, auto& params) {
      const bool peak_ok = reset_peak_resident();
      r.rss_before = resident_bytes();
      trace_and_build(s, run, tr, store, params, r);
      r.rss_peak = peak_ok ? peak_resident_bytes() : 0;
      if (cfg.render == RenderKind::direct_visualization || cfg.render == RenderKind::final_gather) {
        GatherParams gp;
        gp.mode = cfg.render == RenderKind::final_gather ? RenderMode::final_gather : RenderMode::direct_visualization;
        gp.width = s.width;
        gp.height = s.height;
        gp.spp = run.spp;
        gp.gather_rays = run.gather_rays;
        gp.direct_samples = cfg.direct_samples;
        gp.seed = run.seed;
        gp.threads = s.threads;
        r.image = render_gather(s.scene, tr, store, gp, &r.gather);
        if (cfg.decompose && s.reference) {
          GatherParams other = gp;
          other.seed = run.seed ^ 0x2545f4914f6cdd1dull;  // the pixel seed only: photons and store unchanged
          r.other_seed = render_gather(s.scene, tr, store, other);
          GatherParams conv = gp;
          conv.seed = run.seed ^ 0x7f4a7c159e3779b9ull;
          conv.spp = cfg.converged_spp;
          conv.gather_rays = cfg.converged_gather_rays;
          conv.direct_samples = std::max(1, cfg.direct_samples) * 4;
          r.converged = render_gather(s.scene, tr, store, conv);
          const bool fg = gp.mode == RenderMode::final_gather;
          r.samples_ratio = static_cast<double>(gp.spp) * (fg ? std::max(1, gp.gather_rays) : 1) /
                            (static_cast<double>(conv.spp) * (fg ? conv.gather_rays : 1));
        }
      }
    });
  });
  if (cfg.render == RenderKind::reference && s.reference) r.image = *s.reference;
  return r;
}

// The run's CSV row: images written, errors measured, every column filled.
// est: the store's answers at the reference points (left empty without store error).
std::map<std::string, std::string> record(Session& s, const ExpandedRun& run, const AnyStore& any, const RunResult& r,
                                          StoreEstimates& seed_estimates) {
  const ExperimentConfig& cfg = s.cfg;
  std::map<std::string, std::string> row;
  if (r.image.width > 0) {
    std::string stem = "images/" + std::to_string(run.index) + "_" + run.store;
    bool shared = false;  // a later round's image, the same as round 0's: no copy written
    if (cfg.rounds > 1) {
      const std::string identity = run_key(run) + "|" + std::to_string(run.seed);
      const std::uint64_t hash = pixel_hash(r.image);
      if (run.round == 0) {
        s.round_images[identity] = {hash, stem};
      } else if (const auto first = s.round_images.find(identity); first != s.round_images.end() && first->second.first == hash) {
        shared = true;
        stem = first->second.second;
      }
    }
    // Provenance in the file itself (exrheader shows it): the image stays explained when copied.
    if (!shared) write_exr(r.image, s.out + "/" + stem + ".exr",
              {{"octgi_commit", s.commit}, {"octgi_scene", cfg.scene_path}, {"octgi_config", cfg.path},
               {"octgi_experiment", cfg.name}, {"octgi_store", run.store}, {"octgi_params", run.params_text},
               {"octgi_seed", std::to_string(run.seed)}, {"octgi_spp", std::to_string(run.spp)},
               {"octgi_gather_rays", std::to_string(run.gather_rays)}, {"octgi_photons_emitted", std::to_string(run.emitted)},
               {"octgi_render_mode", std::string(render_mode_name(cfg.render))}, {"octgi_run_index", std::to_string(run.index)}});
    if (!shared) write_png(r.image, s.out + "/" + stem + ".png");
    row["image"] = stem + ".png";
    if (s.reference) {
      const int f = cfg.reference_downscale;
      const Image scaled = box_downscale(r.image, f);
      const ImageError err = image_error(scaled, *s.reference, s.mask);
      row["rmse"] = fmt(err.rmse);
      row["relmse"] = fmt(err.relmse);
      row["relmse_trimmed"] = fmt(err.relmse_trimmed);
      row["bias"] = fmt(err.bias);
      row["smape"] = fmt(err.smape);
      row["black_pixels"] = std::to_string(black_where_lit(r.image, *s.reference, f, s.mask));
      if (cfg.error_map) {
        if (!shared) write_png(error_map(scaled, *s.reference, s.mask), s.out + "/" + stem + "_error.png");
        row["error_map"] = stem + "_error.png";
      }
      if (r.converged.width > 0) {
        // relMSE ~ store error + noise + reference noise (metrics.h, decompose_error).
        const ErrorDecomposition d = decompose_error(scaled, box_downscale(r.other_seed, f),
                                                     box_downscale(r.converged, f), r.samples_ratio, *s.reference,
                                                     s.reference_noise, s.mask);
        row["noise_relmse"] = fmt(d.noise);
        row["converged_relmse"] = fmt(d.converged);
        row["store_image_relmse"] = fmt(d.store);
      }
    }
  }
  if (!s.ref_points.empty()) {
    int k = KdKnnParams{}.k;
    for (const auto& [name, value] : params_of(any))
      if (name == "k") k = std::stoi(value);
    const bool have_photons = !s.photons.empty() && run.pipeline == "list";
    if (have_photons && (!s.radius_map || s.radius_emitted != run.emitted || s.radius_seed != run.seed || s.radius_k != k)) {
      KdKnnParams kp;
      kp.k = k;
      s.radius_map = std::make_unique<KdKnnStore>();
      s.radius_map->build(s.scene, s.photons, kp, BuildContext{s.threads});
      s.radius_emitted = run.emitted, s.radius_seed = run.seed, s.radius_k = k;
    }
    auto fallback = [&](const vec3& x) { return have_photons ? s.radius_map->kernel_radius_at(x) : 0.0f; };
    const float reach = kEdgeProbeReach * glm::length(s.scene.bounds.extent());
    StoreEstimates est;
    with_store(any, [&](const auto& store, const auto&) {
      est = store_estimates(store, s.ref_points, [&](const vec3& x) { return kernel_radius_at(store, x, fallback); });
    });
    {
      const StoreError se = store_error(s.ref_points, est, reach);
      for (int b = 0; b < kDistanceBins; ++b) {
        const std::string bin = kDistanceBinNames[b];
        row["store_relmse_" + bin] = se.bins[b].samples ? fmt(se.bins[b].relmse) : "";
        row["store_bias_" + bin] = se.bins[b].samples ? fmt(se.bins[b].bias) : "";
        row["store_points_" + bin] = std::to_string(se.bins[b].samples);
      }
      // No lit reference point (a light shut in a closed mesh): no error to state, not a perfect 0.
      const bool any = se.reachable.samples > 0;
      row["store_relmse"] = any ? fmt(se.reachable.relmse) : "";
      row["store_relmse_trimmed"] = any ? fmt(se.reachable.relmse_trimmed) : "";
      row["store_bias"] = any ? fmt(se.reachable.bias) : "";
      row["store_bias_interior"] = any ? fmt(se.bias_interior) : "";
      row["store_bias_edges"] = any ? fmt(se.bias_edges) : "";
      row["store_points"] = std::to_string(se.reachable.samples);
      row["store_unreachable"] = std::to_string(se.unreachable);
      row["store_leak"] = fmt(se.leak);
    }
    seed_estimates = std::move(est);
  }
  row["experiment"] = cfg.name;
  row["scene"] = s.scene_name;
  row["store"] = run.store;
  row["engine"] = engine_of(any);
  row["params"] = run.params_text;
  for (const auto& [name, value] : params_of(any)) row["param_" + name] = value;
  row["pipeline"] = run.pipeline;
  row["seed"] = std::to_string(run.seed);
  row["threads"] = std::to_string(s.threads);
  row["commit"] = s.commit;
  row["machine"] = s.machine;
  row["config"] = fs::relative(fs::absolute(cfg.path), s.root).string();
  row["run_index"] = std::to_string(run.index);
  row["repeat"] = std::to_string(run.repeat);
  row["round"] = std::to_string(run.round);
  row["tracer"] = cfg.tracer;
  row["render_mode"] = render_mode_name(cfg.render);
  row["width"] = std::to_string(s.width);
  row["height"] = std::to_string(s.height);
  row["spp"] = std::to_string(run.spp);
  row["gather_rays"] = std::to_string(cfg.render == RenderKind::final_gather ? run.gather_rays : 0);
  row["photons_emitted"] = std::to_string(run.emitted);
  row["photons_stored"] = std::to_string(r.build.photons_stored);
  row["trace_s"] = fmt(r.trace_s);
  row["build_s"] = fmt(r.build.build_s);
  row["render_s"] = fmt(r.gather.render_s);
  row["queries"] = std::to_string(r.gather.queries);
  row["ns_per_query"] = fmt(r.gather.ns_per_query());
  row["memory_bytes"] = std::to_string(r.build.memory_bytes);
  row["rss_before_bytes"] = std::to_string(r.rss_before);
  row["rss_peak_bytes"] = r.rss_peak ? std::to_string(r.rss_peak) : "";
  row["reference"] = s.reference ? fs::proximate(s.reference_path, s.root).string() : "";
  row["reference_key"] = s.reference ? s.reference_key : "";
  row["reference_noise"] = s.reference ? fmt(s.reference_noise) : "";
  row["quick"] = s.quick ? "1" : "0";
  row["detail"] = r.build.detail;
  return row;
}

void run_sweep(Session& s, const ExperimentArgs& args, SweepStatus& status);

int run(const ExperimentArgs& args) {
  Session s;
  s.cfg = load_config(args.config, args.sets);
  ExperimentConfig& cfg = s.cfg;
  if (args.quick) {
    make_quick(cfg);
    cfg.effective_toml = "# run with --quick: photons, image, gather rays and reference samples cut (config.cpp)\n" +
                         cfg.effective_toml;
  }
  if (args.threads >= 0) cfg.threads = args.threads;
  s.threads = cfg.threads > 0 ? cfg.threads : default_threads();
  if (args.dry_run) {  // the expanded sweep, validated, before any file is touched
    for (const ExpandedRun& r : cfg.runs)
      if (r.index % args.shards == args.shard)
        std::printf("run %zu: store=%s params=%s pipeline=%s emitted=%zu seed=%llu spp=%d gather_rays=%d repeat=%d round=%d\n", r.index,
                    r.store.c_str(), r.params_text.empty() ? "(defaults)" : r.params_text.c_str(), r.pipeline.c_str(),
                    r.emitted, static_cast<unsigned long long>(r.seed), r.spp, r.gather_rays, r.repeat, r.round);
    return 0;
  }
  s.root = OCTGI_SOURCE_DIR;
  // --quick runs are smoke runs: they go to results/quick/ (or --out) and their rows say so,
  // so they never replace real results. The reference cache follows the output: beside an
  // --out or quick folder, results/reference otherwise; OCTGI_REFERENCE_CACHE overrides both.
  s.quick = args.quick;
  const std::string default_out = s.root + (args.quick ? "/results/quick/" : "/results/") + cfg.name;
  s.out = !args.out.empty() ? args.out : !cfg.output_dir.empty() && !args.quick ? cfg.output_dir : default_out;
  const char* cache_env = std::getenv("OCTGI_REFERENCE_CACHE");
  s.reference_dir = cache_env && *cache_env ? std::string(cache_env)
                    : (!args.out.empty() || args.quick) ? (fs::path(s.out).parent_path() / "reference").string()
                                                        : s.root + "/results/reference";
  std::size_t shard_runs = 0;
  for (const ExpandedRun& r : cfg.runs) shard_runs += r.index % args.shards == args.shard;
  // Before any compute: the folder must take files, and until the last row it is marked unfinished.
  SweepStatus status(s.out, cfg.path, shard_runs);
  try {
    run_sweep(s, args, status);
  } catch (const std::exception& e) {
    status.failed(e.what());
    throw;
  }
  status.complete();
  return 0;
}

void run_sweep(Session& s, const ExperimentArgs& args, SweepStatus& status) {
  ExperimentConfig& cfg = s.cfg;
  const auto load_t0 = std::chrono::steady_clock::now();
  s.scene = load_scene(cfg.scene_path);
  const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - load_t0).count();
  if (cfg.render != RenderKind::none || !cfg.runs.empty()) s.scene.require_lights();
  s.width = cfg.width > 0 ? cfg.width : s.scene.camera.width;
  s.height = cfg.height > 0 ? cfg.height : s.scene.camera.height;
  const AnyTracer tracer = make_tracer(cfg.tracer, s.scene);
  const EmbreeTracer ref_tracer(s.scene);
  s.scene_name = fs::path(cfg.scene_path).stem().string();
  s.commit = source_commit();
  s.machine = machine_name();
  std::fprintf(stderr, "%s: %zu triangles (scene loaded in %.2f s), %zu runs (shard %zu/%zu), %d threads, output %s\n",
               cfg.name.c_str(), s.scene.triangles.size(), load_s, cfg.runs.size(), args.shard, args.shards, s.threads,
               s.out.c_str());
  // The config this folder's rows came from, overrides applied.
  write_text_atomic(s.out + "/config.toml", cfg.effective_toml);

  prepare_reference(s, ref_tracer);
  if (cfg.store_error_points > 0) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto count = static_cast<std::size_t>(cfg.store_error_points);
    s.ref_points = cfg.store_error_at == "gather_hits"
                       ? reference_points_at(s.scene, ref_tracer, gather_hit_points(s.scene, ref_tracer, s.width, s.height, count, cfg.seed, s.threads),
                                             cfg.store_error_samples, cfg.seed, s.threads)
                       : reference_points(s.scene, ref_tracer, count, cfg.store_error_samples, cfg.seed, s.threads);
    std::fprintf(stderr, "store error: %zu reference points (%s), %d samples each: %.1f s\n", s.ref_points.size(),
                 cfg.store_error_at.c_str(), cfg.store_error_samples,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }

  CsvTable csv(csv_columns());
  const std::string csv_path = s.out + "/runs.csv";
  std::printf("%-4s %-15s %-22s %9s %9s %8s %8s %8s %9s %10s %8s\n", "run", "store", "params", "emitted", "stored",
              "trace_s", "build_s", "render_s", "ns/query", "memory_MB", "relMSE");
  Progress sweep("sweep", status.planned(), "runs");  // rate and ETA over the runs (terminals only)
  for (const ExpandedRun& run : cfg.runs) {
    if (run.index % args.shards != args.shard) continue;
    AnyStore any = make_store(run.store, run.params);
    const RunResult r = execute(s, run, any, tracer);
    StoreEstimates est;
    const auto row = record(s, run, any, r, est);
    csv.add(row);
    csv.write(csv_path);
    status.run_done();
    if (!s.ref_points.empty()) add_seed_estimates(s, run, row, est);
    std::printf("%-4zu %-15s %-22.22s %9zu %9zu %8.2f %8.2f %8.2f %9.0f %10.1f %8s\n", run.index, run.store.c_str(),
                run.params_text.c_str(), run.emitted, r.build.photons_stored, r.trace_s, r.build.build_s,
                r.gather.render_s, r.gather.ns_per_query(), r.build.memory_bytes / 1048576.0,
                row.count("relmse") ? row.at("relmse").c_str() : "-");
    std::fflush(stdout);
    sweep.add(1);
  }
  sweep.finish();
  if (!csv.rows()) csv.write(csv_path);  // no run in this shard: still a valid, header-only CSV
  std::printf("wrote %s\n", csv_path.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  ExperimentArgs a;
  if (const int rc = parse_experiment_args(argc, argv, a); rc >= 0) return rc;
  try {
    return run(a);
  } catch (const InputError& e) {
    std::fprintf(stderr, "run_experiment: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "run_experiment: %s: %s\n", a.config.c_str(), e.what());
    return 1;
  }
}
