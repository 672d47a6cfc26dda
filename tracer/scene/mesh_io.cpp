// OBJ, MTL and PLY readers; see mesh_io.h. Our own code, kept by measurement: Debian's
// tinyobjloader 2.0rc10 reads "v 0 1 abc", "nan", "inf" and a missing coordinate as 0 without an
// error or warning (silent garbage no later check can see), and assimp 5.2 passes NaN and
// infinity through and reports a malformed number as "vertex index out of range" with no line;
// for PLY no Debian package but assimp reads it. This reader names file, line and field.
#include "tracer/scene/mesh_io.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tracer/core/checked_number.h"
#include "tracer/core/error.h"

namespace octgi {
namespace {

std::string dir_of(const std::string& path) {
  auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

std::ifstream open_or_throw(const std::string& path, std::ios::openmode mode = std::ios::in) {
  std::ifstream in(path, mode);
  if (!in) throw InputError(path, 0, "file", "cannot open (missing or unreadable)");
  return in;
}

float parse_float(const std::string& tok, const std::string& file, long line,
                  const std::string& field) {
  char* end = nullptr;
  errno = 0;
  float v = std::strtof(tok.c_str(), &end);
  if (tok.empty() || end != tok.c_str() + tok.size())
    throw InputError(file, line, field, "not a number: '" + tok + "'");
  if (!std::isfinite(v)) throw InputError(file, line, field, "NaN or infinite value '" + tok + "'");
  return v;
}

vec3 parse_vec3(std::istringstream& ss, const std::string& file, long line,
                const std::string& field) {
  vec3 v;
  for (int i = 0; i < 3; ++i) {
    std::string tok;
    if (!(ss >> tok)) throw InputError(file, line, field, "expected 3 numbers");
    v[i] = parse_float(tok, file, line, field);
  }
  return v;
}

// "7", "7/2", "7//3", "-1/.../..." -> zero-based vertex index.
std::uint32_t parse_obj_index(const std::string& tok, std::size_t vertex_count,
                              const std::string& file, long line) {
  std::string head = tok.substr(0, tok.find('/'));
  char* end = nullptr;
  long idx = std::strtol(head.c_str(), &end, 10);
  if (head.empty() || end != head.c_str() + head.size())
    throw InputError(file, line, "f", "bad vertex index '" + tok + "'");
  long resolved = idx > 0 ? idx - 1 : static_cast<long>(vertex_count) + idx;
  if (idx == 0 || resolved < 0 || resolved >= static_cast<long>(vertex_count))
    throw InputError(file, line, "f",
                     "vertex index " + std::to_string(idx) + " out of range (have " +
                         std::to_string(vertex_count) + " vertices)");
  return static_cast<std::uint32_t>(resolved);
}

}  // namespace

std::map<std::string, MtlMaterial> load_mtl(const std::string& path) {
  auto in = open_or_throw(path);
  std::map<std::string, MtlMaterial> out;
  MtlMaterial* current = nullptr;
  std::string text;
  long line = 0;
  while (std::getline(in, text)) {
    ++line;
    std::istringstream ss(text);
    std::string key;
    if (!(ss >> key) || key[0] == '#') continue;
    if (key == "newmtl") {
      std::string name;
      if (!(ss >> name)) throw InputError(path, line, "newmtl", "missing material name");
      current = &out[name];
      current->line = line;
    } else if (key == "Kd" || key == "Ke") {
      if (!current) throw InputError(path, line, key, "appears before any newmtl");
      vec3 c = parse_vec3(ss, path, line, key);
      if (key == "Kd") {
        if (c.x < 0 || c.y < 0 || c.z < 0 || c.x > 1 || c.y > 1 || c.z > 1)
          throw InputError(path, line, "Kd", "albedo must lie in [0, 1] per channel");
        current->kd = c;
      } else {
        if (c.x < 0 || c.y < 0 || c.z < 0)
          throw InputError(path, line, "Ke", "emission must be non-negative");
        current->ke = c;
      }
    }
    // Other MTL keys (Ks, Ns, map_*) describe non-Lambertian looks we do not model.
  }
  return out;
}

MeshData load_obj(const std::string& path) {
  auto in = open_or_throw(path);
  MeshData mesh;
  std::size_t dropped_attributes = 0, dropped_lines_points = 0;
  int group = -1;
  std::string text;
  long line = 0;
  std::vector<std::uint32_t> poly;
  while (std::getline(in, text)) {
    ++line;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    std::istringstream ss(text);
    std::string key;
    if (!(ss >> key) || key[0] == '#') continue;
    if (key == "v") {
      mesh.positions.push_back(parse_vec3(ss, path, line, "v"));
    } else if (key == "f") {
      poly.clear();
      std::string tok;
      while (ss >> tok) poly.push_back(parse_obj_index(tok, mesh.positions.size(), path, line));
      if (poly.size() < 3) throw InputError(path, line, "f", "a face needs at least 3 vertices");
      for (std::size_t i = 1; i + 1 < poly.size(); ++i) {
        mesh.triangles.push_back({poly[0], poly[i], poly[i + 1]});
        mesh.triangle_group.push_back(group);
      }
    } else if (key == "usemtl") {
      std::string name;
      if (!(ss >> name)) throw InputError(path, line, "usemtl", "missing material name");
      auto it = std::find(mesh.group_material.begin(), mesh.group_material.end(), name);
      group = static_cast<int>(it - mesh.group_material.begin());
      if (it == mesh.group_material.end()) {
        mesh.group_material.push_back(name);
        mesh.group_line.push_back(line);
      }
    } else if (key == "mtllib") {
      std::string name;
      if (!(ss >> name)) throw InputError(path, line, "mtllib", "missing file name");
      mesh.mtl_file = dir_of(path) + name;
      // A missing MTL is not yet an error: the scene file may define every material it names
      // (scene_file.cpp decides, and says which).
      std::error_code ec;
      if (!std::filesystem::is_regular_file(mesh.mtl_file, ec)) mesh.missing_mtl.push_back(mesh.mtl_file);
      else
        for (auto& [k, m] : load_mtl(mesh.mtl_file)) mesh.mtl[k] = m;
    } else if (key == "vn" || key == "vt" || key == "vp") {
      ++dropped_attributes;  // flat-shaded Lambertian: normals and texture coordinates are not needed
    } else if (key == "l" || key == "p") {
      ++dropped_lines_points;
    } else if (key == "o" || key == "g" || key == "s") {
      // Object and smoothing groups: no meaning for flat Lambertian triangles.
    } else {
      throw InputError(path, line, key, "unknown OBJ statement");
    }
  }
  if (mesh.triangles.empty()) throw InputError(path, 0, "f", "mesh has no faces");
  if (dropped_attributes || dropped_lines_points)
    input_warning(path, "not modelled, dropped: " + std::to_string(dropped_attributes) + " normals/texture coordinates, " +
                            std::to_string(dropped_lines_points) + " lines/points");
  return mesh;
}

namespace {

enum class PlyType { i8, u8, i16, u16, i32, u32, f32, f64 };

PlyType ply_type(const std::string& s, const std::string& file, long line) {
  if (s == "char" || s == "int8") return PlyType::i8;
  if (s == "uchar" || s == "uint8") return PlyType::u8;
  if (s == "short" || s == "int16") return PlyType::i16;
  if (s == "ushort" || s == "uint16") return PlyType::u16;
  if (s == "int" || s == "int32") return PlyType::i32;
  if (s == "uint" || s == "uint32") return PlyType::u32;
  if (s == "float" || s == "float32") return PlyType::f32;
  if (s == "double" || s == "float64") return PlyType::f64;
  throw InputError(file, line, "property", "unknown PLY type '" + s + "'");
}

int ply_size(PlyType t) {
  switch (t) {
    case PlyType::i8: case PlyType::u8: return 1;
    case PlyType::i16: case PlyType::u16: return 2;
    case PlyType::i32: case PlyType::u32: case PlyType::f32: return 4;
    case PlyType::f64: return 8;
  }
  return 4;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::f32;
  bool is_list = false;
  PlyType count_type = PlyType::u8;
};

struct PlyElement {
  std::string name;
  long count = 0;
  std::vector<PlyProperty> props;
};

// Reads one scalar in the file's encoding; ascii reads a whitespace token.
class PlyReader {
 public:
  PlyReader(std::istream& in, int format, std::string file) : in_(in), format_(format), file_(std::move(file)) {}
  double read(PlyType t, const std::string& what, long element_index) {
    if (format_ == 0) {
      std::string tok;
      if (!(in_ >> tok)) fail(what, element_index, "unexpected end of file");
      char* end = nullptr;
      double v = std::strtod(tok.c_str(), &end);
      if (end != tok.c_str() + tok.size()) fail(what, element_index, "not a number: '" + tok + "'");
      return v;
    }
    unsigned char b[8];
    int n = ply_size(t);
    if (!in_.read(reinterpret_cast<char*>(b), n)) fail(what, element_index, "unexpected end of file");
    if (format_ == 2) std::reverse(b, b + n);
    switch (t) {
      case PlyType::i8: { std::int8_t v; std::memcpy(&v, b, 1); return v; }
      case PlyType::u8: return b[0];
      case PlyType::i16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
      case PlyType::u16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
      case PlyType::i32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
      case PlyType::u32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
      case PlyType::f32: { float v; std::memcpy(&v, b, 4); return v; }
      case PlyType::f64: { double v; std::memcpy(&v, b, 8); return v; }
    }
    return 0;
  }
  [[noreturn]] void fail(const std::string& what, long element_index, const std::string& msg) {
    throw InputError(file_, 0, what + " #" + std::to_string(element_index), msg);
  }

 private:
  std::istream& in_;
  int format_;  // 0 ascii, 1 binary little endian, 2 binary big endian
  std::string file_;
};

}  // namespace

MeshData load_ply(const std::string& path) {
  auto in = open_or_throw(path, std::ios::in | std::ios::binary);
  std::string text;
  long line = 0;
  int format = -1;
  std::vector<PlyElement> elements;
  auto next_line = [&]() -> bool {
    if (!std::getline(in, text)) return false;
    ++line;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    return true;
  };
  if (!next_line() || text != "ply") throw InputError(path, 1, "magic", "not a PLY file");
  for (;;) {
    if (!next_line()) throw InputError(path, line, "header", "missing end_header");
    std::istringstream ss(text);
    std::string key;
    ss >> key;
    if (key == "end_header") break;
    if (key == "format") {
      std::string f;
      ss >> f;
      format = f == "ascii" ? 0 : f == "binary_little_endian" ? 1 : f == "binary_big_endian" ? 2 : -1;
      if (format < 0) throw InputError(path, line, "format", "unknown PLY format '" + f + "'");
    } else if (key == "element") {
      PlyElement e;
      if (!(ss >> e.name >> e.count) || e.count < 0)
        throw InputError(path, line, "element", "expected a name and a count");
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) throw InputError(path, line, "property", "before any element");
      PlyProperty p;
      std::string t;
      ss >> t;
      if (t == "list") {
        std::string ct, it;
        ss >> ct >> it >> p.name;
        p.is_list = true;
        p.count_type = ply_type(ct, path, line);
        p.type = ply_type(it, path, line);
      } else {
        p.type = ply_type(t, path, line);
        ss >> p.name;
      }
      elements.back().props.push_back(p);
    } else if (key == "comment" || key == "obj_info" || key.empty()) {
    } else {
      throw InputError(path, line, key, "unknown PLY header statement");
    }
  }
  if (format < 0) throw InputError(path, line, "format", "missing format line");

  MeshData mesh;
  PlyReader reader(in, format, path);
  // What the file has and we do not model, for one warning line.
  std::string dropped;
  for (const PlyElement& e : elements) {
    std::string props;
    for (const auto& pr : e.props)
      if ((e.name == "vertex" && !(pr.name == "x" || pr.name == "y" || pr.name == "z")) ||
          (e.name == "face" && !(pr.name == "vertex_indices" || pr.name == "vertex_index")))
        props += (props.empty() ? "" : " ") + pr.name;
    if (e.name != "vertex" && e.name != "face")
      dropped += (dropped.empty() ? "" : ", ") + std::to_string(e.count) + " " + e.name + " elements";
    else if (!props.empty())
      dropped += (dropped.empty() ? "" : ", ") + e.name + " properties (" + props + ") of " + std::to_string(e.count);
  }
  if (!dropped.empty()) input_warning(path, "not modelled, dropped: " + dropped);
  for (const PlyElement& e : elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    int xyz[3] = {-1, -1, -1};
    int index_prop = -1;
    for (int i = 0; i < static_cast<int>(e.props.size()); ++i) {
      const auto& n = e.props[i].name;
      if (is_vertex && n.size() == 1 && n[0] >= 'x' && n[0] <= 'z') xyz[n[0] - 'x'] = i;
      if (is_face && (n == "vertex_indices" || n == "vertex_index") && e.props[i].is_list) index_prop = i;
    }
    if (is_vertex && (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0))
      throw InputError(path, 0, "vertex", "needs x, y and z properties");
    if (is_face && index_prop < 0)
      throw InputError(path, 0, "face", "needs a vertex_indices list property");
    // An element without properties occupies no bytes: its count (any number) reads nothing.
    if (e.props.empty()) continue;
    std::vector<std::uint32_t> poly;
    for (long k = 0; k < e.count; ++k) {
      vec3 p(0.0f);
      for (int i = 0; i < static_cast<int>(e.props.size()); ++i) {
        const PlyProperty& pr = e.props[i];
        if (pr.is_list) {
          const double n = reader.read(pr.count_type, e.name, k);
          std::uint64_t length = 0;
          if (!to_index(n, 1000001, length))
            reader.fail(e.name, k, "bad list length " + number_text(n) + " (want an integer in [0, 1e6])");
          poly.clear();
          for (std::uint64_t j = 0; j < length; ++j) {
            const double idx = reader.read(pr.type, e.name, k);
            if (i == index_prop) {
              std::uint64_t vertex = 0;
              if (!to_index(idx, mesh.positions.size(), vertex))
                reader.fail(e.name, k, "vertex index " + number_text(idx) + " out of range (want an integer in [0, " +
                                           std::to_string(mesh.positions.size()) + "))");
              poly.push_back(static_cast<std::uint32_t>(vertex));
            }
          }
          if (i == index_prop) {
            if (poly.size() < 3) reader.fail(e.name, k, "a face needs at least 3 vertices");
            for (std::size_t j = 1; j + 1 < poly.size(); ++j) {
              mesh.triangles.push_back({poly[0], poly[j], poly[j + 1]});
              mesh.triangle_group.push_back(-1);
            }
          }
        } else {
          double v = reader.read(pr.type, e.name, k);
          for (int a = 0; a < 3; ++a)
            if (is_vertex && i == xyz[a]) {
              if (!to_float(v, p[a]))
                reader.fail("vertex", k, std::string(1, char('x' + a)) + " is NaN or infinite, or beyond float range (" +
                                             number_text(v) + ")");
            }
        }
      }
      if (is_vertex) mesh.positions.push_back(p);
    }
  }
  if (mesh.triangles.empty()) throw InputError(path, 0, "face", "mesh has no faces");
  return mesh;
}

MeshData load_mesh(const std::string& path) {
  auto dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == "obj") return load_obj(path);
  if (ext == "ply") return load_ply(path);
  if (ext == "gltf" || ext == "glb") return load_gltf(path);
  throw InputError(path, 0, "file", "unknown mesh format '." + ext + "' (want .obj, .ply, .gltf or .glb)");
}

}  // namespace octgi
