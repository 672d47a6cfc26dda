// Store parameters, declared once. A Params struct lists every field in visit(v) as
//   v("name", field, "one-line doc", Range{lo, hi});   // numbers: finite, lo <= value <= hi
//   v("name", field, "one-line doc", OneOf{{"a", "b"}}); // strings: one of the names
//   v("name", field, "one-line doc");                    // booleans
// and the field's initializer is its default. Everything else is derived from that one list by
// visitors: setting by name from a config (experiments/lib/store_table.cpp), validation
// (validate_params, run when a config loads and again at build), the `--describe` table, and the
// CSV's per-parameter columns (param_texts). Nested Params (kd_precomputed's knn) visit theirs.
#pragma once
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstdio>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace octgi {

struct Range {
  double lo, hi;
  bool lo_open = false;  //!< lo itself is excluded
};
struct OneOf {
  std::initializer_list<std::string_view> names;
};
struct NoCheck {};

// A bad parameter: what() names it; key and line say where (line 0: not from a config file).
struct ParamError : std::invalid_argument {
  ParamError(const std::string& key, long line, const std::string& what)
      : std::invalid_argument(what), key(key), line(line) {}
  std::string key;
  long line;
};

// A visitor that only looks: the shape every Params::visit must accept.
struct ParamProbe {
  template <class V, class C = NoCheck>
  void operator()(const char*, V&, const char*, const C& = {}) {}
};

template <class P>
concept StoreParams = std::default_initializable<P> && std::copyable<P> && requires(P p, ParamProbe v) { p.visit(v); };

namespace params_detail {

// The value as a config would write it: shortest round-trip form for floats.
template <class V>
std::string value_text(const V& v) {
  if constexpr (std::is_same_v<V, std::string>) {
    return v;
  } else if constexpr (std::is_same_v<V, bool>) {
    return v ? "true" : "false";
  } else {
    char buf[32];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
  }
}

inline std::string range_text(const Range& r) {
  return std::string(r.lo_open ? "(" : "[") + value_text(r.lo) + ", " + value_text(r.hi) + "]";
}

inline std::string check_text(const Range& r) { return range_text(r); }
inline std::string check_text(const OneOf& o) {
  std::string s;
  for (auto n : o.names) s += (s.empty() ? "" : " | ") + std::string(n);
  return s;
}
inline std::string check_text(const NoCheck&) { return "true | false"; }

// Empty when value passes check, else what is wrong.
inline std::string violation(double v, const Range& r) {
  if (!std::isfinite(v)) return "must be finite";
  const bool low = r.lo_open ? !(v > r.lo) : !(v >= r.lo);
  if (low || !(v <= r.hi)) return "must lie in " + range_text(r);
  return "";
}
inline std::string violation(const std::string& v, const OneOf& o) {
  for (auto n : o.names)
    if (v == n) return "";
  return "must be one of " + check_text(o);
}
template <class V, class C>
std::string violation(const V&, const C&) {
  return "";
}

struct Validator {
  template <class V, class C = NoCheck>
  void operator()(const char* name, V& field, const char*, const C& check = {}) {
    std::string what;
    if constexpr (std::is_arithmetic_v<V> && !std::is_same_v<V, bool>) what = violation(static_cast<double>(field), check);
    else what = violation(field, check);
    if (!what.empty()) throw ParamError(name, 0, "parameter '" + std::string(name) + "' " + what + ", got " + value_text(field));
  }
};

struct Texts {
  std::vector<std::pair<std::string, std::string>> out;
  template <class V, class C = NoCheck>
  void operator()(const char* name, V& field, const char*, const C& = {}) {
    out.emplace_back(name, value_text(field));
  }
};

struct Table {
  std::string out;
  template <class V, class C = NoCheck>
  void operator()(const char* name, V& field, const char* doc, const C& check = {}) {
    const char* type = std::is_same_v<V, std::string> ? "string"
                       : std::is_same_v<V, bool>      ? "bool"
                       : std::is_integral_v<V>        ? "int"
                                                      : "float";
    char line[512];
    std::snprintf(line, sizeof line, "  %-14s %-6s %-10s %-22s %s\n", name, type, value_text(field).c_str(),
                  check_text(check).c_str(), doc);
    out += line;
  }
};

}  // namespace params_detail

// Throws ParamError (line 0) for the first field outside its declared range or choices, then
// for a combination the Params' optional check() refuses (a rule between fields).
template <StoreParams P>
void validate_params(const P& p) {
  P copy = p;
  params_detail::Validator v;
  copy.visit(v);
  if constexpr (requires { p.check(); }) p.check();
}

// (name, value as text) for every parameter, in declaration order.
template <StoreParams P>
std::vector<std::pair<std::string, std::string>> param_texts(const P& p) {
  P copy = p;
  params_detail::Texts t;
  copy.visit(t);
  return t.out;
}

// One line per parameter: name, type, default, valid values, doc.
template <StoreParams P>
std::string describe_params_table() {
  P p;
  params_detail::Table t;
  char head[256];
  std::snprintf(head, sizeof head, "  %-14s %-6s %-10s %-22s %s\n", "parameter", "type", "default", "valid", "meaning");
  t.out = head;
  p.visit(t);
  return t.out;
}

}  // namespace octgi
