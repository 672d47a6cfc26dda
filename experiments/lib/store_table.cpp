// The runtime store table, derived from AllStores; see store_table.h.
#include "experiments/lib/store_table.h"

#include <set>
#include <sstream>

namespace octgi {
namespace {

// Sets Params fields from a ParamMap by name, checking type and declared range on the value as
// written (before any narrowing: 4294967305 is refused as an int, 1e39 as a float).
struct Setter {
  const ParamMap& values;
  std::set<std::string> used;
  std::vector<std::string> names;

  template <class V, class C = NoCheck>
  void operator()(const char* name, V& field, const char*, const C& check = {}) {
    names.push_back(name);
    auto it = values.find(name);
    if (it == values.end()) return;
    used.insert(name);
    const auto& v = it->second.value;
    auto fail = [&](const std::string& what) {
      throw ParamError(name, it->second.line, std::string("parameter '") + name + "' " + what);
    };
    auto check_number = [&](double x) {
      const std::string what = params_detail::violation(x, check);
      if (!what.empty()) fail(what + ", got " + it->second.text());
    };
    if constexpr (std::is_same_v<V, std::string>) {
      if (!std::holds_alternative<std::string>(v)) fail("expects a string");
      field = std::get<std::string>(v);
      const std::string what = params_detail::violation(field, check);
      if (!what.empty()) fail(what + ", got '" + field + "'");
    } else if constexpr (std::is_same_v<V, bool>) {
      if (!std::holds_alternative<bool>(v)) fail("expects true or false");
      field = std::get<bool>(v);
    } else if constexpr (std::is_integral_v<V>) {
      if (!std::holds_alternative<long long>(v)) fail("expects an integer");
      check_number(static_cast<double>(std::get<long long>(v)));
      field = static_cast<V>(std::get<long long>(v));
    } else {
      double x = 0;
      if (std::holds_alternative<long long>(v)) x = static_cast<double>(std::get<long long>(v));
      else if (std::holds_alternative<double>(v)) x = std::get<double>(v);
      else fail("expects a number");
      check_number(x);
      field = static_cast<V>(x);
    }
  }
};

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

template <class S>
AnyStore configure(const ParamMap& params) {
  auto c = std::make_unique<Configured<S>>();
  Setter setter{params, {}, {}};
  c->params.visit(setter);
  for (const auto& [key, value] : params) {
    if (setter.used.count(key)) continue;
    throw ParamError(key, value.line,
                     "unknown parameter '" + key + "' for store '" + std::string(S::name) + "' (valid: " + join(setter.names) + ")");
  }
  try {
    validate_params(c->params);  // ranges of the defaults too, and nested params
  } catch (const ParamError& e) {
    auto it = params.find(e.key);
    throw ParamError(e.key, it != params.end() ? it->second.line : 0, e.what());
  }
  return c;
}

struct Entry {
  std::string name;
  AnyStore (*make)(const ParamMap&);
  std::string (*describe)();
  bool streams;
};

const std::vector<Entry>& entries() {
  static const std::vector<Entry> table = [] {
    std::vector<Entry> t;
    for_each_store_type([&]<class S>() {
      t.push_back(Entry{std::string(S::name), &configure<S>, &describe_params_table<typename S::Params>,
                        StreamingIrradianceStore<S>});
    });
    return t;
  }();
  return table;
}

const Entry& entry(const std::string& name) {
  for (const Entry& e : entries())
    if (e.name == name) return e;
  throw ParamError("store", 0, "unknown store '" + name + "' (valid: " + store_names_text() + ")");
}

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
    for (const Entry& e : entries()) n.push_back(e.name);
    return n;
  }();
  return names;
}

std::string store_names_text() { return join(store_names()); }

AnyStore make_store(const std::string& name, const ParamMap& params) { return entry(name).make(params); }

std::string describe_params(const std::string& store_name) { return entry(store_name).describe(); }

bool store_streams(const std::string& store_name) { return entry(store_name).streams; }

const std::vector<std::string>& all_param_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for_each_store_type([&]<class S>() {
      for (const auto& [name, value] : param_texts(typename S::Params{}))
        if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
    });
    return out;
  }();
  return names;
}

std::string engine_of(const AnyStore& s) {
  return with_store(s, [](const auto& store, const auto& params) {
    return engine_label<std::decay_t<decltype(store)>>(params);
  });
}

std::vector<std::pair<std::string, std::string>> params_of(const AnyStore& s) {
  return with_store(s, [](const auto&, const auto& params) { return param_texts(params); });
}

std::vector<BenchVariant> bench_variants_of_all() {
  std::vector<BenchVariant> out;
  for_each_store_type([&]<class S>() {
    for (const typename S::Params& p : bench_variants<S>())
      out.push_back(BenchVariant{std::string(S::name), engine_label<S>(p), [p] {
                                   auto c = std::make_unique<Configured<S>>();
                                   c->params = p;
                                   return AnyStore(std::move(c));
                                 }});
  });
  return out;
}

}  // namespace octgi
