// Scene loading and light sampling; see scene.h. Scene file format: experiments/scenes/README.md.
#include "tracer/scene/scene.h"

#include <map>
#include <toml++/toml.h>

#include "tracer/core/error.h"
#include "tracer/scene/mesh_io.h"

namespace octgi {

void Camera::prepare() {
  vec3 f = look_at - eye;
  float len = glm::length(f);
  forward_ = f / len;
  right_ = glm::normalize(glm::cross(forward_, up));
  down_ = glm::cross(forward_, right_);  // right-handed: right x forward = up
  tan_half_ = std::tan(glm::radians(fov_deg) * 0.5f);
}

Ray Camera::generate(float px, float py) const {
  float aspect = static_cast<float>(width) / static_cast<float>(height);
  float sx = (2.0f * px / static_cast<float>(width) - 1.0f) * tan_half_ * aspect;
  float sy = (2.0f * py / static_cast<float>(height) - 1.0f) * tan_half_;
  return Ray{eye, glm::normalize(forward_ + sx * right_ + sy * down_), 0.0f, kInf};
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
}

// ---------------------------------------------------------------------------------------------
// TOML loading

namespace {

struct TomlCtx {
  std::string file;
  long line(const toml::node& n) const { return static_cast<long>(n.source().begin.line); }
  [[noreturn]] void fail(const toml::node& n, const std::string& field, const std::string& what) const {
    throw InputError(file, line(n), field, what);
  }
  float number(const toml::node& n, const std::string& field) const {
    if (auto v = n.value<double>(); v && n.is_number()) {
      if (!std::isfinite(*v)) fail(n, field, "NaN or infinite value");
      return static_cast<float>(*v);
    }
    fail(n, field, "expected a number");
  }
  vec3 vector3(const toml::node& n, const std::string& field) const {
    const toml::array* a = n.as_array();
    if (!a || a->size() != 3) fail(n, field, "expected an array of 3 numbers");
    return vec3(number(*a->get(0), field), number(*a->get(1), field), number(*a->get(2), field));
  }
  std::string string(const toml::node& n, const std::string& field) const {
    if (auto s = n.value<std::string>(); s && n.is_string()) return *s;
    fail(n, field, "expected a string");
  }
  void only_keys(const toml::table& t, std::initializer_list<std::string_view> allowed,
                 const std::string& where) const {
    for (auto&& [k, v] : t) {
      bool ok = false;
      for (auto a : allowed) ok |= (k.str() == a);
      if (!ok) fail(v, where + "." + std::string(k.str()), "unknown key");
    }
  }
};

void check_albedo(const TomlCtx& ctx, const toml::node& n, const vec3& a, const std::string& field) {
  for (int i = 0; i < 3; ++i)
    if (a[i] < 0.0f || a[i] > 1.0f) ctx.fail(n, field, "albedo must lie in [0, 1] per channel");
}

glm::mat3 euler_rotation(const vec3& deg) {
  auto rot = [](int axis, float d) {
    float c = std::cos(glm::radians(d)), s = std::sin(glm::radians(d));
    glm::mat3 m(1.0f);
    int a = (axis + 1) % 3, b = (axis + 2) % 3;
    m[a][a] = c; m[b][b] = c; m[a][b] = s; m[b][a] = -s;
    return m;
  };
  return rot(2, deg.z) * rot(1, deg.y) * rot(0, deg.x);
}

}  // namespace

Scene load_scene(const std::string& path) {
  TomlCtx ctx{path};
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::string what(e.description());
    if (what.find("could not be opened") != std::string::npos || what.find("File could not") != std::string::npos)
      throw InputError(path, 0, "file", "cannot open (missing or unreadable)");
    throw InputError(path, static_cast<long>(e.source().begin.line), "toml", what);
  }
  ctx.only_keys(root, {"camera", "material", "mesh", "point_light", "name", "description"}, "scene");
  Scene scene;
  scene.source = path;
  std::string dir = path.find('/') == std::string::npos ? "" : path.substr(0, path.find_last_of('/') + 1);

  // Camera
  const toml::table* cam = root["camera"].as_table();
  if (!cam) throw InputError(path, 0, "camera", "missing [camera] table");
  ctx.only_keys(*cam, {"eye", "look_at", "up", "fov", "resolution"}, "camera");
  auto need = [&](const toml::table& t, const char* key, const std::string& where) -> const toml::node& {
    const toml::node* n = t.get(key);
    if (!n) throw InputError(path, ctx.line(t), where + "." + key, "missing");
    return *n;
  };
  scene.camera.eye = ctx.vector3(need(*cam, "eye", "camera"), "camera.eye");
  scene.camera.look_at = ctx.vector3(need(*cam, "look_at", "camera"), "camera.look_at");
  if (cam->get("up")) scene.camera.up = ctx.vector3(*cam->get("up"), "camera.up");
  scene.camera.fov_deg = ctx.number(need(*cam, "fov", "camera"), "camera.fov");
  if (!(scene.camera.fov_deg > 0.0f && scene.camera.fov_deg < 180.0f))
    ctx.fail(*cam->get("fov"), "camera.fov", "must lie in (0, 180) degrees");
  if (const toml::node* r = cam->get("resolution")) {
    const toml::array* a = r->as_array();
    if (!a || a->size() != 2 || !a->get(0)->is_integer() || !a->get(1)->is_integer())
      ctx.fail(*r, "camera.resolution", "expected [width, height] integers");
    scene.camera.width = static_cast<int>(a->get(0)->value<long>().value());
    scene.camera.height = static_cast<int>(a->get(1)->value<long>().value());
    if (scene.camera.width < 1 || scene.camera.height < 1 || scene.camera.width > 65536 || scene.camera.height > 65536)
      ctx.fail(*r, "camera.resolution", "must lie in [1, 65536]");
  }
  vec3 dir_cam = scene.camera.look_at - scene.camera.eye;
  if (!(glm::length(dir_cam) > 0.0f))
    ctx.fail(*cam->get("look_at"), "camera.look_at", "equals camera.eye: zero-length view direction");
  if (!(glm::length(glm::cross(glm::normalize(dir_cam), scene.camera.up)) > 1e-6f))
    ctx.fail(*cam, "camera.up", "zero or parallel to the view direction");

  // Materials declared in the scene file (override MTL materials of the same name).
  std::map<std::string, std::uint32_t> by_name;
  if (const toml::node* mats = root.get("material")) {
    const toml::array* arr = mats->as_array();
    if (!arr) ctx.fail(*mats, "material", "expected [[material]] tables");
    for (const toml::node& n : *arr) {
      const toml::table* t = n.as_table();
      if (!t) ctx.fail(n, "material", "expected a table");
      ctx.only_keys(*t, {"name", "albedo", "emission"}, "material");
      Material m;
      m.name = ctx.string(need(*t, "name", "material"), "material.name");
      if (t->get("albedo")) {
        m.albedo = ctx.vector3(*t->get("albedo"), "material.albedo");
        check_albedo(ctx, *t->get("albedo"), m.albedo, "material.albedo");
      }
      if (t->get("emission")) {
        m.emission = ctx.vector3(*t->get("emission"), "material.emission");
        if (m.emission.r < 0 || m.emission.g < 0 || m.emission.b < 0)
          ctx.fail(*t->get("emission"), "material.emission", "must be non-negative");
      }
      if (by_name.count(m.name)) ctx.fail(n, "material.name", "duplicate material '" + m.name + "'");
      by_name[m.name] = static_cast<std::uint32_t>(scene.materials.size());
      scene.materials.push_back(m);
    }
  }

  // Meshes
  const toml::array* meshes = root["mesh"].as_array();
  if (!meshes || meshes->empty()) throw InputError(path, 0, "mesh", "scene has no [[mesh]]");
  for (const toml::node& n : *meshes) {
    const toml::table* t = n.as_table();
    if (!t) ctx.fail(n, "mesh", "expected a table");
    ctx.only_keys(*t, {"file", "material", "emission", "translate", "scale", "rotate"}, "mesh");
    std::string file = ctx.string(need(*t, "file", "mesh"), "mesh.file");
    std::string full = (!file.empty() && file[0] == '/') ? file : dir + file;
    MeshData mesh = load_mesh(full);
    // Transform: scale, then rotate (degrees about x, then y, then z), then translate.
    vec3 scale(1.0f), translate(0.0f), rotate(0.0f);
    if (const toml::node* s = t->get("scale"))
      scale = s->is_array() ? ctx.vector3(*s, "mesh.scale") : vec3(ctx.number(*s, "mesh.scale"));
    if (scale.x == 0 || scale.y == 0 || scale.z == 0) ctx.fail(*t->get("scale"), "mesh.scale", "must be non-zero");
    if (const toml::node* s = t->get("translate")) translate = ctx.vector3(*s, "mesh.translate");
    if (const toml::node* s = t->get("rotate")) rotate = ctx.vector3(*s, "mesh.rotate");
    glm::mat3 r = euler_rotation(rotate);
    std::vector<vec3> pts(mesh.positions.size());
    for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = r * (mesh.positions[i] * scale) + translate;
    bool mirrored = scale.x * scale.y * scale.z < 0;

    std::uint32_t override_mat = kNoPrim;
    if (const toml::node* m = t->get("material")) {
      std::string name = ctx.string(*m, "mesh.material");
      auto it = by_name.find(name);
      if (it == by_name.end()) ctx.fail(*m, "mesh.material", "unknown material '" + name + "'");
      override_mat = it->second;
    }
    if (t->get("emission")) ctx.fail(*t->get("emission"), "mesh.emission", "set emission on a [[material]] instead");
    // Resolve the mesh's usemtl groups to scene materials (scene file first, then MTL).
    std::vector<std::uint32_t> group_to_mat(mesh.group_material.size(), kNoPrim);
    if (override_mat == kNoPrim) {
      for (std::size_t g = 0; g < mesh.group_material.size(); ++g) {
        const std::string& name = mesh.group_material[g];
        if (auto it = by_name.find(name); it != by_name.end()) {
          group_to_mat[g] = it->second;
        } else if (auto mt = mesh.mtl.find(name); mt != mesh.mtl.end()) {
          Material m{name, mt->second.kd, mt->second.ke};
          by_name[name] = static_cast<std::uint32_t>(scene.materials.size());
          group_to_mat[g] = by_name[name];
          scene.materials.push_back(m);
        } else {
          throw InputError(full, mesh.group_line[g], "usemtl", "unknown material '" + name + "'");
        }
      }
    }
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
      std::uint32_t mat = override_mat;
      if (mat == kNoPrim) {
        int g = mesh.triangle_group[i];
        if (g < 0) throw InputError(path, ctx.line(n), "mesh.material", "'" + full + "' has faces without usemtl; give mesh.material");
        mat = group_to_mat[g];
      }
      auto [a, b, c] = mesh.triangles[i];
      Triangle tri{pts[a], pts[b], pts[c]};
      if (mirrored) std::swap(tri.v1, tri.v2);  // keep the front side where the mesh put it
      scene.add_triangle(tri, mat);
    }
  }

  // Point lights
  if (const toml::node* pl = root.get("point_light")) {
    const toml::array* arr = pl->as_array();
    if (!arr) ctx.fail(*pl, "point_light", "expected [[point_light]] tables");
    for (const toml::node& n : *arr) {
      const toml::table* t = n.as_table();
      if (!t) ctx.fail(n, "point_light", "expected a table");
      ctx.only_keys(*t, {"position", "intensity"}, "point_light");
      PointLight l{ctx.vector3(need(*t, "position", "point_light"), "point_light.position"),
                   ctx.vector3(need(*t, "intensity", "point_light"), "point_light.intensity")};
      if (l.intensity.r < 0 || l.intensity.g < 0 || l.intensity.b < 0)
        ctx.fail(*t->get("intensity"), "point_light.intensity", "must be non-negative");
      scene.point_lights.push_back(l);
    }
  }
  if (scene.triangles.empty()) throw InputError(path, 0, "mesh", "no usable triangles after dropping degenerate ones");
  scene.finalize();
  return scene;
}

}  // namespace octgi
