// The runtime side of the store registry (stores/store_list.h): config names to store types,
// their parameters set by name through each Params::visit, and AnyStore (a variant over
// AllStores) carrying the choice to templated code once, via with_store, outside the hot loops.
// Nothing here lists a store by name: adding a store to AllStores adds it everywhere.
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "stores/store_list.h"

namespace octgi {

// A parameter value from a config, with the line it came from (0: command line / code).
struct ParamValue {
  std::variant<long long, double, std::string, bool> value;
  long line = 0;
  std::string text() const;  // as written, for the CSV's packed "params" column
};
using ParamMap = std::map<std::string, ParamValue>;

template <class S>
struct Configured {
  S store;
  typename S::Params params;
};

template <class List>
struct AnyStoreOf;
template <class... S>
struct AnyStoreOf<StoreList<S...>> {
  using type = std::variant<std::unique_ptr<Configured<S>>...>;
};
using AnyStore = AnyStoreOf<AllStores>::type;

// Calls f.template operator()<S>() for every registered store type, in registry order.
template <class F, class... S>
void for_each_store_type_in(StoreList<S...>, F&& f) {
  (f.template operator()<S>(), ...);
}
template <class F>
void for_each_store_type(F&& f) {
  for_each_store_type_in(AllStores{}, f);
}

const std::vector<std::string>& store_names();
std::string store_names_text();  // "a, b, c" for messages

// Throws ParamError (what() names the parameter, line says where) for an unknown store, an
// unknown parameter, a wrong type or a value outside the parameter's declared range.
AnyStore make_store(const std::string& name, const ParamMap& params);

// The store and parameter table: "name  type  default  valid  meaning" per parameter.
// Throws ParamError for an unknown store.
std::string describe_params(const std::string& store_name);

// Whether a store can take photons while they are traced (StreamingIrradianceStore).
bool store_streams(const std::string& store_name);

// Every parameter name of every registered store, in registry order, each once: the CSV's
// param_<name> columns.
const std::vector<std::string>& all_param_names();

// A configured store's engine label and its full parameters (defaults included) as text.
std::string engine_of(const AnyStore& s);
std::vector<std::pair<std::string, std::string>> params_of(const AnyStore& s);

// bench_stores' list: every store's bench_variants, each a factory of a configured store.
struct BenchVariant {
  std::string store, engine;
  std::function<AnyStore()> make;
};
std::vector<BenchVariant> bench_variants_of_all();

template <class F>
decltype(auto) with_store(AnyStore& s, F&& f) {
  return std::visit([&](auto& p) -> decltype(auto) { return f(p->store, p->params); }, s);
}
template <class F>
decltype(auto) with_store(const AnyStore& s, F&& f) {
  return std::visit([&](const auto& p) -> decltype(auto) { return f(std::as_const(p->store), std::as_const(p->params)); }, s);
}

}  // namespace octgi
