// bench_tracers: build time, memory and rays/s of every tracer on one scene, same rays, same
// process. `--csv` prints the machine-readable summary (one row per tracer, ray kind, thread
// count; rows kd_wald_scalar and kd_mt_scalar for the kd-trees without packets; ray kind
// primary_packet: the primary rays traced 16 at a time through intersect_packet, for the
// tracers that have it, against the same rays one by one in the same 4x4-block order;
// primary_eye: the same packets culled by the eye's windows (EyeCullingTracer, eye_windows.h),
// the table's build (once a render in the gatherer) inside every pass's time; the
// triangle-test microbenchmark); without it, Google Benchmark runs the same
// workloads as registered benchmarks.
//   bench_tracers [--csv] [--scene FILE] [--gather N] [--primary WxH]
// Triangle-test microbenchmark: the (ray, triangle) pairs kd_wald's traversal actually tests on
// the gather rays, replayed through both tests on identical pairs.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "experiments/lib/command_line.h"
#include "experiments/lib/provenance.h"
#include "experiments/lib/ray_sets.h"
#include "tracer/core/parallel.h"
#include "tracer/accel/tracer.h"

using namespace octgi;

namespace {

constexpr std::uint64_t kGatherSeed = 7;

struct Options {
  std::string scene = std::string(OCTGI_SOURCE_DIR) + "/experiments/scenes/cornell_bunnies.toml";
  std::size_t gather = 1000000;
  int primary_w = 1024, primary_h = 1024;
  bool csv = false;
};

template <class T>
double trace_all(const T& tracer, const std::vector<Ray>& rays, int threads, std::size_t* hits = nullptr) {
  std::atomic<std::size_t> hit_count{0};
  auto t0 = std::chrono::steady_clock::now();
  parallel_for(rays.size(), threads, 4096, [&](std::size_t b, std::size_t e, int) {
    std::size_t h = 0;
    for (std::size_t i = b; i < e; ++i) h += tracer.intersect(rays[i]).found();
    hit_count += h;
  });
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (hits) *hits = hit_count;
  return s;
}

// The blocks of 16 rays through intersect_packet (PacketTracer) as the gatherer traces them;
// with `camera` (the blocks' camera), culled by its eye's windows, built inside the time.
template <class T>
double trace_packets(const T& tracer, const RayBlocks& blocks, int threads, std::size_t* hits = nullptr,
                     const Scene* scene = nullptr, const Camera* camera = nullptr) {
  std::atomic<std::size_t> hit_count{0};
  auto t0 = std::chrono::steady_clock::now();
  EyeWindows windows;
  const EyeWindows* eye = nullptr;
  if constexpr (EyeCullingTracer<T>) {
    if (camera) windows = tracer.eye_windows(scene->triangles, *camera, threads), eye = &windows;
  }
  parallel_for(blocks.start.size() - 1, threads, 256, [&](std::size_t b, std::size_t e, int) {
    std::size_t h = 0;
    Hit out[kRayPacket];
    for (std::size_t i = b; i < e; ++i) {
      const int n = static_cast<int>(blocks.start[i + 1] - blocks.start[i]);
      tracer.intersect_packet(blocks.rays.data() + blocks.start[i], out, n, eye);
      for (int l = 0; l < n; ++l) h += out[l].found();
    }
    hit_count += h;
  });
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (hits) *hits = hit_count;
  return s;
}

struct TestPairs {
  std::vector<std::uint32_t> ray;
  std::vector<std::uint32_t> prim;
};

TestPairs tested_pairs(const KdWaldScalarTracer& kd, const std::vector<Ray>& rays, std::size_t max_pairs) {
  TestPairs p;
  for (std::uint32_t i = 0; i < rays.size() && p.ray.size() < max_pairs; ++i)
    kd.for_each_tested(rays[i], [&](const WaldTriangle& r) {
      p.ray.push_back(i);
      p.prim.push_back(r.primitive());
    });
  return p;
}

// Replays the recorded pairs (with each ray's running closest hit) in cache-resident blocks
// (16384 pairs, about 1.5 MB), each block a few times, so the figure is the test's own cost,
// not memory bandwidth. Each pair's record, ray and "first test of this ray" flag sit together
// in one array: a single stream, so no address aliasing between separate arrays (which made
// the rates jump by 30% from run to run with the heap layout).
template <class Test, bool kEarlyExit>
double time_triangle_test(const Scene& scene, const std::vector<Ray>& rays, const TestPairs& pairs, std::size_t& hits,
                          std::size_t& tests) {
  constexpr std::size_t kBlock = 16384, kRepeats = 4;  // too long for the branch predictor to learn
  const std::size_t n = std::min<std::size_t>(pairs.prim.size(), 32 * kBlock);
  struct Item {
    typename Test::Record rec;
    float o[3], d[3], tmin, tmax;
    bool first;  // first test of its ray in a block: the running hit restarts
  };
  std::vector<Item> items(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Ray& r = rays[pairs.ray[i]];
    items[i] = Item{Test::make(scene.triangles[pairs.prim[i]], pairs.prim[i]),
                    {r.origin.x, r.origin.y, r.origin.z},
                    {r.dir.x, r.dir.y, r.dir.z},
                    r.tmin,
                    r.tmax,
                    i % kBlock == 0 || pairs.ray[i] != pairs.ray[i - 1]};
  }
  hits = tests = 0;
  auto t0 = std::chrono::steady_clock::now();
  for (std::size_t b = 0; b < n; b += kBlock) {
    const std::size_t e = std::min(n, b + kBlock);
    for (std::size_t rep = 0; rep < kRepeats; ++rep) {
      Hit h;  // carried along a ray's consecutive pairs, as in the traversal
      for (std::size_t i = b; i < e; ++i) {
        const Item& it = items[i];
        if (it.first) h = Hit{it.tmax};
        if constexpr (kEarlyExit) hits += Test::intersect_early(it.rec, it.o, it.d, it.tmin, h);
        else hits += Test::intersect(it.rec, it.o, it.d, it.tmin, h);
      }
      tests += e - b;
    }
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int run_csv(const Options& opt) {
  Scene scene = load_scene(opt.scene);
  // Primary rays in the gatherer's 4x4 blocks, for single rays and packets alike.
  const RayBlocks blocks = primary_ray_blocks(scene, opt.primary_w, opt.primary_h);
  const std::vector<Ray>& primary = blocks.rays;
  std::vector<Ray> gather = gather_rays(scene, opt.gather, kGatherSeed);
  const std::string stamp = provenance_columns(opt.scene, kGatherSeed);  // on every row
  std::printf("tracer,ray_kind,threads,mrays_per_s,build_s,bytes_per_triangle,rays,hits,triangles,commit,scene,seed\n");
  const double tris = static_cast<double>(scene.triangles.size());
  // All tracers built first (registered ones, then the scalar kd-trees: what packets buy), then
  // timed in 5 rounds, each round every tracer, kind and thread count in turn, best of each:
  // this VM's speed drifts over minutes, and interleaving keeps the ratios fair.
  std::vector<std::string> names = tracer_names();
  std::vector<AnyTracer> tracers;
  for (const std::string& name : names) tracers.push_back(make_tracer(name, scene));
  KdWaldScalarTracer wald_scalar(scene);
  KdMtScalarTracer mt_scalar(scene);
  names.push_back("kd_wald_scalar");
  names.push_back("kd_mt_scalar");
  auto with_any = [&](std::size_t t, auto&& f) {
    if (t < tracers.size()) return with_tracer(tracers[t], f);
    if (t == tracers.size()) return f(wald_scalar);
    return f(mt_scalar);
  };
  constexpr int kKinds = 4;
  const char* kinds[kKinds] = {"primary", "gather", "primary_packet", "primary_eye"};
  Camera blocks_camera = scene.camera;  // primary_ray_blocks' camera
  blocks_camera.width = opt.primary_w, blocks_camera.height = opt.primary_h;
  blocks_camera.prepare();
  std::vector<double> best(names.size() * kKinds * 3, kInf);  // [tracer][kind][threads]
  std::vector<std::size_t> hits(names.size() * kKinds, 0);
  // Kind 2 exists only for packet tracers, kind 3 for those with eye windows; -1 where not.
  auto time_kind = [&](const auto& tr, int kind, int threads, std::size_t* h) -> double {
    using T = std::decay_t<decltype(tr)>;
    if (kind == 2) {
      if constexpr (PacketTracer<T>) return trace_packets(tr, blocks, threads, h);
      else return -1.0;
    }
    if (kind == 3) {
      if constexpr (EyeCullingTracer<T>) return trace_packets(tr, blocks, threads, h, &scene, &blocks_camera);
      else return -1.0;
    }
    return trace_all(tr, kind == 0 ? primary : gather, threads, h);
  };
  for (std::size_t t = 0; t < names.size(); ++t)
    with_any(t, [&](const auto& tr) {  // warm pages once
      for (int kind = 0; kind < kKinds; ++kind) time_kind(tr, kind, 1, nullptr);
    });
  for (int round = 0; round < 5; ++round)
    for (std::size_t t = 0; t < names.size(); ++t)
      for (int kind = 0; kind < kKinds; ++kind)
        for (int threads : {1, 2})
          with_any(t, [&](const auto& tr) {
            double& b = best[(t * kKinds + kind) * 3 + threads];
            const double s = time_kind(tr, kind, threads, &hits[t * kKinds + kind]);
            if (s >= 0) b = std::min(b, s);
          });
  for (std::size_t t = 0; t < names.size(); ++t)
    with_any(t, [&](const auto& tr) {
      for (int kind = 0; kind < kKinds; ++kind) {
        const auto& rays = kind == 1 ? gather : primary;
        for (int threads : {1, 2}) {
          const double b = best[(t * kKinds + kind) * 3 + threads];
          if (b == kInf) continue;  // no packets in this tracer
          std::printf("%s,%s,%d,%.4f,%.4f,%.1f,%zu,%zu,%zu,%s\n", names[t].c_str(), kinds[kind], threads,
                      rays.size() / b * 1e-6, tr.build_seconds(), tr.memory_bytes() / tris, rays.size(),
                      hits[t * kKinds + kind], scene.triangles.size(), stamp.c_str());
        }
      }
    });
  std::fflush(stdout);
  // Triangle-test microbenchmark on the pairs traversal really tests.
  KdWaldScalarTracer kd(scene);
  TestPairs pairs = tested_pairs(kd, gather, 32 * 16384);
  // Each test in both forms (one combined branch; the published early exits), the four timings
  // interleaved over 5 rounds (this VM's speed drifts), best of each; the row of each test is
  // its faster form.
  struct Form {
    double seconds = kInf;
    std::size_t hits = 0, tests = 0;
    void keep(double s) { seconds = std::min(seconds, s); }
  };
  auto row = [&](const char* test, const Form& a, const Form& b) {
    const Form& f = a.seconds <= b.seconds ? a : b;
    std::printf("%s,triangle_test,1,%.4f,0,0,%zu,%zu,%zu,%s\n", test, f.tests / f.seconds * 1e-6, f.tests, f.hits,
                scene.triangles.size(), stamp.c_str());
    std::fprintf(stderr, "%s: combined branch %.1f M/s, early exit %.1f M/s\n", test, a.tests / a.seconds * 1e-6,
                 b.tests / b.seconds * 1e-6);
  };
  Form wc, we, mc, me;
  for (int round = 0; round < 5; ++round) {
    wc.keep(time_triangle_test<WaldTest, false>(scene, gather, pairs, wc.hits, wc.tests));
    mc.keep(time_triangle_test<MtTest, false>(scene, gather, pairs, mc.hits, mc.tests));
    we.keep(time_triangle_test<WaldTest, true>(scene, gather, pairs, we.hits, we.tests));
    me.keep(time_triangle_test<MtTest, true>(scene, gather, pairs, me.hits, me.tests));
  }
  row("wald_test", wc, we);
  row("mt_test", mc, me);
  return 0;
}

// Google Benchmark registration: the same workloads, one benchmark per tracer and kind.
struct Fixture {
  Scene scene;
  std::vector<Ray> primary, gather;
  std::vector<AnyTracer> tracers;
  static Fixture& get(const Options& opt) {
    static Fixture f = [&] {
      Fixture x;
      x.scene = load_scene(opt.scene);
      x.primary = primary_rays(x.scene, opt.primary_w, opt.primary_h);
      x.gather = gather_rays(x.scene, opt.gather, kGatherSeed);
      for (const auto& n : tracer_names()) x.tracers.push_back(make_tracer(n, x.scene));
      return x;
    }();
    return f;
  }
};

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  std::vector<std::string> ours;
  std::vector<char*> rest = take_benchmark_flags(argc, argv, ours);
  long long gather = static_cast<long long>(opt.gather);
  std::string primary = "1024x1024";
  CLI::App app{"Build time, memory and rays/s of every tracer on one scene, the same rays in one process.\n"
               "Example: bench_tracers --csv --gather 200000 --primary 512x512\n"
               "Without --csv, Google Benchmark runs the workloads (its --benchmark_* flags pass through).",
               "bench_tracers"};
  app.add_flag("--csv", opt.csv, "the machine-readable summary on stdout");
  app.add_option("--scene", opt.scene, "scene file")->capture_default_str();
  app.add_option("--gather", gather, "gather rays")->check(integer_in(1, 1000000000))->capture_default_str();
  app.add_option("--primary", primary, "primary ray image, WxH")->capture_default_str();
  if (const int rc = parse_command_line(app, ours); rc >= 0) return rc;
  int bench_argc = static_cast<int>(rest.size());  // Google Benchmark's flags, checked before any work
  benchmark::Initialize(&bench_argc, rest.data());
  if (benchmark::ReportUnrecognizedArguments(bench_argc, rest.data())) return 2;
  opt.gather = static_cast<std::size_t>(gather);
  char tail = 0;
  if (std::sscanf(primary.c_str(), "%dx%d%c", &opt.primary_w, &opt.primary_h, &tail) != 2 || opt.primary_w < 1 ||
      opt.primary_h < 1 || opt.primary_w > 16384 || opt.primary_h > 16384) {
    std::fprintf(stderr, "bench_tracers: --primary wants WxH with 1 <= W, H <= 16384, got '%s'\n", primary.c_str());
    return 2;
  }
  try {
    if (opt.csv) return run_csv(opt);
    for (std::size_t t = 0; t < tracer_names().size(); ++t)
      for (int kind = 0; kind < 2; ++kind)
        for (int threads : {1, 2}) {
          std::string label = tracer_names()[t] + (kind == 0 ? "/primary/" : "/gather/") + std::to_string(threads) + "t";
          benchmark::RegisterBenchmark(label.c_str(), [t, kind, threads, opt](benchmark::State& st) {
            Fixture& f = Fixture::get(opt);
            const auto& rays = kind == 0 ? f.primary : f.gather;
            with_tracer(f.tracers[t], [&](const auto& tr) {
              for (auto _ : st) benchmark::DoNotOptimize(trace_all(tr, rays, threads));
              st.counters["build_s"] = tr.build_seconds();
              st.counters["bytes/tri"] = static_cast<double>(tr.memory_bytes()) / static_cast<double>(f.scene.triangles.size());
            });
            st.counters["rays/s"] = benchmark::Counter(static_cast<double>(rays.size()) * st.iterations(), benchmark::Counter::kIsRate);
          })->Unit(benchmark::kMillisecond)->UseRealTime();
        }
    benchmark::RunSpecifiedBenchmarks();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_tracers: %s\n", e.what());
    return 1;
  }
  return 0;
}
