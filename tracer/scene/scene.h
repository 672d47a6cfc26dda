// Scene: flat triangle arrays with per-triangle Lambertian materials, area and point lights,
// and a pinhole camera; loaded from a TOML scene file that names OBJ/PLY meshes.
// Degenerate triangles (zero area, or thinner than float precision can resolve) are dropped
// at load and counted. Area lights are sampled by emitted power over a CDF: O(log n) per sample.
#pragma once
#include <string>
#include <vector>

#include "tracer/core/math.h"

namespace octgi {

struct Material {
  std::string name;
  Rgb albedo{0.8f};
  Rgb emission{0.0f};  // radiance leaving the front (winding-normal) side
  bool emissive() const { return emission.r > 0 || emission.g > 0 || emission.b > 0; }
};

struct PointLight {
  vec3 position;
  Rgb intensity;  // W/sr per channel
};

struct Camera {
  vec3 eye{0.0f}, look_at{0.0f, 0.0f, 1.0f}, up{0.0f, 1.0f, 0.0f};
  float fov_deg = 45.0f;  // vertical
  int width = 512, height = 512;

  // Ray through image position (px, py) in pixels, y down; direction normalized. Inline, as
  // direction(): the gatherer computes one per pixel sample, next to a packet trace of 16 (a
  // call was 8% of it).
  Ray generate(float px, float py) const { return Ray{eye, direction(px, py), 0.0f, kInf}; }
  // generate()'s direction alone: a caller filling an array of rays stores the fields in place
  // (a whole Ray built on the stack and copied stalled on store forwarding, 13% of a pixel).
  vec3 direction(float px, float py) const {
    const float aspect = static_cast<float>(width) / static_cast<float>(height);
    const float sx = (2.0f * px / static_cast<float>(width) - 1.0f) * tan_half_ * aspect;
    const float sy = (2.0f * py / static_cast<float>(height) - 1.0f) * tan_half_;
    // glm::normalize's own operations (v times 1 / sqrt(v . v)), written out so that a loop over
    // a block's pixels vectorizes (glm's is an out-of-line call).
    const vec3 v = forward_ + sx * right_ + sy * down_;
    return v * (1.0f / std::sqrt(glm::dot(v, v)));
  }
  void prepare();  // derive the basis below from eye, look_at, up, fov
  vec3 forward_{0, 0, 1}, right_{1, 0, 0}, down_{0, -1, 0};
  float tan_half_ = 1.0f;
};

struct Triangle {
  vec3 v0, v1, v2;
};

struct AreaLightSample {
  vec3 position;
  vec3 normal;     // front side, the side that emits
  Rgb emission;
  float pdf_area;  // probability density per unit area, including the triangle choice
};

struct Scene {
  std::string source;                  // scene file path, for messages
  std::vector<Triangle> triangles;
  std::vector<vec3> normals;           // unit geometric normals, winding order
  std::vector<std::uint32_t> material_of;
  std::vector<Material> materials;
  std::vector<PointLight> point_lights;
  Camera camera;
  Aabb bounds;
  std::size_t dropped_degenerate = 0;

  // Area lights: emissive triangles and their CDF by power (area * luminance(emission)).
  std::vector<std::uint32_t> emitters;
  std::vector<float> emitter_cdf;
  std::vector<float> emitter_pdf_area;  // per triangle: density of sample_area_light, 0 if not emissive
  float emitter_area_total = 0.0f;

  const Material& material(std::uint32_t prim) const { return materials[material_of[prim]]; }
  vec3 point(std::uint32_t prim, float u, float v) const {
    const Triangle& t = triangles[prim];
    return t.v0 * (1.0f - u - v) + t.v1 * u + t.v2 * v;
  }
  float triangle_area(std::uint32_t prim) const;
  bool has_lights() const { return !emitters.empty() || !point_lights.empty(); }
  // Total emitted power of area lights (front side only) and point lights, W per channel.
  Rgb area_light_power() const;
  Rgb point_light_power() const;
  AreaLightSample sample_area_light(float u_pick, float u1, float u2) const;

  // Appends a triangle; returns false (and counts it) if it is degenerate.
  bool add_triangle(const Triangle& t, std::uint32_t material);
  // Computes bounds and the emitter CDF; call once after all triangles are added.
  void finalize();
  // Throws InputError naming the scene file if a renderer cannot use this scene.
  void require_lights() const;
  // Throws InputError if a coordinate or the total emitted power is beyond what float
  // arithmetic carries (tracer/core/checked_number.h); finalize() calls it.
  void check_limits() const;
};

// Loads a TOML scene file (format documented in experiments/scenes/README.md).
Scene load_scene(const std::string& path);

}  // namespace octgi
