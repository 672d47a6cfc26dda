// run_experiment CONFIG.toml [--set key=value ...] [--out DIR] [--threads N] [--quick] [--shard I/N]
// Runs every expanded run of an experiment config: traces photons (or splats them while tracing),
// builds the store, renders, measures error against a cached path-traced reference, and writes
// DIR/runs.csv (schema: results/README.md) plus EXR and PNG images, all atomically. Progress on
// stderr (terminals only), a one-screen summary on stdout. Bad input: one line, exit 2.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sys/utsname.h>
#include <unistd.h>

#include "experiments/lib/config.h"
#include "experiments/lib/csv.h"
#include "experiments/lib/provenance.h"
#include "experiments/lib/store_error.h"
#include "tracer/core/error.h"
#include "experiments/lib/metrics.h"
#include "experiments/render/gather.h"
#include "experiments/render/path_tracer.h"
#include "tracer/photons/photon_tracer.h"
#include "tracer/core/progress.h"

using namespace octgi;
namespace fs = std::filesystem;

namespace {

struct Args {
  std::string config;
  std::vector<std::string> sets;
  std::string out;
  int threads = -1;
  bool quick = false;
  std::size_t shard = 0, shards = 1;
};

const std::vector<std::string> kColumns = {
    "experiment", "scene", "store", "engine", "params", "pipeline", "seed", "threads", "commit", "machine", "config",
    "run_index", "repeat", "tracer", "render_mode", "width", "height", "spp", "gather_rays", "photons_emitted",
    "photons_stored", "trace_s", "build_s", "render_s", "queries", "ns_per_query", "memory_bytes", "rmse", "relmse",
    "smape", "store_relmse", "store_bias_interior", "store_bias_edges", "reference", "image", "detail"};

std::string machine_name() {
  utsname u{};
  uname(&u);
  return std::string(u.nodename) + "/" + std::to_string(std::max(1u, std::thread::hardware_concurrency())) + "cpu";
}

Image downscale(const Image& img, int f) {
  if (f <= 1) return img;
  Image out(img.width / f, img.height / f);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      Rgb s(0.0f);
      for (int j = 0; j < f; ++j)
        for (int i = 0; i < f; ++i) s += img.at(x * f + i, y * f + j);
      out.at(x, y) = s / static_cast<float>(f * f);
    }
  return out;
}

// The CSV's engine column: the octree depth for octree stores, the k-NN engine otherwise
// (the Params defaults when the config leaves them out).
std::string engine_of(const ExpandedRun& r) {
  const bool octree = r.store == "octree_splat" || r.store == "kd_to_octree";
  if (r.store == "reference") return "brute";
  auto it = r.params.find(octree ? "depth" : "engine");
  if (octree) return "depth" + (it != r.params.end() ? it->second.text() : std::to_string(OctreeSplatParams{}.depth));
  return it != r.params.end() ? it->second.text() : KdKnnParams{}.engine;
}

int run(const Args& args) {
  ExperimentConfig cfg = load_config(args.config, args.sets);
  if (args.quick) make_quick(cfg);
  if (args.threads >= 0) cfg.threads = args.threads;
  const int threads = cfg.threads > 0 ? cfg.threads : default_threads();
  const std::string root = OCTGI_SOURCE_DIR;
  const std::string out = !args.out.empty() ? args.out : !cfg.output_dir.empty() ? cfg.output_dir : root + "/results/" + cfg.name;
  Scene scene = load_scene(cfg.scene_path);
  if (cfg.render != RenderKind::none || !cfg.runs.empty()) scene.require_lights();
  const int width = cfg.width > 0 ? cfg.width : scene.camera.width;
  const int height = cfg.height > 0 ? cfg.height : scene.camera.height;
  AnyTracer tracer = make_tracer(cfg.tracer, scene);
  EmbreeTracer ref_tracer(scene);
  const std::string scene_name = fs::path(cfg.scene_path).stem().string();
  std::fprintf(stderr, "%s: %zu triangles, %zu runs (shard %zu/%zu), %d threads, output %s\n", cfg.name.c_str(),
               scene.triangles.size(), cfg.runs.size(), args.shard, args.shards, threads, out.c_str());

  // Reference image (cached by scene, resolution, samples and seed).
  std::optional<Image> reference;
  std::vector<std::uint8_t> mask;
  std::string reference_path;
  const bool want_reference = cfg.reference_enabled && (cfg.render == RenderKind::direct_visualization ||
                                                        cfg.render == RenderKind::final_gather || cfg.render == RenderKind::reference);
  const int rw = width / cfg.reference_downscale, rh = height / cfg.reference_downscale;
  if (want_reference) {
    // Cache folder: OCTGI_REFERENCE_CACHE when set (tests use a temp folder), else results/reference.
    const char* cache_env = std::getenv("OCTGI_REFERENCE_CACHE");
    const std::string cache = cache_env && *cache_env ? std::string(cache_env) : root + "/results/reference";
    reference_path = cache + "/" + scene_name + "_" + std::to_string(rw) + "x" + std::to_string(rh) + "_" +
                     std::to_string(cfg.reference_spp) + "spp_seed" + std::to_string(cfg.seed) + ".exr";
    if (fs::exists(reference_path)) {
      reference = read_exr(reference_path);
    } else {
      PathParams pp;
      pp.width = rw;
      pp.height = rh;
      pp.spp = cfg.reference_spp;
      pp.seed = cfg.seed;
      pp.threads = threads;
      double secs = 0;
      reference = render_path_traced(scene, ref_tracer, pp, &secs);
      write_exr(*reference, reference_path);
      write_png(*reference, reference_path.substr(0, reference_path.size() - 4) + ".png");
      std::fprintf(stderr, "reference %dx%d, %d spp: %.1f s -> %s\n", rw, rh, cfg.reference_spp, secs, reference_path.c_str());
    }
    mask = emitter_mask(scene, ref_tracer, rw, rh);
  }
  std::vector<ReferencePoint> ref_points;
  if (cfg.store_error_points > 0)
    ref_points = reference_points(scene, ref_tracer, cfg.store_error_points, cfg.store_error_samples, cfg.seed, threads);

  CsvTable csv(kColumns);
  const std::string csv_path = out + "/runs.csv";
  const std::string commit = source_commit(), machine = machine_name();
  std::printf("%-4s %-15s %-22s %9s %9s %8s %8s %8s %9s %10s %8s\n", "run", "store", "params", "emitted", "stored",
              "trace_s", "build_s", "render_s", "ns/query", "memory_MB", "relMSE");
  std::size_t shard_runs = 0;
  for (const ExpandedRun& r : cfg.runs) shard_runs += r.index % args.shards == args.shard;
  Progress sweep("sweep", shard_runs, "runs");  // rate and ETA over the runs (terminals only)
  std::size_t cached_emitted = 0;
  PhotonList photons;
  PhotonStats photon_stats;
  for (const ExpandedRun& run : cfg.runs) {
    if (run.index % args.shards != args.shard) continue;
    AnyStore any = make_store(run.store, run.params);
    PhotonParams pp;
    pp.emitted = run.emitted;
    pp.seed = cfg.seed;
    pp.threads = threads;
    BuildStats build;
    double trace_s = 0;
    Image img;
    GatherStats gstats;
    with_tracer(tracer, [&](const auto& tr) {
      with_store(any, [&](auto& store, auto& params) {
        using S = std::decay_t<decltype(store)>;
        if constexpr (std::is_same_v<S, OctreeSplatStore>) params.threads = threads;
        if (run.pipeline == "stream") {
          if constexpr (std::is_same_v<S, OctreeSplatStore>) {
            auto t0 = std::chrono::steady_clock::now();
            store.prepare(scene, params);
            trace_photons(scene, tr, pp, [&](PhotonList& chunk) { store.splat(chunk); });
            build = store.finish();
            const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            trace_s = total - build.build_s;  // build_s = voxelize + splat
          }
        } else {
          if (cached_emitted != run.emitted) {
            photons = trace_photon_list(scene, tr, pp, &photon_stats);
            cached_emitted = run.emitted;
          }
          trace_s = photon_stats.seconds;
          build = store.build(scene, photons, params);
        }
        if (cfg.render == RenderKind::direct_visualization || cfg.render == RenderKind::final_gather) {
          GatherParams gp;
          gp.mode = cfg.render == RenderKind::final_gather ? RenderMode::final_gather : RenderMode::direct_visualization;
          gp.width = width;
          gp.height = height;
          gp.spp = cfg.spp;
          gp.gather_rays = cfg.gather_rays;
          gp.direct_samples = cfg.direct_samples;
          gp.seed = cfg.seed;
          gp.threads = threads;
          img = render_gather(scene, tr, store, gp, &gstats);
        }
      });
    });
    if (cfg.render == RenderKind::reference && reference) img = *reference;
    std::map<std::string, std::string> row;
    ImageError err;
    std::string image_rel;
    if (img.width > 0) {
      const std::string stem = "images/" + std::to_string(run.index) + "_" + run.store;
      write_exr(img, out + "/" + stem + ".exr");
      write_png(img, out + "/" + stem + ".png");
      image_rel = stem + ".png";
      if (reference) {
        err = image_error(downscale(img, cfg.reference_downscale), *reference, mask);
        row["rmse"] = fmt(err.rmse);
        row["relmse"] = fmt(err.relmse);
        row["smape"] = fmt(err.smape);
      }
    }
    if (!ref_points.empty()) {
      with_store(any, [&](auto& store, auto&) {
        StoreError se = store_error(store, ref_points);
        row["store_relmse"] = fmt(se.relmse);
        row["store_bias_interior"] = fmt(se.bias_interior);
        row["store_bias_edges"] = fmt(se.bias_edges);
      });
    }
    row["experiment"] = cfg.name;
    row["scene"] = scene_name;
    row["store"] = run.store;
    row["engine"] = engine_of(run);
    row["params"] = run.params_text;
    row["pipeline"] = run.pipeline;
    row["seed"] = std::to_string(cfg.seed);
    row["threads"] = std::to_string(threads);
    row["commit"] = commit;
    row["machine"] = machine;
    row["config"] = fs::relative(fs::absolute(cfg.path), root).string();
    row["run_index"] = std::to_string(run.index);
    row["repeat"] = std::to_string(run.repeat);
    row["tracer"] = cfg.tracer;
    row["render_mode"] = cfg.render == RenderKind::final_gather ? "final_gather"
                         : cfg.render == RenderKind::reference ? "reference"
                         : cfg.render == RenderKind::none      ? "none"
                                                               : "direct_visualization";
    row["width"] = std::to_string(width);
    row["height"] = std::to_string(height);
    row["spp"] = std::to_string(cfg.spp);
    row["gather_rays"] = std::to_string(cfg.render == RenderKind::final_gather ? cfg.gather_rays : 0);
    row["photons_emitted"] = std::to_string(run.emitted);
    row["photons_stored"] = std::to_string(build.photons_stored);
    row["trace_s"] = fmt(trace_s);
    row["build_s"] = fmt(build.build_s);
    row["render_s"] = fmt(gstats.render_s);
    row["queries"] = std::to_string(gstats.queries);
    row["ns_per_query"] = fmt(gstats.ns_per_query());
    row["memory_bytes"] = std::to_string(build.memory_bytes);
    row["reference"] = reference ? fs::proximate(reference_path, root).string() : "";
    row["image"] = image_rel;
    row["detail"] = build.detail;
    csv.add(row);
    csv.write(csv_path);
    std::printf("%-4zu %-15s %-22.22s %9zu %9zu %8.2f %8.2f %8.2f %9.0f %10.1f %8s\n", run.index, run.store.c_str(),
                run.params_text.c_str(), run.emitted, build.photons_stored, trace_s, build.build_s, gstats.render_s,
                gstats.ns_per_query(), build.memory_bytes / 1048576.0, row.count("relmse") ? row["relmse"].c_str() : "-");
    std::fflush(stdout);
    sweep.add(1);
  }
  sweep.finish();
  if (!csv.rows()) csv.write(csv_path);  // no run in this shard: still a valid, header-only CSV
  std::printf("wrote %s\n", csv_path.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  auto usage = [] {
    std::fprintf(stderr,
                 "usage: run_experiment CONFIG.toml [--set key=value ...] [--out DIR] [--threads N] [--quick] [--shard I/N]\n");
    return 2;
  };
  for (int i = 1; i < argc; ++i) {
    std::string s = argv[i];
    if (s == "--set" && i + 1 < argc) a.sets.push_back(argv[++i]);
    else if (s == "--out" && i + 1 < argc) a.out = argv[++i];
    else if (s == "--threads" && i + 1 < argc) a.threads = std::atoi(argv[++i]);
    else if (s == "--quick") a.quick = true;
    else if (s == "--shard" && i + 1 < argc) {
      if (std::sscanf(argv[++i], "%zu/%zu", &a.shard, &a.shards) != 2 || a.shards == 0 || a.shard >= a.shards) {
        std::fprintf(stderr, "run_experiment: --shard wants I/N with 0 <= I < N, got '%s'\n", argv[i]);
        return 2;
      }
    } else if (!s.empty() && s[0] != '-' && a.config.empty()) a.config = s;
    else return usage();
  }
  if (a.config.empty()) return usage();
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
