// bench_stores: every irradiance store on the same photons and the same query points.
// Photons are traced once on the scene (default cornell_bunnies, about 3M stored); the query
// points are the hit points of a small final gather, recorded in gather order. Each store is
// built, then queried over all points on one thread, in each of several rounds (best kept).
//   bench_stores [--csv] [--voxelize] [--scene FILE] [--emitted N] [--threads N] [--tracer NAME]
//                [--only STORE,STORE] [--rounds N] [--same-build] [--min-pass-ms N] [--floor] [--list-stores] [--help]
// Every store is built and queried in each of N rounds (default 3), in turn; best times kept.
// A round's time is the mean of passes spanning about `--min-pass-ms` (default 100) and the best
// is taken chunk by chunk, so that fast and slow stores are sampled alike (PathTimes).
// `--same-build` builds each store once and runs the N rounds' query passes over the kept stores.
// `--floor` adds the row memory_floor/random_line: one cold random line read per point (bench/memory_floor.h).
// `--csv --voxelize` prints voxelize_s,triangles,depth,voxels,threads for depths 8..11.
// `--save-queries FILE` writes the recorded gather hits; `--load-queries FILE` uses a file's
// points instead of recording (experiments/lib/query_points.h).
// `--csv` prints one row per store and engine; without it Google Benchmark runs the query loops.
// trace_s + build_s is the store's whole photon phase (see the column notes in results/README.md).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "experiments/lib/command_line.h"
#include "experiments/lib/provenance.h"
#include "experiments/lib/query_points.h"
#include "experiments/lib/store_table.h"
#include "bench/memory_floor.h"
#include "experiments/render/gather.h"
#include "tracer/photons/photon_tracer.h"

using namespace octgi;

namespace {

// Gather rays per pixel sample when recording the query points, and so the batch size: the
// experiments' final-gather configs use 64 (experiments/configs/final_gather.toml).
constexpr int kGatherRays = 64;

struct Options {
  std::string scene = std::string(OCTGI_SOURCE_DIR) + "/experiments/scenes/cornell_bunnies.toml";
  std::size_t emitted = 900000;
  int threads = 1;
  std::string tracer = "kd_wald";
  int query_image = 48;  // final gather of query_image^2 pixels x kGatherRays rays records the points
  bool csv = false;
  bool voxelize = false;
  std::string save_queries, load_queries;  // recorded gather hits to / from a file
  std::string only;                        // comma-separated store names; empty: all
  int rounds = 3;                          // builds and query passes per store, interleaved; best kept
  int min_pass_ms = 100;                   // a round's pass repeated to about this span (PathTimes)
  bool same_build = false;                 // each store built once, then `rounds` interleaved query passes
  bool memory_floor = false;               // also time MemoryFloor in every round (row memory_floor/random_line)
  std::string ratio_to;                    // STORE/ENGINE the per-round ratios divide by; empty: the first row
};

constexpr std::uint64_t kPhotonSeed = 1;

struct Workload {
  Scene scene;
  PhotonList photons;
  PhotonStats photon_stats;
  std::vector<QueryPoint> queries;
};

Workload make_workload(const Options& opt) {
  Workload w;
  w.scene = load_scene(opt.scene);
  AnyTracer tracer = make_tracer(opt.tracer, w.scene);
  with_tracer(tracer, [&](const auto& tr) {
    PhotonParams pp;
    pp.emitted = opt.emitted;
    pp.seed = kPhotonSeed;
    pp.threads = opt.threads;
    // The trace is timed over `rounds` repetitions (identical photons each time), best kept:
    // it is part of every store's photon phase, so its noise would enter every ratio.
    for (int round = 0; round < std::max(1, opt.rounds); ++round) {
      PhotonStats st;
      w.photons = trace_photon_list(w.scene, tr, pp, &st);
      if (round == 0 || st.seconds < w.photon_stats.seconds) w.photon_stats = st;
    }
    KdKnnStore none;
    none.build(w.scene, {}, KdKnnParams{});
    GatherParams gp;
    gp.width = gp.height = opt.query_image;
    gp.gather_rays = kGatherRays;
    gp.record_every = 1;
    gp.progress = false;
    if (!opt.load_queries.empty()) w.queries = read_query_points(opt.load_queries);
    else render_gather(w.scene, tr, none, gp, nullptr, &w.queries);
  });
  if (!opt.save_queries.empty()) write_query_points(opt.save_queries, w.queries);
  return w;
}

// Before every timed pass: read a buffer several times the last-level cache, so the pass starts
// with none of the store's lines cached. Every pass reads the same points, and without this a
// pass found the lines the one before it had brought into the 32 MiB L3: octree_splat depth 9
// packed, batched right after its single pass, ran in 0.86x the time of a pass after this (median
// of 11 rounds, 0.65-1.02), and the store at the end of one round and the start of the next ran
// twice in a row. The gatherer's hits do not repeat, so a warm pass measures nothing it does.
void evict_caches() {
  static const std::vector<std::uint64_t> buffer = [] {
    const std::size_t bytes = std::max<std::size_t>(std::size_t{128} << 20, 4 * last_level_cache_bytes());
    return std::vector<std::uint64_t>(bytes / sizeof(std::uint64_t), 1);  // written: real pages, not the zero page
  }();
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < buffer.size(); i += 64 / sizeof(std::uint64_t)) sum += buffer[i];
  asm volatile("" : : "r"(sum));  // keep the reads
}

// A timed pass over all n points (after evict_caches), in chunks of `chunk` consecutive points
// with one clock read between chunks: span(first, end) queries points [first, end), and
// chunk_s[k] is chunk k's time; returns the pass time.
template <class Span>
double time_in_chunks(std::size_t n, std::size_t chunk, std::vector<double>& chunk_s, Span&& span) {
  evict_caches();
  chunk_s.clear();
  auto t0 = std::chrono::steady_clock::now();
  const auto start = t0;
  for (std::size_t first = 0; first < n; first += chunk) {
    span(first, std::min(n, first + chunk));
    const auto t1 = std::chrono::steady_clock::now();
    chunk_s.push_back(std::chrono::duration<double>(t1 - t0).count());
    t0 = t1;
  }
  return std::chrono::duration<double>(t0 - start).count();
}

// One query at a time, the store's lookup mode chosen once for the pass (with_single_lookup).
template <class S>
double time_queries(const S& store, const std::vector<QueryPoint>& q, std::size_t chunk, std::vector<double>& chunk_s,
                    double& checksum) {
  Rgb sum(0.0f);
  double s = 0;
  auto pass = [&](const auto& lookup) {
    s = time_in_chunks(q.size(), chunk, chunk_s, [&](std::size_t first, std::size_t end) {
      for (std::size_t i = first; i < end; ++i) sum += lookup(q[i].position, q[i].normal);
    });
  };
  if constexpr (IrradianceStore<S>) with_single_lookup(store, pass);
  else pass([&store](const vec3& x, const vec3& n) { return store.irradiance(x, n); });  // MemoryFloor
  checksum = luminance(sum);
  return s;
}

// The gatherer's batching: consecutive recorded points in batches of one pixel sample's
// gather rays, through query_batch (the store's batch path where it has one). `chunk` is a
// multiple of the batch, so the batches are those of one unchunked pass.
template <class S>
double time_batched(const S& store, const std::vector<QueryPoint>& q, std::size_t chunk, std::vector<double>& chunk_s,
                    double& checksum) {
  constexpr std::size_t kBatch = kGatherRays;
  Rgb out[kBatch];
  Rgb sum(0.0f);
  const double s = time_in_chunks(q.size(), chunk, chunk_s, [&](std::size_t first, std::size_t end) {
    for (std::size_t i = first; i < end; i += kBatch) {
      const std::size_t n = std::min(kBatch, end - i);
      if constexpr (IrradianceStore<S>) query_batch(store, q.data() + i, out, n);
      else store.irradiance_batch(q.data() + i, out, n);  // MemoryFloor
      for (std::size_t k = 0; k < n; ++k) sum += out[k];
    }
  });
  checksum = luminance(sum);
  return s;
}

// One store's timings on one path (single or batched), sampled so that stores of very
// different speed are timed alike. This machine's speed flips within milliseconds (octree_splat
// depth 9 packed, consecutive 8 ms passes: 9-16 ms, two states), so a pass of 8 ms samples one
// moment and a pass of 130 ms (kd_precomputed) an average over many; best-of-rounds then
// favoured the short pass and per-round ratios paired a moment with an average. So:
// * a round's time is the mean of `repeats` passes (each after evict_caches) whose timed sum
//   spans about --min-pass-ms: every store's round is an average over the same length of time;
// * the best time is, chunk by chunk (consecutive points spanning about kChunkSeconds), the
//   fastest of the rounds' first passes, summed: the fastest moments at one granularity and one
//   number of samples for every store.
// The first pass (not counted) sets `repeats` and `chunk`.
struct PathTimes {
  static constexpr double kChunkSeconds = 0.004;
  static constexpr int kMaxRepeats = 64;
  std::size_t chunk = 0;  // 0: not yet calibrated
  int repeats = 1;
  std::vector<double> round_s, best_chunk_s, scratch;

  template <class Pass>  // pass(chunk, chunk_s) -> the pass time
  void round(std::size_t queries, std::size_t multiple, double min_seconds, Pass&& pass) {
    if (chunk == 0) {
      const double t = std::max(pass(queries, scratch), 1e-9);
      repeats = static_cast<int>(std::clamp(std::ceil(min_seconds / t), 1.0, static_cast<double>(kMaxRepeats)));
      const double wanted = std::round(static_cast<double>(queries) * kChunkSeconds / t / static_cast<double>(multiple));
      chunk = multiple * static_cast<std::size_t>(std::clamp(wanted, 1.0, static_cast<double>(queries)));
    }
    double total = pass(chunk, scratch);
    if (best_chunk_s.empty()) best_chunk_s = scratch;
    for (std::size_t k = 0; k < scratch.size(); ++k) best_chunk_s[k] = std::min(best_chunk_s[k], scratch[k]);
    for (int r = 1; r < repeats; ++r) total += pass(chunk, scratch);
    round_s.push_back(total / repeats);
  }
  double best() const {
    double sum = 0;
    for (const double t : best_chunk_s) sum += t;
    return sum;
  }
};

// The stores and configurations to measure: every registered store's bench_variants
// (stores/store_list.h), those named by --only; an unknown name is an error.
std::vector<BenchVariant> selected_variants(const Options& opt) {
  std::vector<BenchVariant> all = bench_variants_of_all(), out;
  if (opt.only.empty()) return all;
  std::string rest = opt.only;
  std::vector<std::string> names;
  for (std::size_t start = 0; start <= rest.size();) {
    const std::size_t comma = std::min(rest.find(',', start), rest.size());
    names.push_back(rest.substr(start, comma - start));
    start = comma + 1;
  }
  for (const std::string& n : names) {
    const auto& known = store_names();
    if (std::find(known.begin(), known.end(), n) == known.end())
      throw std::invalid_argument("--only: unknown store '" + n + "' (valid: " + store_names_text() + ")");
    std::size_t found = 0;
    for (const BenchVariant& v : all)
      if (v.store == n) ++found;
    if (!found) throw std::invalid_argument("--only: store '" + n + "' declares no benchmark variants");
  }
  for (const BenchVariant& v : all)
    if (std::find(names.begin(), names.end(), v.store) != names.end()) out.push_back(v);
  return out;
}

// The row --ratio-to names (STORE/ENGINE, one of the rows), or the first row.
std::size_t ratio_reference(const std::vector<std::string>& rows, const std::string& name) {
  if (name.empty()) return 0;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i] == name) return i;
  std::string valid;
  for (const std::string& r : rows) valid += (valid.empty() ? "" : ", ") + r;
  throw std::invalid_argument("--ratio-to: '" + name + "' is not a selected store/engine (selected: " + valid + ")");
}

// --voxelize: voxelization time of the scene at depths 8..11 on opt.threads threads (best of 3).
int run_voxelize(const Options& opt) {
  Scene scene = load_scene(opt.scene);
  const std::string stamp = provenance_columns(opt.scene, kPhotonSeed);  // on every row
  std::printf("voxelize_s,triangles,depth,voxels,threads,commit,scene,seed\n");
  for (int depth = 8; depth <= 11; ++depth) {
    double best = kInf;
    VoxelizeStats st;
    for (int rep = 0; rep < 3; ++rep) {
      VoxelOctree octree;
      st = octree.build(scene, VoxelizeParams{depth, false, opt.threads});
      best = std::min(best, st.seconds);
    }
    std::printf("%.4f,%zu,%d,%zu,%d,%s\n", best, st.triangles, depth, st.voxels, opt.threads, stamp.c_str());
    std::fflush(stdout);
  }
  return 0;
}

int run_csv(const Options& opt) {
  const std::vector<BenchVariant> selected = selected_variants(opt);  // before the photons: a bad name fails at once
  std::vector<std::string> row_names;  // STORE/ENGINE per row: the selected, then the floor's
  for (const BenchVariant& v : selected) row_names.push_back(v.store + "/" + v.engine);
  if (opt.memory_floor) row_names.push_back("memory_floor/random_line");
  const std::size_t ref = ratio_reference(row_names, opt.ratio_to);
  Workload w = make_workload(opt);
  const std::string stamp = provenance_columns(opt.scene, kPhotonSeed);  // on every row
  // ns_per_query is the store's faster path: one query at a time, or the gatherer's batches
  // through query_batch (both columns follow). Every store gets the same batches; a store
  // without a batch path loops over them, which may be slower than its plain loop.
  std::printf("store,engine,photons_emitted,photons_stored,queries,ns_per_query,ns_per_query_single,ns_per_query_batched,"
              "trace_s,build_s,"
              "memory_bytes,bytes_per_photon,threads,checksum,rounds,builds,ratio_to,single_vs_ratio_to,batched_vs_ratio_to,"
              "single_vs_ratio_to_min,single_vs_ratio_to_max,batched_vs_ratio_to_min,batched_vs_ratio_to_max,"
              "single_repeats,batched_repeats,detail,commit,scene,seed\n");
  // Rounds over all stores in turn (this VM's speed drifts by tens of percent over minutes),
  // keeping each store's best build and best query times; rows printed after the last round.
  // By default every round builds each store anew, so the build times are best-of-rounds too;
  // but each build also places the store's memory anew, and on this VM that alone moved a
  // store's best query time by up to 1.55x between processes. --same-build builds each store
  // once and keeps all of them, then runs the rounds' query passes over them in turn, the order
  // reversed every other round: query times of different stores are then compared on the same
  // memory, interleaved (build_s is the one build's).
  // Each round's pass times (PathTimes): a row gives its best, and the median over rounds of its
  // ratio to the ratio_to row's time in the same round (both on the machine of those seconds).
  struct StorePasses {
    BuildStats build;
    double checksum = 0;
    PathTimes single, batched;
  };
  const BuildContext ctx{opt.threads};
  std::vector<StorePasses> passes(row_names.size());
  std::vector<AnyStore> kept;
  const double min_pass_s = 1e-3 * opt.min_pass_ms;
  auto query_pass = [&](std::size_t i, auto& s) {
    double checksum = 0, checksum_batched = 0;
    StorePasses& p = passes[i];
    p.single.round(w.queries.size(), 1, min_pass_s,
                   [&](std::size_t chunk, std::vector<double>& t) { return time_queries(s, w.queries, chunk, t, checksum); });
    p.batched.round(w.queries.size(), kGatherRays, min_pass_s,
                    [&](std::size_t chunk, std::vector<double>& t) { return time_batched(s, w.queries, chunk, t, checksum_batched); });
    if (checksum_batched != checksum)
      std::fprintf(stderr, "bench_stores: %s batch and single answers differ\n", row_names[i].c_str());
    p.checksum = checksum;
  };
  const int rounds = std::max(1, opt.rounds);
  std::optional<MemoryFloor> memory_floor;  // --floor: timed at the start of every round, before the stores
  if (opt.memory_floor) passes[selected.size()].build.memory_bytes = memory_floor.emplace().memory_bytes();
  auto floor_pass = [&] {
    if (memory_floor) query_pass(selected.size(), *memory_floor);
  };
  if (opt.same_build) {
    for (std::size_t i = 0; i < selected.size(); ++i) {
      kept.push_back(selected[i].make());
      with_store(kept.back(), [&](auto& s, auto& params) { passes[i].build = s.build(w.scene, w.photons, params, ctx); });
    }
    for (int round = 0; round < rounds; ++round) {
      floor_pass();
      for (std::size_t k = 0; k < selected.size(); ++k) {
        const std::size_t i = round % 2 == 0 ? k : selected.size() - 1 - k;
        with_store(kept[i], [&](auto& s, auto&) { query_pass(i, s); });
      }
    }
  } else {
    for (int round = 0; round < rounds; ++round) {
      floor_pass();
      for (std::size_t i = 0; i < selected.size(); ++i) {
        AnyStore store = selected[i].make();
        with_store(store, [&](auto& s, auto& params) {
          BuildStats b = s.build(w.scene, w.photons, params, ctx);
          if (round == 0 || b.build_s < passes[i].build.build_s) passes[i].build = b;
          query_pass(i, s);
        });
      }
    }
  }
  // Round by round a / b, sorted: a row gives their median and their spread (lowest, highest).
  auto round_ratios = [](const std::vector<double>& a, const std::vector<double>& b) {
    std::vector<double> r(a.size());
    for (std::size_t k = 0; k < a.size(); ++k) r[k] = a[k] / b[k];
    std::sort(r.begin(), r.end());
    return r;
  };
  auto median = [](const std::vector<double>& r) { return r.size() % 2 ? r[r.size() / 2] : 0.5 * (r[r.size() / 2 - 1] + r[r.size() / 2]); };
  const std::string& ref_name = row_names[ref];
  for (std::size_t i = 0; i < row_names.size(); ++i) {
    const std::string store = row_names[i].substr(0, row_names[i].find('/')), engine = row_names[i].substr(store.size() + 1);
    const BuildStats& b = passes[i].build;
    const double single = passes[i].single.best(), batched = passes[i].batched.best();
    const std::vector<double> single_r = round_ratios(passes[i].single.round_s, passes[ref].single.round_s),
                              batched_r = round_ratios(passes[i].batched.round_s, passes[ref].batched.round_s);
    std::printf("%s,%s,%zu,%zu,%zu,%.1f,%.1f,%.1f,%.3f,%.3f,%zu,%.1f,%d,%.6g,%d,%s,%s,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%d,%s,%s\n", store.c_str(),
                engine.c_str(), w.photon_stats.emitted, b.photons_stored, w.queries.size(),
                1e9 * std::min(single, batched) / w.queries.size(), 1e9 * single / w.queries.size(), 1e9 * batched / w.queries.size(), w.photon_stats.seconds,
                b.build_s, b.memory_bytes, static_cast<double>(b.memory_bytes) / std::max<std::size_t>(1, b.photons_stored),
                opt.threads, passes[i].checksum, rounds, opt.same_build ? "once" : "every_round", ref_name.c_str(),
                median(single_r), median(batched_r), single_r.front(), single_r.back(), batched_r.front(), batched_r.back(),
                passes[i].single.repeats, passes[i].batched.repeats, b.detail.c_str(), stamp.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  std::vector<std::string> ours;
  std::vector<char*> rest = take_benchmark_flags(argc, argv, ours);
  long long emitted = static_cast<long long>(opt.emitted), threads = opt.threads, rounds = opt.rounds,
            query_image = opt.query_image, min_pass_ms = opt.min_pass_ms;
  bool list_stores = false;
  CLI::App app{"Every irradiance store on the same photons and query points: build time, memory, ns per query.\n"
               "Example: bench_stores --csv --only octree_splat,kd_precomputed --rounds 5\n"
               "Without --csv, Google Benchmark runs the query loops (its --benchmark_* flags pass through).",
               "bench_stores"};
  app.add_flag("--csv", opt.csv, "one CSV row per store and engine on stdout");
  app.add_flag("--voxelize", opt.voxelize, "with --csv: voxelization time at depths 8..11");
  app.add_option("--scene", opt.scene, "scene file")->capture_default_str();
  app.add_option("--emitted", emitted, "photon paths to emit")->check(integer_in(1, 2000000000))->capture_default_str();
  app.add_option("--threads", threads, "threads for tracing and building (queries run on one)")
      ->check(integer_in(1, kMaxThreadsFlag))->capture_default_str();
  app.add_option("--tracer", opt.tracer, "ray tracer")->check(CLI::IsMember(tracer_names()))->capture_default_str();
  app.add_option("--only", opt.only, "comma-separated store names (default: all)");
  app.add_option("--rounds", rounds, "build and query rounds per store, interleaved; best kept")
      ->check(integer_in(1, 1000))->capture_default_str();
  app.add_flag("--same-build", opt.same_build,
               "build each store once and keep all of them; the rounds are interleaved query passes (build_s: the one build)");
  app.add_flag("--floor", opt.memory_floor,
               "also time the memory floor (one random cold line read per point, bench/memory_floor.h) in every round: "
               "row memory_floor/random_line");
  app.add_option("--ratio-to", opt.ratio_to,
                 "STORE/ENGINE whose pass times the per-round ratio columns divide by (default: the first row)");
  app.add_option("--min-pass-ms", min_pass_ms,
                 "a round's query pass is the mean of repeats whose timed sum spans about this long (at most 64; 0: one pass)")
      ->check(integer_in(0, 60000))->capture_default_str();
  app.add_option("--query-image", query_image, "side of the final gather that records the query points")
      ->check(integer_in(1, 4096))->capture_default_str();
  app.add_option("--save-queries", opt.save_queries, "write the recorded query points to FILE");
  app.add_option("--load-queries", opt.load_queries, "use FILE's query points instead of recording");
  app.add_flag("--list-stores", list_stores, "print each store and its benchmark engines, one per line");
  if (const int rc = parse_command_line(app, ours); rc >= 0) return rc;
  int bench_argc = static_cast<int>(rest.size());  // Google Benchmark's flags, checked before any work
  benchmark::Initialize(&bench_argc, rest.data());
  if (benchmark::ReportUnrecognizedArguments(bench_argc, rest.data())) return 2;
  opt.emitted = static_cast<std::size_t>(emitted);
  opt.threads = static_cast<int>(threads);
  opt.rounds = static_cast<int>(rounds);
  opt.query_image = static_cast<int>(query_image);
  opt.min_pass_ms = static_cast<int>(min_pass_ms);
  if (list_stores) {
    for (const BenchVariant& v : bench_variants_of_all()) std::printf("%s/%s\n", v.store.c_str(), v.engine.c_str());
    return 0;
  }
  try {
    if (opt.csv && opt.voxelize) return run_voxelize(opt);
    if (opt.csv) return run_csv(opt);
    const std::vector<BenchVariant> selected = selected_variants(opt);
    static Workload w = make_workload(opt);
    for (const BenchVariant& run : selected) {
      auto store = std::make_shared<AnyStore>(run.make());
      with_store(*store, [&](auto& s, auto& params) { s.build(w.scene, w.photons, params, BuildContext{opt.threads}); });
      benchmark::RegisterBenchmark((run.store + "/" + run.engine).c_str(), [store](benchmark::State& st) {
        for (auto _ : st)
          with_store(*store, [&](auto& s, auto&) {
            for (const QueryPoint& p : w.queries) benchmark::DoNotOptimize(s.irradiance(p.position, p.normal));
          });
        st.counters["ns/query"] = benchmark::Counter(static_cast<double>(w.queries.size()) * st.iterations(),
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
      })->Unit(benchmark::kMillisecond);
    }
    benchmark::RunSpecifiedBenchmarks();
  } catch (const std::invalid_argument& e) {  // a bad --only name, found before any work
    std::fprintf(stderr, "bench_stores: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_stores: %s\n", e.what());
    return 1;
  }
  return 0;
}
