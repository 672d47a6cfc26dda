// render SCENE.toml [--tracer NAME] [--spp N] [--out FILE.png]: direct lighting of a scene with
// any tracer. The quick look at a scene before photons and stores are involved.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "tracer/core/error.h"
#include "experiments/render/image_io.h"
#include "experiments/render/lighting.h"
#include "tracer/core/parallel.h"
#include "tracer/core/progress.h"

using namespace octgi;

int main(int argc, char** argv) {
  std::string scene_path, tracer_name = "kd_wald", out = "results/render.png";
  int spp = 4;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--tracer" && i + 1 < argc) tracer_name = argv[++i];
    else if (a == "--spp" && i + 1 < argc) spp = std::atoi(argv[++i]);
    else if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a[0] != '-') scene_path = a;
    else { std::fprintf(stderr, "render: unknown option %s\n", a.c_str()); return 2; }
  }
  if (scene_path.empty()) {
    std::fprintf(stderr, "usage: render SCENE.toml [--tracer kd_wald|kd_mt|embree] [--spp N] [--out FILE.png]\n");
    return 2;
  }
  try {
    Scene scene = load_scene(scene_path);
    scene.require_lights();
    AnyTracer tracer = make_tracer(tracer_name, scene);
    const Camera& cam = scene.camera;
    Image img(cam.width, cam.height);
    auto t0 = std::chrono::steady_clock::now();
    with_tracer(tracer, [&](const auto& tr) {
      Progress progress("render", static_cast<std::size_t>(cam.height), "rows");
      parallel_for(cam.height, default_threads(), 1, [&](std::size_t y0, std::size_t y1, int) {
        for (std::size_t y = y0; y < y1; ++y) {
          for (int x = 0; x < cam.width; ++x) {
            Pcg32 rng(1, y * cam.width + x);
            Rgb sum(0.0f);
            for (int s = 0; s < spp; ++s) {
              Ray r = cam.generate(x + rng.uniform(), y + rng.uniform());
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
