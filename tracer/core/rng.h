// PCG32 random numbers (O'Neill 2014) with explicit streams, and a seed mixer.
// Every photon, pixel and sample derives its own stream from (seed, index), so results never
// depend on thread count or scheduling. Never seeded from the clock.
#pragma once
#include <cstdint>

namespace octgi {

inline std::uint64_t mix64(std::uint64_t x) {  // splitmix64 finalizer
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

class Pcg32 {
 public:
  Pcg32() = default;  // unseeded, a placeholder in arrays: assign a seeded generator before drawing
  Pcg32(std::uint64_t seed, std::uint64_t stream) : inc_((mix64(stream) << 1u) | 1u) {
    next_u32();
    state_ += mix64(seed);
    next_u32();
  }
  std::uint32_t next_u32() {
    std::uint64_t old = state_;
    state_ = old * 6364136223846793005ull + inc_;
    auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
    auto rot = static_cast<std::uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((-rot) & 31));
  }
  // Uniform in [0, 1): 24 random mantissa bits, never rounds up to 1.
  float uniform() { return static_cast<float>(next_u32() >> 8) * 0x1.0p-24f; }

 private:
  std::uint64_t state_ = 0;
  std::uint64_t inc_ = 1;
};

}  // namespace octgi
