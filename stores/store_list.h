// The store registry: one line per store. Everything that enumerates stores is derived from
// AllStores: the runtime name-to-store table and AnyStore (experiments/lib/store_table.h),
// bench_stores' store list (each store's bench_variants), and the typed test suite every store
// passes (tests/store_contract_test.cpp).
//
// Adding a store: a folder stores/NAME/ whose header NAME_store.h defines the store (a Params
// struct with visit(), build, irradiance, memory_bytes, a static name, and
// static_assert(IrradianceStore<...>)), plus its line below. The build finds the folder's
// header and sources itself (CMakeLists.txt globs stores/*/*_store.h into the generated
// header included here); stores/fixed_radius/ is the smallest worked example.
#pragma once
#include "octgi/store_headers.h"  // generated: #include of every stores/*/*_store.h

namespace octgi {

template <class... Stores>
struct StoreList {};

using AllStores = StoreList<
    KdKnnStore,
    KdPrecomputedStore,
    ReferenceStore,
    OctreeSplatStore,
    KdToOctreeStore,
    FixedRadiusStore>;

}  // namespace octgi
