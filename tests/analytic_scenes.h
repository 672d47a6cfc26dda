// Analytic scenes shared by store tests:
//   point_light_plane: a point light of intensity I at height h over a large black (albedo 0)
//     square, so only direct photons exist and E(x) = I h / r^3 exactly;
//   furnace: a closed cube whose walls all emit Le (inward) with albedo rho, where the
//     irradiance is pi Le / (1 - rho) everywhere.
#pragma once
#include <vector>

#include "tests/test_util.h"
#include "tracer/photons/photon_tracer.h"
#include "tracer/accel/tracer.h"

namespace octgi::test {

struct PointLightPlane {
  Scene scene;
  float height = 1.0f, intensity = 1.0f, half_size = 10.0f;
  float exact(const vec3& x) const {
    float r = glm::length(vec3(0, height, 0) - x);
    return intensity * height / (r * r * r);
  }
};

inline PointLightPlane point_light_plane() {
  PointLightPlane p;
  p.scene.materials.push_back(Material{"black", Rgb(0.0f), Rgb(0.0f)});
  const float s = p.half_size;
  add_quad(p.scene, vec3(-s, 0, -s), vec3(-s, 0, s), vec3(s, 0, s), vec3(s, 0, -s), 0);  // normal +y
  p.scene.point_lights.push_back(PointLight{vec3(0, p.height, 0), Rgb(p.intensity)});
  p.scene.camera.eye = vec3(0, 3, -3);
  p.scene.camera.look_at = vec3(0);
  p.scene.finalize();
  return p;
}

struct Furnace {
  Scene scene;
  float le = 1.0f, rho = 0.5f;
  float exact() const { return kPi * le / (1.0f - rho); }
  // Distance from x to the nearest cube edge line (within its face).
  static float edge_distance(const vec3& x) {
    vec3 d = glm::min(x, vec3(1.0f) - x);  // distance to each pair of faces
    // On a face one component is ~0; the edge distance is the smaller of the other two.
    float a[3] = {d.x, d.y, d.z};
    std::sort(a, a + 3);
    return a[1];
  }
};

inline Furnace furnace(float le = 1.0f, float rho = 0.5f) {
  Furnace f;
  f.le = le;
  f.rho = rho;
  f.scene.materials.push_back(Material{"wall", Rgb(rho), Rgb(le)});
  add_inward_box(f.scene, vec3(0.0f), vec3(1.0f), 0);
  f.scene.camera.eye = vec3(0.5f, 0.5f, 0.1f);
  f.scene.camera.look_at = vec3(0.5f, 0.5f, 1.0f);
  f.scene.camera.fov_deg = 60.0f;
  f.scene.finalize();
  return f;
}

// Query points on the furnace walls: uniformly random on the six faces, with the inward normal.
struct SurfacePointSample {
  vec3 position, normal;
};
inline std::vector<SurfacePointSample> furnace_points(std::size_t n, std::uint64_t seed) {
  std::vector<SurfacePointSample> out;
  for (std::size_t i = 0; i < n; ++i) {
    Pcg32 rng(seed, i);
    int face = static_cast<int>(rng.uniform() * 6.0f) % 6;
    int axis = face / 2;
    vec3 p(rng.uniform(), rng.uniform(), rng.uniform());
    p[axis] = face % 2 ? 1.0f : 0.0f;
    vec3 n(0.0f);
    n[axis] = face % 2 ? -1.0f : 1.0f;
    out.push_back({p, n});
  }
  return out;
}

}  // namespace octgi::test
