// The same Cornell image whether the scene sits at the origin, is translated by 1e5, or scaled by
// 1e-3 or 1e4: ray offsets and triangle tests must not depend on absolute scale.
#include <gtest/gtest.h>

#include "tests/test_util.h"
#include "experiments/render/image_io.h"
#include "experiments/render/lighting.h"

namespace octgi {
namespace {

Scene transformed(const Scene& in, float scale, vec3 translate) {
  Scene s;
  s.materials = in.materials;
  for (std::size_t i = 0; i < in.triangles.size(); ++i) {
    const Triangle& t = in.triangles[i];
    s.add_triangle({t.v0 * scale + translate, t.v1 * scale + translate, t.v2 * scale + translate}, in.material_of[i]);
  }
  s.camera = in.camera;
  s.camera.eye = in.camera.eye * scale + translate;
  s.camera.look_at = in.camera.look_at * scale + translate;
  s.finalize();
  return s;
}

// Direct lighting only, 16 jittered samples per pixel with per-pixel seeds.
template <class T>
Image render_direct(const Scene& s, const T& tracer, int size) {
  Camera cam = s.camera;
  cam.width = cam.height = size;
  cam.prepare();
  Image img(size, size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      Pcg32 rng(5, y * size + x);
      Rgb sum(0.0f);
      for (int k = 0; k < 16; ++k) {
        Ray r = cam.generate(x + rng.uniform(), y + rng.uniform());
        Hit h = tracer.intersect(r);
        if (!h.found()) continue;
        SurfacePoint sp = surface_at(s, r, h);
        const Material& m = s.material(h.prim);
        sum += (sp.front ? m.emission : Rgb(0.0f)) + m.albedo / kPi * direct_irradiance(s, tracer, sp, rng, 1);
      }
      img.at(x, y) = sum / 16.0f;
    }
  return img;
}

double mean_abs_difference(const Image& a, const Image& b) {
  double d = 0, m = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    d += glm::length(a.pixels[i] - b.pixels[i]);
    m += glm::length(b.pixels[i]);
  }
  return d / m;
}

TEST(SceneScale, CornellImageIsTheSameTranslatedOrScaled) {
  Scene base = load_scene(test::scene_path("cornell"));
  KdWaldTracer tracer0(base);
  Image ref = render_direct(base, tracer0, 48);
  struct Case {
    float scale;
    vec3 translate;
  };
  for (Case c : {Case{1.0f, vec3(1e5f)}, Case{1e-3f, vec3(0.0f)}, Case{1e4f, vec3(0.0f)}}) {
    Scene s = transformed(base, c.scale, c.translate);
    KdWaldTracer wald(s);
    KdMtTracer mt(s);
    EmbreeTracer embree(s);
    double dw = mean_abs_difference(render_direct(s, wald, 48), ref);
    double dm = mean_abs_difference(render_direct(s, mt, 48), ref);
    double de = mean_abs_difference(render_direct(s, embree, 48), ref);
    std::printf("scale %g translate %g: relative image difference kd_wald %.4f kd_mt %.4f embree %.4f\n", c.scale,
                c.translate.x, dw, dm, de);
    // Identical samples; differences come only from rounding that flips a few shadow rays
    // and sub-pixel jitter positions. 2% of the image's mean radiance, stated tolerance.
    EXPECT_LT(dw, 0.02);
    EXPECT_LT(dm, 0.02);
  }
}

}  // namespace
}  // namespace octgi
