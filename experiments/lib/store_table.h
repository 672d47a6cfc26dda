// The name-to-store table: config names ("kd_knn", "kd_precomputed", ...) to store types, with
// their parameters set by name through each Params::visit. AnyStore (a variant) carries the
// choice to templated code once, via with_store, outside the hot loops. Adding a store: one
// folder under stores/ plus one line in kStoreTypes (store_table.cpp), its include, and its
// alternative in AnyStore below.
#pragma once
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "stores/kd_knn/kd_knn_store.h"
#include "stores/kd_precomputed/kd_precomputed_store.h"
#include "stores/kd_to_octree/kd_to_octree_store.h"
#include "stores/octree_splat/octree_splat_store.h"
#include "stores/reference/reference_store.h"

namespace octgi {

// A parameter value from a config, with the line it came from (0: command line / code).
struct ParamValue {
  std::variant<long long, double, std::string, bool> value;
  long line = 0;
  std::string text() const;  // as written, for CSV "params" columns
};
using ParamMap = std::map<std::string, ParamValue>;

template <class S>
struct Configured {
  S store;
  typename S::Params params;
};

using AnyStore = std::variant<std::unique_ptr<Configured<KdKnnStore>>, std::unique_ptr<Configured<KdPrecomputedStore>>,
                              std::unique_ptr<Configured<ReferenceStore>>,
                              std::unique_ptr<Configured<OctreeSplatStore>>,
                              std::unique_ptr<Configured<KdToOctreeStore>>>;

const std::vector<std::string>& store_names();

// Throws ParamError (what() names the parameter) for an unknown store, unknown parameter or
// wrong type; `line` says where in the config the offending key was.
struct ParamError : std::invalid_argument {
  ParamError(const std::string& key, long line, const std::string& what)
      : std::invalid_argument(what), key(key), line(line) {}
  std::string key;
  long line;
};
AnyStore make_store(const std::string& name, const ParamMap& params);

// Parameter documentation of a store, one "name: doc" line per parameter.
std::string describe_params(const std::string& store_name);

template <class F>
decltype(auto) with_store(AnyStore& s, F&& f) {
  return std::visit([&](auto& p) -> decltype(auto) { return f(p->store, p->params); }, s);
}

}  // namespace octgi
