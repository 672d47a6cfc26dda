// Loading TOML scene files (format: experiments/scenes/README.md): camera, materials, meshes
// (OBJ/MTL, PLY through mesh_io) with transforms, point lights. One function per section;
// every value is checked where it is read (tracer/scene/toml_input.h). O(triangles).
#include <map>

#include "tracer/core/checked_number.h"
#include "tracer/core/error.h"
#include "tracer/scene/mesh_io.h"
#include "tracer/scene/scene.h"
#include "tracer/scene/toml_input.h"

namespace octgi {
namespace {

void check_albedo(const TomlInput& in, const toml::node& n, const vec3& a, const std::string& key) {
  for (int i = 0; i < 3; ++i)
    if (a[i] < 0.0f || a[i] > 1.0f) in.fail(n, key, "albedo must lie in [0, 1] per channel");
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

toml::table parse_scene_file(const std::string& path) {
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::string what(e.description());
    if (what.find("could not be opened") != std::string::npos || what.find("File could not") != std::string::npos)
      throw InputError(path, 0, "file", "cannot open (missing or unreadable)");
    throw InputError(path, static_cast<long>(e.source().begin.line), "toml", what);
  }
}

Camera read_camera(const TomlInput& in, const toml::table& root) {
  const toml::table* cam = root["camera"].as_table();
  if (!cam) throw InputError(in.file, 0, "camera", "missing [camera] table");
  in.only(*cam, {"eye", "look_at", "up", "fov", "resolution"}, "camera");
  Camera c;
  c.eye = in.vector3(in.need(*cam, "eye", "camera"), "camera.eye");
  c.look_at = in.vector3(in.need(*cam, "look_at", "camera"), "camera.look_at");
  for (const char* key : {"eye", "look_at"}) {
    const vec3 v = key[0] == 'e' ? c.eye : c.look_at;
    if (!(max_abs(v) <= kMaxCoordinate))
      in.fail(*cam->get(key), std::string("camera.") + key,
              "beyond the supported coordinate range |x| <= " + number_text(kMaxCoordinate));
  }
  if (cam->get("up")) c.up = in.vector3(*cam->get("up"), "camera.up");
  c.fov_deg = in.number(in.need(*cam, "fov", "camera"), "camera.fov");
  if (!(c.fov_deg > 0.0f && c.fov_deg < 180.0f)) in.fail(*cam->get("fov"), "camera.fov", "must lie in (0, 180) degrees");
  if (const toml::node* r = cam->get("resolution")) {
    const toml::array* a = r->as_array();
    if (!a || a->size() != 2 || !a->get(0)->is_integer() || !a->get(1)->is_integer())
      in.fail(*r, "camera.resolution", "expected [width, height] integers");
    const long long w = a->get(0)->value<long long>().value(), h = a->get(1)->value<long long>().value();
    if (w < 1 || h < 1 || w > 65536 || h > 65536) in.fail(*r, "camera.resolution", "must lie in [1, 65536]");
    c.width = static_cast<int>(w);
    c.height = static_cast<int>(h);
  }
  const dvec3 view = dvec3(c.look_at) - dvec3(c.eye);  // double: the test itself must not overflow
  if (!(glm::length(view) > 0.0)) in.fail(*cam->get("look_at"), "camera.look_at", "equals camera.eye: zero-length view direction");
  if (!(glm::length(glm::cross(glm::normalize(view), dvec3(c.up))) > 1e-6))
    in.fail(cam->get("up") ? *cam->get("up") : *cam, "camera.up", "zero or parallel to the view direction");
  return c;
}

// Materials declared in the scene file (they override MTL materials of the same name).
void read_materials(const TomlInput& in, const toml::table& root, Scene& scene, std::map<std::string, std::uint32_t>& by_name) {
  const toml::node* mats = root.get("material");
  if (!mats) return;
  const toml::array* arr = mats->as_array();
  if (!arr) in.fail(*mats, "material", "expected [[material]] tables");
  for (const toml::node& n : *arr) {
    const toml::table* t = n.as_table();
    if (!t) in.fail(n, "material", "expected a table");
    in.only(*t, {"name", "albedo", "emission"}, "material");
    Material m;
    m.name = in.string(in.need(*t, "name", "material"), "material.name");
    if (t->get("albedo")) {
      m.albedo = in.vector3(*t->get("albedo"), "material.albedo");
      check_albedo(in, *t->get("albedo"), m.albedo, "material.albedo");
    }
    if (t->get("emission")) {
      m.emission = in.vector3(*t->get("emission"), "material.emission");
      if (m.emission.r < 0 || m.emission.g < 0 || m.emission.b < 0)
        in.fail(*t->get("emission"), "material.emission", "must be non-negative");
    }
    if (by_name.count(m.name)) in.fail(n, "material.name", "duplicate material '" + m.name + "'");
    by_name[m.name] = static_cast<std::uint32_t>(scene.materials.size());
    scene.materials.push_back(m);
  }
}

// The mesh's usemtl groups as scene materials: the scene file's first, then the MTL's.
std::vector<std::uint32_t> resolve_groups(const MeshData& mesh, const std::string& mesh_path, Scene& scene,
                                          std::map<std::string, std::uint32_t>& by_name) {
  std::vector<std::uint32_t> group_to_mat(mesh.group_material.size(), kNoPrim);
  for (std::size_t g = 0; g < mesh.group_material.size(); ++g) {
    const std::string& name = mesh.group_material[g];
    if (auto it = by_name.find(name); it != by_name.end()) {
      group_to_mat[g] = it->second;
    } else if (auto mt = mesh.mtl.find(name); mt != mesh.mtl.end()) {
      by_name[name] = static_cast<std::uint32_t>(scene.materials.size());
      group_to_mat[g] = by_name[name];
      scene.materials.push_back(Material{name, mt->second.kd, mt->second.ke});
    } else {
      throw InputError(mesh_path, mesh.group_line[g], "usemtl",
                       "unknown material '" + name + "'" +
                           (mesh.missing_mtl.empty() ? "" : " (its mtllib '" + mesh.missing_mtl.front() + "' is missing)"));
    }
  }
  if (!mesh.missing_mtl.empty())
    input_warning(mesh_path, "mtllib '" + mesh.missing_mtl.front() + "' is missing; the scene file defines every material the mesh uses");
  return group_to_mat;
}

// One [[mesh]]: load, transform (scale, then rotate in degrees about x, y, z, then translate),
// assign materials, add its triangles.
void add_mesh(const TomlInput& in, const toml::node& n, const std::string& dir, Scene& scene,
              std::map<std::string, std::uint32_t>& by_name) {
  const toml::table* t = n.as_table();
  if (!t) in.fail(n, "mesh", "expected a table");
  in.only(*t, {"file", "material", "emission", "translate", "scale", "rotate"}, "mesh");
  const std::string file = in.string(in.need(*t, "file", "mesh"), "mesh.file");
  const std::string full = (!file.empty() && file[0] == '/') ? file : dir + file;
  MeshData mesh = load_mesh(full);
  vec3 scale(1.0f), translate(0.0f), rotate(0.0f);
  if (const toml::node* s = t->get("scale")) scale = s->is_array() ? in.vector3(*s, "mesh.scale") : vec3(in.number(*s, "mesh.scale"));
  if (scale.x == 0 || scale.y == 0 || scale.z == 0) in.fail(*t->get("scale"), "mesh.scale", "must be non-zero");
  if (const toml::node* s = t->get("translate")) translate = in.vector3(*s, "mesh.translate");
  if (const toml::node* s = t->get("rotate")) rotate = in.vector3(*s, "mesh.rotate");
  const glm::mat3 r = euler_rotation(rotate);
  std::vector<vec3> pts(mesh.positions.size());
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = r * (mesh.positions[i] * scale) + translate;
  const bool mirrored = scale.x * scale.y * scale.z < 0;

  std::uint32_t override_mat = kNoPrim;
  if (const toml::node* m = t->get("material")) {
    const std::string name = in.string(*m, "mesh.material");
    auto it = by_name.find(name);
    if (it == by_name.end()) in.fail(*m, "mesh.material", "unknown material '" + name + "'");
    override_mat = it->second;
  }
  if (t->get("emission")) in.fail(*t->get("emission"), "mesh.emission", "set emission on a [[material]] instead");
  if (override_mat != kNoPrim && !mesh.missing_mtl.empty())
    input_warning(full, "mtllib '" + mesh.missing_mtl.front() + "' is missing; mesh.material gives the mesh its material");
  const std::vector<std::uint32_t> group_to_mat =
      override_mat == kNoPrim ? resolve_groups(mesh, full, scene, by_name) : std::vector<std::uint32_t>{};
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    std::uint32_t mat = override_mat;
    if (mat == kNoPrim) {
      const int g = mesh.triangle_group[i];
      if (g < 0) throw InputError(in.file, in.line(n), "mesh.material", "'" + full + "' has faces without usemtl; give mesh.material");
      mat = group_to_mat[g];
    }
    auto [a, b, c] = mesh.triangles[i];
    Triangle tri{pts[a], pts[b], pts[c]};
    if (mirrored) std::swap(tri.v1, tri.v2);  // keep the front side where the mesh put it
    scene.add_triangle(tri, mat);
  }
}

void read_point_lights(const TomlInput& in, const toml::table& root, Scene& scene) {
  const toml::node* pl = root.get("point_light");
  if (!pl) return;
  const toml::array* arr = pl->as_array();
  if (!arr) in.fail(*pl, "point_light", "expected [[point_light]] tables");
  for (const toml::node& n : *arr) {
    const toml::table* t = n.as_table();
    if (!t) in.fail(n, "point_light", "expected a table");
    in.only(*t, {"position", "intensity"}, "point_light");
    PointLight l{in.vector3(in.need(*t, "position", "point_light"), "point_light.position"),
                 in.vector3(in.need(*t, "intensity", "point_light"), "point_light.intensity")};
    if (l.intensity.r < 0 || l.intensity.g < 0 || l.intensity.b < 0)
      in.fail(*t->get("intensity"), "point_light.intensity", "must be non-negative");
    scene.point_lights.push_back(l);
  }
}

}  // namespace

Scene load_scene(const std::string& path) {
  const TomlInput in{path};
  const toml::table root = parse_scene_file(path);
  in.only(root, {"camera", "material", "mesh", "point_light", "name", "description"}, "scene");
  Scene scene;
  scene.source = path;
  const std::string dir = path.find('/') == std::string::npos ? "" : path.substr(0, path.find_last_of('/') + 1);
  scene.camera = read_camera(in, root);
  std::map<std::string, std::uint32_t> by_name;
  read_materials(in, root, scene, by_name);
  const toml::array* meshes = root["mesh"].as_array();
  if (!meshes || meshes->empty()) throw InputError(path, 0, "mesh", "scene has no [[mesh]]");
  for (const toml::node& n : *meshes) add_mesh(in, n, dir, scene, by_name);
  read_point_lights(in, root, scene);
  if (scene.triangles.empty()) throw InputError(path, 0, "mesh", "no usable triangles after dropping degenerate ones");
  scene.finalize();
  return scene;
}

}  // namespace octgi
