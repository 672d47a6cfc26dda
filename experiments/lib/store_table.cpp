// Name-to-store table and by-name parameter setting; see store_table.h.
#include "experiments/lib/store_table.h"

#include <set>
#include <sstream>

namespace octgi {
namespace {

struct Setter {
  const ParamMap& values;
  std::set<std::string> used;
  std::vector<std::string> names;

  template <class V>
  void operator()(const char* name, V& field, const char*) {
    names.push_back(name);
    auto it = values.find(name);
    if (it == values.end()) return;
    used.insert(name);
    const auto& v = it->second.value;
    auto fail = [&](const char* want) {
      throw ParamError(name, it->second.line, std::string("parameter '") + name + "' expects " + want);
    };
    if constexpr (std::is_same_v<V, std::string>) {
      if (!std::holds_alternative<std::string>(v)) fail("a string");
      field = std::get<std::string>(v);
    } else if constexpr (std::is_same_v<V, bool>) {
      if (!std::holds_alternative<bool>(v)) fail("true or false");
      field = std::get<bool>(v);
    } else if constexpr (std::is_integral_v<V>) {
      if (!std::holds_alternative<long long>(v)) fail("an integer");
      field = static_cast<V>(std::get<long long>(v));
    } else {
      if (std::holds_alternative<long long>(v)) field = static_cast<V>(std::get<long long>(v));
      else if (std::holds_alternative<double>(v)) field = static_cast<V>(std::get<double>(v));
      else fail("a number");
    }
  }
};

template <class S>
AnyStore configure(const ParamMap& params) {
  auto c = std::make_unique<Configured<S>>();
  Setter setter{params, {}, {}};
  c->params.visit(setter);
  for (const auto& [key, value] : params) {
    if (setter.used.count(key)) continue;
    std::string valid;
    for (const auto& n : setter.names) valid += (valid.empty() ? "" : ", ") + n;
    throw ParamError(key, value.line,
                     "unknown parameter '" + key + "' for store '" + std::string(S::name) + "' (valid: " + valid + ")");
  }
  return c;
}

template <class S>
std::string describe() {
  typename S::Params p;
  ParamNamePrinter printer;
  p.visit(printer);
  return printer.out;
}

struct Entry {
  const char* name;
  AnyStore (*make)(const ParamMap&);
  std::string (*doc)();
};

const Entry kStoreTypes[] = {
    {"kd_knn", &configure<KdKnnStore>, &describe<KdKnnStore>},
    {"kd_precomputed", &configure<KdPrecomputedStore>, &describe<KdPrecomputedStore>},
    {"reference", &configure<ReferenceStore>, &describe<ReferenceStore>},
    {"octree_splat", &configure<OctreeSplatStore>, &describe<OctreeSplatStore>},
    {"kd_to_octree", &configure<KdToOctreeStore>, &describe<KdToOctreeStore>},
};

}  // namespace

std::string ParamValue::text() const {
  std::ostringstream os;
  std::visit([&](const auto& v) {
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, bool>) os << (v ? "true" : "false");
    else os << v;
  }, value);
  return os.str();
}

const std::vector<std::string>& store_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Entry& e : kStoreTypes) n.push_back(e.name);
    return n;
  }();
  return names;
}

AnyStore make_store(const std::string& name, const ParamMap& params) {
  for (const Entry& e : kStoreTypes)
    if (name == e.name) return e.make(params);
  std::string valid;
  for (const auto& n : store_names()) valid += (valid.empty() ? "" : ", ") + n;
  throw ParamError("store", 0, "unknown store '" + name + "' (valid: " + valid + ")");
}

std::string describe_params(const std::string& store_name) {
  for (const Entry& e : kStoreTypes)
    if (store_name == e.name) return e.doc();
  return "";
}

}  // namespace octgi
