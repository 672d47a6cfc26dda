// Reading TOML input files (scene files, experiment configs) with one-line errors: every value
// is checked for its type and range where it is read, and a failure throws InputError naming
// the file, the line of the offending node and the dotted key. Shared by the scene loader and
// the experiment config reader, so both report the same way.
#pragma once
#include <toml++/toml.h>

#include <cfloat>
#include <cmath>
#include <initializer_list>
#include <string>
#include <string_view>

#include "tracer/core/error.h"
#include "tracer/core/math.h"

namespace octgi {

struct TomlInput {
  std::string file;

  long line(const toml::node& n) const { return static_cast<long>(n.source().begin.line); }
  [[noreturn]] void fail(const toml::node& n, const std::string& key, const std::string& what) const {
    throw InputError(file, line(n), key, what);
  }
  // Refuses keys of t not in allowed; `where` prefixes the key in the message ("" at the root).
  void only(const toml::table& t, std::initializer_list<std::string_view> allowed, const std::string& where) const {
    for (auto&& [k, v] : t) {
      bool ok = false;
      for (auto a : allowed) ok |= k.str() == a;
      if (!ok) fail(v, (where.empty() ? "" : where + ".") + std::string(k.str()), "unknown key");
    }
  }
  // t[key], or an InputError at t's line.
  const toml::node& need(const toml::table& t, const char* key, const std::string& where) const {
    const toml::node* n = t.get(key);
    if (!n) throw InputError(file, line(t), where.empty() ? key : where + "." + key, "missing");
    return *n;
  }
  long long integer(const toml::node& n, const std::string& key, long long lo, long long hi) const {
    if (!n.is_integer()) fail(n, key, "expected an integer");
    const long long v = *n.value<long long>();
    if (v < lo || v > hi) fail(n, key, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }
  // A finite number that fits a float (a double of 1e39 would become inf when narrowed).
  float number(const toml::node& n, const std::string& key) const {
    if (auto v = n.value<double>(); v && n.is_number()) {
      if (!std::isfinite(*v)) fail(n, key, "NaN or infinite value");
      if (std::abs(*v) > static_cast<double>(FLT_MAX)) fail(n, key, "out of float range");
      return static_cast<float>(*v);
    }
    fail(n, key, "expected a number");
  }
  vec3 vector3(const toml::node& n, const std::string& key) const {
    const toml::array* a = n.as_array();
    if (!a || a->size() != 3) fail(n, key, "expected an array of 3 numbers");
    return vec3(number(*a->get(0), key), number(*a->get(1), key), number(*a->get(2), key));
  }
  std::string string(const toml::node& n, const std::string& key) const {
    if (auto s = n.value<std::string>(); s && n.is_string()) return *s;
    fail(n, key, "expected a string");
  }
  bool boolean(const toml::node& n, const std::string& key) const {
    if (!n.is_boolean()) fail(n, key, "expected true or false");
    return *n.value<bool>();
  }
};

}  // namespace octgi
