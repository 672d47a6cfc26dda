// render SCENE.toml [--tracer NAME] [--spp N] [--threads N] [--out FILE.png]: direct lighting of a scene with
// any tracer. The quick look at a scene before photons and stores are involved.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "experiments/lib/command_line.h"
#include "tracer/core/error.h"
#include "experiments/render/image_io.h"
#include "experiments/render/lighting.h"
#include "tracer/core/parallel.h"
#include "tracer/core/progress.h"

using namespace octgi;

int main(int argc, char** argv) {
  std::string scene_path, tracer_name = "kd_wald", out = "results/render.png";
  long long spp = 4, threads = 0;
  CLI::App app{"Direct lighting of a scene with any tracer: the quick look before photons and stores.\n"
               "Example: render experiments/scenes/cornell.toml --spp 16 --out /tmp/cornell.png", "render"};
  // Not ->required(): CLI11 would report a missing SCENE before an unknown flag.
  app.add_option("SCENE", scene_path, "scene file (.toml, experiments/scenes/README.md)");
  app.add_option("--tracer", tracer_name, "ray tracer")->check(CLI::IsMember(tracer_names()))->capture_default_str();
  app.add_option("--spp", spp, "samples per pixel")->check(integer_in(1, 1LL << 20))->capture_default_str();
  app.add_option("--threads", threads, "threads, 0: all cores")->check(integer_in(0, kMaxThreadsFlag))->capture_default_str();
  app.add_option("--out", out, "PNG to write (atomically)")->capture_default_str();
  if (const int rc = parse_command_line(app, argc, argv); rc >= 0) return rc;
  if (scene_path.empty()) {
    std::fprintf(stderr, "render: SCENE is required (see render --help)\n");
    return 2;
  }
  const int thread_count = threads > 0 ? static_cast<int>(threads) : default_threads();
  try {
    Scene scene = load_scene(scene_path);
    scene.require_lights();
    AnyTracer tracer = make_tracer(tracer_name, scene);
    const Camera& cam = scene.camera;
    Image img(cam.width, cam.height);
    auto t0 = std::chrono::steady_clock::now();
    with_tracer(tracer, [&](const auto& tr) {
      Progress progress("render", static_cast<std::size_t>(cam.height), "rows");
      parallel_for(cam.height, thread_count, 1, [&](std::size_t y0, std::size_t y1, int) {
        for (std::size_t y = y0; y < y1; ++y) {
          for (int x = 0; x < cam.width; ++x) {
            Pcg32 rng(1, y * cam.width + x);
            Rgb sum(0.0f);
            for (long long s = 0; s < spp; ++s) {
              const float jitter_y = rng.uniform(), jitter_x = rng.uniform();  // g++'s order, stated (not as arguments)
              Ray r = cam.generate(x + jitter_x, y + jitter_y);
              Hit h = tr.intersect(r);
              if (!h.found()) continue;
              SurfacePoint sp = surface_at(scene, r, h);
              const Material& m = scene.material(h.prim);
              if (sp.front) sum += m.emission;
              sum += m.albedo / kPi * direct_irradiance(scene, tr, sp, rng, 1);
            }
            img.at(x, static_cast<int>(y)) = sum / static_cast<float>(spp);
          }
          progress.add(1);
        }
      });
    });
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    write_png(img, out);
    std::printf("%s: %zu triangles (%zu degenerate dropped), %s, %dx%d, %.2f s -> %s\n", scene_path.c_str(),
                scene.triangles.size(), scene.dropped_degenerate, tracer_name.c_str(), cam.width, cam.height,
                secs, out.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "render: %s\n", e.what());
    return 1;
  }
  return 0;
}
