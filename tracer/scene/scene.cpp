// Scene construction and light sampling; see scene.h. Loading: scene_file.cpp.
#include "tracer/scene/scene.h"

#include "tracer/core/checked_number.h"
#include "tracer/core/error.h"

namespace octgi {

void Camera::prepare() {
  vec3 f = look_at - eye;
  float len = glm::length(f);
  forward_ = f / len;
  right_ = glm::normalize(glm::cross(forward_, up));
  down_ = glm::cross(forward_, right_);  // right-handed: right x forward = up
  tan_half_ = std::tan(glm::radians(fov_deg) * 0.5f);
}

float Scene::triangle_area(std::uint32_t prim) const {
  const Triangle& t = triangles[prim];
  return 0.5f * glm::length(glm::cross(t.v1 - t.v0, t.v2 - t.v0));
}

bool Scene::add_triangle(const Triangle& t, std::uint32_t material) {
  // Computed in double so the degeneracy test itself cannot produce NaN or lose thin triangles.
  dvec3 a(t.v0), b(t.v1), c(t.v2);
  dvec3 n = glm::cross(b - a, c - a);
  double twice_area = glm::length(n);
  double longest = std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)});
  // Altitude below ~1e-6 of the longest edge is beyond what float barycentrics can resolve.
  if (!(twice_area > 0.0) || twice_area < 1e-6 * longest * longest) {
    ++dropped_degenerate;
    return false;
  }
  triangles.push_back(t);
  normals.push_back(vec3(n / twice_area));
  material_of.push_back(material);
  return true;
}

void Scene::finalize() {
  bounds = Aabb{};
  for (const Triangle& t : triangles) {
    bounds.extend(t.v0);
    bounds.extend(t.v1);
    bounds.extend(t.v2);
  }
  for (const PointLight& l : point_lights) bounds.extend(l.position);
  check_limits();
  emitters.clear();
  emitter_cdf.clear();
  emitter_area_total = 0.0f;
  double acc = 0.0;
  std::vector<double> cdf;
  for (std::uint32_t i = 0; i < triangles.size(); ++i) {
    const Material& m = material(i);
    if (!m.emissive()) continue;
    emitters.push_back(i);
    acc += static_cast<double>(triangle_area(i)) * std::max(luminance(m.emission), 1e-6f);
    cdf.push_back(acc);
    emitter_area_total += triangle_area(i);
  }
  for (double c : cdf) emitter_cdf.push_back(static_cast<float>(c / acc));
  if (!emitter_cdf.empty()) emitter_cdf.back() = 1.0f;
  emitter_pdf_area.assign(triangles.size(), 0.0f);
  for (std::size_t k = 0; k < emitters.size(); ++k)
    emitter_pdf_area[emitters[k]] = (emitter_cdf[k] - (k > 0 ? emitter_cdf[k - 1] : 0.0f)) / triangle_area(emitters[k]);
  camera.prepare();
}

// The physical and numerical limits of kMaxCoordinate and kMaxTotalPower (checked_number.h),
// checked on the assembled scene (after transforms, whichever loader made it), in double.
void Scene::check_limits() const {
  const auto beyond = [](const vec3& v) { return !(max_abs(v) <= kMaxCoordinate); };
  const std::string limit = "beyond the supported coordinate range |x| <= " + number_text(kMaxCoordinate);
  if (!triangles.empty() && (beyond(bounds.lo) || beyond(bounds.hi)))
    throw InputError(source, 0, "mesh", "vertex or light coordinates reach " +
                                            number_text(std::fmax(max_abs(bounds.lo), max_abs(bounds.hi))) +
                                            ", " + limit);
  if (beyond(camera.eye) || beyond(camera.look_at)) throw InputError(source, 0, "camera", "eye or look_at " + limit);
  dvec3 power(0.0);
  for (std::uint32_t i = 0; i < triangles.size(); ++i)
    if (material(i).emissive()) power += dvec3(material(i).emission) * (kPi * static_cast<double>(triangle_area(i)));
  for (const PointLight& l : point_lights) power += dvec3(l.intensity) * (4.0 * kPi);
  const double most = std::max({power.x, power.y, power.z});
  if (!(most <= kMaxTotalPower))
    throw InputError(source, 0, "light", "total emitted power " + number_text(most) + " W exceeds the supported " +
                                             number_text(kMaxTotalPower) + " W (photon powers and image sums must stay finite)");
}

Rgb Scene::area_light_power() const {
  Rgb p(0.0f);
  for (std::uint32_t e : emitters) p += material(e).emission * (kPi * triangle_area(e));
  return p;
}

Rgb Scene::point_light_power() const {
  Rgb p(0.0f);
  for (const PointLight& l : point_lights) p += l.intensity * (4.0f * kPi);
  return p;
}

AreaLightSample Scene::sample_area_light(float u_pick, float u1, float u2) const {
  auto it = std::upper_bound(emitter_cdf.begin(), emitter_cdf.end(), u_pick);
  std::size_t k = std::min<std::size_t>(it - emitter_cdf.begin(), emitters.size() - 1);
  float p_pick = emitter_cdf[k] - (k > 0 ? emitter_cdf[k - 1] : 0.0f);
  std::uint32_t prim = emitters[k];
  float b1, b2;
  uniform_triangle(u1, u2, b1, b2);
  return AreaLightSample{point(prim, b1, b2), normals[prim], material(prim).emission,
                         p_pick / triangle_area(prim)};
}

void Scene::require_lights() const {
  if (!has_lights())
    throw InputError(source, 0, "light", "scene has no light (no emissive material, no point_light)");
  // Photons pick a light by luminance: zero total luminance would make that choice 0/0.
  if (!(luminance(area_light_power()) + luminance(point_light_power()) > 0.0f))
    throw InputError(source, 0, "light", "the scene's lights emit no power (zero intensity or zero-luminance emission)");
}

}  // namespace octgi
