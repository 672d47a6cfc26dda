// Helpers shared by tests: temp files, the built-in scene paths, small programmatic scenes.
#pragma once
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tracer/core/rng.h"
#include "tracer/scene/scene.h"

namespace octgi::test {

inline std::string scene_path(const std::string& name) {
  return std::string(OCTGI_SOURCE_DIR) + "/experiments/scenes/" + name + ".toml";
}

// A fresh folder under the system temp dir, named after the running test.
inline std::string temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::temp_directory_path() /
             ("octgi_" + std::string(info->test_suite_name()) + "_" + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

inline std::string write_file(const std::string& dir, const std::string& name, const std::string& text) {
  std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// A built program of this project run with args (a shell string), with its exit code, stdout and
// stderr; reference images go to `dir` (OCTGI_REFERENCE_CACHE), never into results/.
struct ToolResult {
  int code;
  std::string out, err;
};
ToolResult run_tool(const std::string& program, const std::string& args, const std::string& dir);

// A CSV file as rows of cells (quoted cells may hold commas); the header is row 0.
std::vector<std::vector<std::string>> read_csv(const std::string& path);
// Index of column `name` in a CSV header, or -1.
int column(const std::vector<std::string>& header, const std::string& name);

// Appends an axis-aligned or arbitrary quad (a, b, c, d in order) as two triangles.
inline void add_quad(Scene& s, vec3 a, vec3 b, vec3 c, vec3 d, std::uint32_t mat) {
  s.add_triangle({a, b, c}, mat);
  s.add_triangle({a, c, d}, mat);
}

// Closed box [lo, hi] with inward-facing walls of one material.
inline void add_inward_box(Scene& s, vec3 lo, vec3 hi, std::uint32_t mat) {
  vec3 p[8];
  for (int i = 0; i < 8; ++i) p[i] = vec3(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
  add_quad(s, p[0], p[1], p[3], p[2], mat);  // z = lo, normal +z
  add_quad(s, p[4], p[6], p[7], p[5], mat);  // z = hi, normal -z
  add_quad(s, p[0], p[4], p[5], p[1], mat);  // y = lo, normal +y
  add_quad(s, p[2], p[3], p[7], p[6], mat);  // y = hi, normal -y
  add_quad(s, p[0], p[2], p[6], p[4], mat);  // x = lo, normal +x
  add_quad(s, p[1], p[5], p[7], p[3], mat);  // x = hi, normal -x
}

// Icosphere of radius r about c, subdivided `levels` times; outward winding, shared vertices.
void add_icosphere(Scene& s, vec3 c, float r, int levels, std::uint32_t mat);

}  // namespace octgi::test
