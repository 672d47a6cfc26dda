#include "tests/test_util.h"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <sstream>
#include <vector>

namespace octgi::test {

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

ToolResult run_tool(const std::string& program, const std::string& args, const std::string& dir) {
  setenv("OCTGI_REFERENCE_CACHE", dir.c_str(), 1);
  const std::string cmd = std::string(OCTGI_BINARY_DIR) + "/" + program + " " + args + " >" + dir + "/out.txt 2>" + dir +
                          "/err.txt";
  const int rc = std::system(cmd.c_str());
  return {WEXITSTATUS(rc), slurp(dir + "/out.txt"), slurp(dir + "/err.txt")};
}

std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> out;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false;
    for (char c : line) {
      if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) cells.push_back(cell), cell.clear();
      else cell += c;
    }
    cells.push_back(cell);
    out.push_back(cells);
  }
  return out;
}

int column(const std::vector<std::string>& header, const std::string& name) {
  auto it = std::find(header.begin(), header.end(), name);
  return it == header.end() ? -1 : static_cast<int>(it - header.begin());
}

void add_icosphere(Scene& s, vec3 c, float r, int levels, std::uint32_t mat) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<dvec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                          {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p = glm::normalize(p);
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9},
                                       {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(glm::normalize(v[a] + v[b]));
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<std::array<int, 3>> g;
    for (auto [a, b, cc] : f) {
      int ab = midpoint(a, b), bc = midpoint(b, cc), ca = midpoint(cc, a);
      g.push_back({a, ab, ca});
      g.push_back({b, bc, ab});
      g.push_back({cc, ca, bc});
      g.push_back({ab, bc, ca});
    }
    f = std::move(g);
  }
  std::vector<vec3> pts;
  for (auto& p : v) pts.push_back(c + vec3(p) * r);
  for (auto [a, b, cc] : f) s.add_triangle({pts[a], pts[b], pts[cc]}, mat);
}

}  // namespace octgi::test
