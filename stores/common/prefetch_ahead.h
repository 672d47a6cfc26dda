// for_each_prefetched: a loop over n independent lookups, software-pipelined. Lookup i's address
// is computed and its cache line requested kAhead lookups before use(i, address) reads it, so
// about kAhead misses are in flight from the first lookup to the last (requesting a whole chunk
// first and then reading it waits at every chunk's start). The addresses wait in a ring of kAhead.
// Used by LeafAnswers' batched queries and by the benchmark's memory floor, which mirrors them.
// Cost: one address computation, one prefetch and one use per lookup; no allocation.
#pragma once
#include <algorithm>
#include <cstddef>

namespace octgi {

// address_of(i) -> Address; prefetch(const Address&) requests its line; use(i, address) for each
// i in order.
template <std::size_t kAhead, class Address, class AddressOf, class Prefetch, class Use>
inline void for_each_prefetched(std::size_t n, AddressOf&& address_of, Prefetch&& prefetch, Use&& use) {
  Address ahead[kAhead];
  for (std::size_t i = 0; i < std::min(n, kAhead); ++i) prefetch(ahead[i] = address_of(i));
  for (std::size_t i = 0; i < n; ++i) {
    Address& slot = ahead[i % kAhead];
    const Address a = slot;
    if (i + kAhead < n) prefetch(slot = address_of(i + kAhead));
    use(i, a);
  }
}

}  // namespace octgi
