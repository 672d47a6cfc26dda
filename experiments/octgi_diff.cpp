// octgi_diff A.exr B.exr [--mask-emitters SCENE] [--map OUT.png]: the project's image error of A
// against B as the reference (experiments/lib/metrics.h, the same code as run_experiment's
// columns): relMSE, trimmed relMSE, bias, RMSE, SMAPE, black pixels; optionally the scene's
// emitters masked (its camera, at the images' resolution) and a false-colour error map.
// Exit 0 after printing, 2 on a bad command line or images of different sizes, 1 on a bad file.
#include <cstdio>
#include <string>

#include "experiments/lib/command_line.h"
#include "experiments/lib/metrics.h"
#include "experiments/render/image_io.h"
#include "tracer/accel/tracer.h"
#include "tracer/core/error.h"

using namespace octgi;

int main(int argc, char** argv) {
  std::string a_path, b_path, scene_path, map_path;
  CLI::App app{"Image error of A against B (the reference), as the experiments measure it.\n"
               "Example: octgi_diff results/final_gather/images/2_octree_splat.exr results/reference/R.exr --map /tmp/err.png",
               "octgi_diff"};
  app.add_option("A", a_path, "image to judge (.exr)");
  app.add_option("B", b_path, "reference (.exr)");
  app.add_option("--mask-emitters", scene_path, "leave out pixels that see the scene's lights (its camera)");
  app.add_option("--map", map_path, "write a false-colour error map (PNG): log10 of the pixel's relMSE term, -4..0");
  if (const int rc = parse_command_line(app, argc, argv); rc >= 0) return rc;
  if (a_path.empty() || b_path.empty()) {
    std::fprintf(stderr, "octgi_diff: A and B are required (see octgi_diff --help)\n");
    return 2;
  }
  try {
    const Image a = read_exr(a_path), b = read_exr(b_path);
    if (a.width != b.width || a.height != b.height) {
      std::fprintf(stderr, "octgi_diff: sizes differ: %s is %dx%d, %s is %dx%d\n", a_path.c_str(), a.width, a.height,
                   b_path.c_str(), b.width, b.height);
      return 2;
    }
    std::vector<std::uint8_t> mask;
    if (!scene_path.empty()) {
      const Scene scene = load_scene(scene_path);
      const AnyTracer tracer = make_tracer("embree", scene);
      with_tracer(tracer, [&](const auto& tr) { mask = emitter_mask(scene, tr, a.width, a.height); });
    }
    const ImageError e = image_error(a, b, mask);
    std::printf("pixels %zu (masked %zu)\nrelmse %.6g\nrelmse_trimmed %.6g\nbias %+.6g\nrmse %.6g\nsmape %.6g\nblack_pixels %zu\n",
                e.pixels, a.pixels.size() - e.pixels, e.relmse, e.relmse_trimmed, e.bias, e.rmse, e.smape,
                black_where_lit(a, b, 1, mask));
    if (!map_path.empty()) {
      write_png(error_map(a, b, mask), map_path);
      std::printf("map %s\n", map_path.c_str());
    }
  } catch (const std::exception& e) {  // InputError (a bad file) included
    std::fprintf(stderr, "octgi_diff: %s\n", e.what());
    return 1;
  }
  return 0;
}
