// The gatherer, templated on a tracer and an irradiance store (DESIGN: the one tracer/store
// boundary). Two modes (Jensen 2001, ch. 9):
//   direct_visualization  L = Le + (albedo/pi) E(x) at the first hit: the photon map itself;
//   final_gather          L = Le + (albedo/pi) [E_direct(x) + (1/N) sum_j albedo(y_j) E(y_j)],
//                         E_direct by light sampling, N cosine-distributed gather rays whose hits
//                         are lit from the store; emitters seen by gather rays are not counted
//                         again (light sampling has them).
// Direct visualization traces 4x4 pixel blocks as packets where the tracer has them
// (PacketTracer: the same hits), culled by the eye's windows where it has those
// (EyeCullingTracer: a table per render, in render_s), and queries each 16x16 tile's hits as one
// batch.
// Pixels: spp stratified jittered samples, gather directions on a Fibonacci lattice with a
// per-pixel Cranley-Patterson shift. Pixel p draws from stream (seed, p): deterministic for any
// thread count. Threads take 16x16 tiles. The gather hits of a pixel sample go to the store as
// one batch (query_batch: overlapped descents where the store offers them, a loop otherwise).
// Queries are counted exactly; their time is measured on every 16th batch (two clock reads,
// clock overhead subtracted) and scaled, so timing does not slow the loop it measures.
#pragma once
#include <atomic>
#include <chrono>
#include <vector>

#include "stores/irradiance_store.h"
#include "experiments/render/image_io.h"
#include "experiments/render/lighting.h"
#include "experiments/render/sampling.h"
#include "tracer/core/parallel.h"
#include "tracer/core/progress.h"

namespace octgi {

enum class RenderMode { direct_visualization, final_gather };

struct GatherParams {
  RenderMode mode = RenderMode::final_gather;
  int width = 0, height = 0;     //!< 0: the scene camera's resolution
  int spp = 1;                   //!< stratified pixel samples
  int gather_rays = 64;          //!< final gather rays per pixel sample
  int direct_samples = 1;        //!< light samples per pixel sample
  std::uint64_t seed = 1;        //!< pixel p uses stream (seed, p)
  int threads = 0;               //!< 0: all cores
  std::size_t record_every = 0;  //!< record every m-th store query point (0: none)
  bool progress = true;
  bool eye_windows = true;       //!< primary packets also cull by eye windows (EyeCullingTracer); false: spheres alone
};

struct GatherStats {
  double render_s = 0;
  std::size_t queries = 0;
  double query_s = 0;  // estimated from the timed sample
  double ns_per_query() const { return queries ? 1e9 * query_s / static_cast<double>(queries) : 0.0; }
};

namespace detail {
inline double clock_overhead_ns() {
  static const double overhead = [] {
    using clk = std::chrono::steady_clock;
    auto t0 = clk::now();
    double sink = 0;
    for (int i = 0; i < 10000; ++i) sink += static_cast<double>((clk::now() - clk::now()).count());
    (void)sink;
    return std::chrono::duration<double, std::nano>(clk::now() - t0).count() / 10000.0 / 2.0;
  }();
  return overhead;
}

}  // namespace detail

template <Tracer T, IrradianceStore S>
Image render_gather(const Scene& scene, const T& tracer, const S& store, const GatherParams& p,
                    GatherStats* stats = nullptr, std::vector<QueryPoint>* recorded = nullptr) {
  Camera cam = scene.camera;
  if (p.width > 0) cam.width = p.width;
  if (p.height > 0) cam.height = p.height;
  cam.prepare();
  if (p.mode == RenderMode::final_gather) scene.require_lights();
  Image img(cam.width, cam.height);
  constexpr int kTile = 16;
  const int tiles_x = (cam.width + kTile - 1) / kTile, tiles_y = (cam.height + kTile - 1) / kTile;
  const std::size_t tiles = static_cast<std::size_t>(tiles_x) * tiles_y;
  std::vector<std::vector<QueryPoint>> tile_records(recorded ? tiles : 0);
  // Per-thread tallies on their own cache lines: shared atomics bumped at every tile made the
  // two threads' tiles wait on each other's writes.
  struct alignas(64) Tally {
    std::size_t queries = 0, timed = 0;
    double ns = 0;
  };
  const double overhead = detail::clock_overhead_ns();
  const int threads = p.threads > 0 ? p.threads : default_threads();
  Progress progress(p.mode == RenderMode::final_gather ? "final gather" : "visualize", tiles, "tiles");
  std::vector<Tally> tally(static_cast<std::size_t>(threads));
  auto t0 = std::chrono::steady_clock::now();
  // The primary packets also cull by the eye's image-plane rectangles where the tracer has
  // them: built once a render, on all threads, and inside render_s.
  EyeWindows eye_windows;
  const EyeWindows* eye = nullptr;
  if constexpr (EyeCullingTracer<T>) {
    if (p.mode == RenderMode::direct_visualization && p.eye_windows) {
      eye_windows = tracer.eye_windows(scene.triangles, cam, threads);
      eye = &eye_windows;
    }
  }

  parallel_for(tiles, threads, 1, [&](std::size_t tb, std::size_t te, int thread) {
    for (std::size_t tile = tb; tile < te; ++tile) {
      std::size_t queries = 0, timed = 0, sample_counter = 0;
      double ns = 0;
      // Queries go to the store in batches (all gather hits of one pixel sample, or a tile's
      // primary hits), so stores with a batch path overlap their memory latency. Every 16th
      // batch is timed, counted from the tile's index on, so a render of one batch a tile still
      // times every 16th tile, and tile 0's first batch always.
      auto query = [&](const QueryPoint* pts, Rgb* out, std::size_t n) {
        if (recorded && p.record_every)
          for (std::size_t i = 0; i < n; ++i)
            if ((queries + i + 1) % p.record_every == 0) tile_records[tile].push_back(pts[i]);
        queries += n;
        if (((tile + ++sample_counter) & 15u) != 1) {
          query_batch(store, pts, out, n);
          return;
        }
        auto a = std::chrono::steady_clock::now();
        query_batch(store, pts, out, n);
        auto b = std::chrono::steady_clock::now();
        ns += std::max(0.0, std::chrono::duration<double, std::nano>(b - a).count() - overhead);
        timed += n;
      };
      thread_local std::vector<QueryPoint> pts;
      thread_local std::vector<Rgb> albedo, answer;
      pts.resize(std::max(kTile * kTile, p.gather_rays));
      albedo.resize(pts.size());
      answer.resize(pts.size());
      const int x0 = static_cast<int>(tile % tiles_x) * kTile, y0 = static_cast<int>(tile / tiles_x) * kTile;
      if (p.mode == RenderMode::direct_visualization) {
        // The tile's 4x4 pixel blocks: each block's primary rays share the eye, so a packet
        // tracer traces them together; the whole tile's hits then go to the store as one batch.
        // Tracing all blocks before querying lets the tracer and the store each run a stretch of
        // their own (their code and data stay warm; this VM has no counters to confirm it) and
        // gives a batching store up to 256 queries in flight: against a batch per block, the
        // visualization took 1.26x (octree descent), 1.33x (packed) and 1.11x (kd_precomputed)
        // as long (Figure 1, 2 threads, median per-round ratio of 21 interleaved rounds). The
        // queries go in the same order as per block.
        // The generators, jitters and directions lane by lane in arrays, so each step is one
        // vector loop (the same operations as Pcg32, stratified_2d and Camera::direction per
        // pixel: a scalar pass over the pixels was a tenth of a visualized pixel).
        constexpr int kBlocks = kTile / 4 * (kTile / 4), kRays = kBlocks * kRayPacket;
        Pcg32Lanes<kRays> rngs;
        int px[kRays], py[kRays], lanes = 0, block_first[kBlocks + 1], blocks = 0;
        for (int by = y0; by < std::min(y0 + kTile, cam.height); by += 4)
          for (int bx = x0; bx < std::min(x0 + kTile, cam.width); bx += 4) {
            block_first[blocks++] = lanes;
            for (int y = by; y < std::min(by + 4, cam.height); ++y)
              for (int x = bx; x < std::min(bx + 4, cam.width); ++x, ++lanes) px[lanes] = x, py[lanes] = y;
          }
        block_first[blocks] = lanes;
        for (int l = 0; l < lanes; ++l) rngs.seed(l, p.seed, static_cast<std::uint64_t>(py[l]) * cam.width + px[l]);
        Rgb sum[kRays], emitted[kRays];
        for (int l = 0; l < lanes; ++l) sum[l] = Rgb(0.0f);
        Ray rays[kRays];
        Hit hits[kRays];
        int lane_of[kRays];
        for (int s = 0; s < p.spp; ++s) {
          alignas(64) float shift_u[kRays], shift_v[kRays], dx[kRays], dy[kRays], dz[kRays];
          rngs.uniform(shift_v, lanes);  // the order the per-pixel code drew them in
          rngs.uniform(shift_u, lanes);
          for (int l = 0; l < lanes; ++l) {
            float ju, jv;
            detail::stratified_2d(s, p.spp, shift_u[l], shift_v[l], ju, jv);
            const vec3 d = cam.direction(static_cast<float>(px[l]) + ju, static_cast<float>(py[l]) + jv);
            dx[l] = d.x, dy[l] = d.y, dz[l] = d.z;
          }
          // A loop of its own: stores into the Ray array would keep the one above from vectorizing.
          for (int l = 0; l < lanes; ++l) {
            rays[l].origin = cam.eye;  // generate()'s ray, field by field
            rays[l].dir = vec3(dx[l], dy[l], dz[l]);
            rays[l].tmin = 0.0f;
            rays[l].tmax = kInf;
          }
          for (int b = 0; b < blocks; ++b) {
            const int first = block_first[b], n = block_first[b + 1] - first;
            if constexpr (PacketTracer<T>) tracer.intersect_packet(rays + first, hits + first, n, eye);
            else for (int l = first; l < first + n; ++l) hits[l] = tracer.intersect(rays[l]);
          }
          std::size_t found = 0;
          for (int l = 0; l < lanes; ++l) {
            if (!hits[l].found()) continue;
            const SurfacePoint sp = surface_at(scene, rays[l], hits[l]);
            const Material& m = scene.material(hits[l].prim);
            emitted[found] = sp.front ? m.emission : Rgb(0.0f);
            albedo[found] = m.albedo;
            lane_of[found] = l;
            pts[found++] = QueryPoint{sp.position, sp.normal};
          }
          if (found) query(pts.data(), answer.data(), found);
          for (std::size_t h = 0; h < found; ++h) sum[lane_of[h]] += emitted[h] + albedo[h] / kPi * answer[h];
        }
        for (int l = 0; l < lanes; ++l) img.at(px[l], py[l]) = sum[l] / static_cast<float>(p.spp);
      } else {
        for (int y = y0; y < std::min(y0 + kTile, cam.height); ++y) {
          for (int x = x0; x < std::min(x0 + kTile, cam.width); ++x) {
            Pcg32 rng(p.seed, static_cast<std::uint64_t>(y) * cam.width + x);
            Rgb sum(0.0f);
            for (int s = 0; s < p.spp; ++s) {
              float ju, jv;
              const float jitter_v = rng.uniform(), jitter_u = rng.uniform();  // the order g++ drew them in
              detail::stratified_2d(s, p.spp, jitter_u, jitter_v, ju, jv);
              Ray ray = cam.generate(static_cast<float>(x) + ju, static_cast<float>(y) + jv);
              Hit hit = tracer.intersect(ray);
              if (!hit.found()) continue;
              const SurfacePoint sp = surface_at(scene, ray, hit);
              const Material& m = scene.material(hit.prim);
              Rgb l = sp.front ? m.emission : Rgb(0.0f);
              Rgb e = direct_irradiance(scene, tracer, sp, rng, p.direct_samples);
              Rgb indirect(0.0f);
              const vec3 origin = offset_origin(sp.position, sp.normal);
              const float shift_u = rng.uniform(), shift_v = rng.uniform();
              std::size_t hits = 0;
              for (int g = 0; g < p.gather_rays; ++g) {
                float u1, u2;
                detail::stratified_2d(g, p.gather_rays, shift_u, shift_v, u1, u2);
                Ray gray{origin, cosine_direction(sp.normal, u1, u2), 0.0f, kInf};
                Hit gh = tracer.intersect(gray);
                if (!gh.found()) continue;
                const SurfacePoint gp = surface_at(scene, gray, gh);
                pts[hits] = QueryPoint{gp.position, gp.normal};
                albedo[hits++] = scene.material(gh.prim).albedo;
              }
              if (hits) query(pts.data(), answer.data(), hits);
              for (std::size_t h = 0; h < hits; ++h) indirect += albedo[h] * answer[h];
              if (p.gather_rays > 0) e += indirect / static_cast<float>(p.gather_rays);
              l += m.albedo / kPi * e;
              sum += l;
            }
            img.at(x, y) = sum / static_cast<float>(p.spp);
          }
        }
      }
      Tally& t = tally[static_cast<std::size_t>(thread)];
      t.queries += queries;
      t.timed += timed;
      t.ns += ns;
      if (p.progress) progress.add(1);
    }
  });
  if (p.progress) progress.finish();
  if (stats) {
    stats->render_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::size_t total_queries = 0, timed_queries = 0;
    double timed_ns = 0;
    for (const Tally& t : tally) total_queries += t.queries, timed_queries += t.timed, timed_ns += t.ns;
    stats->queries = total_queries;
    stats->query_s = timed_queries ? 1e-9 * timed_ns * static_cast<double>(total_queries) /
                                         static_cast<double>(timed_queries)
                                   : 0.0;
  }
  if (recorded) {
    recorded->clear();
    for (auto& r : tile_records) recorded->insert(recorded->end(), r.begin(), r.end());
  }
  return img;
}

}  // namespace octgi
