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
  Pcg32(std::uint64_t seed, std::uint64_t stream) { seed_state(seed, stream, state_, inc_); }
  std::uint32_t next_u32() { return step(state_, inc_); }
  // Uniform in [0, 1): 24 random mantissa bits, never rounds up to 1.
  float uniform() { return to_uniform(next_u32()); }

  // The generator's parts, shared with Pcg32Lanes so both draw the same numbers.
  static void seed_state(std::uint64_t seed, std::uint64_t stream, std::uint64_t& state, std::uint64_t& inc) {
    inc = (mix64(stream) << 1u) | 1u;
    state = 0;
    step(state, inc);
    state += mix64(seed);
    step(state, inc);
  }
  static std::uint32_t step(std::uint64_t& state, std::uint64_t inc) {
    const std::uint64_t old = state;
    state = old * 6364136223846793005ull + inc;
    auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
    auto rot = static_cast<std::uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((-rot) & 31));
  }
  static float to_uniform(std::uint32_t u) { return static_cast<float>(u >> 8) * 0x1.0p-24f; }

 private:
  std::uint64_t state_ = 0;
  std::uint64_t inc_;
};

// N Pcg32 streams side by side, as arrays, so that a loop drawing one number from each
// vectorizes (the gatherer's 4x4 pixel blocks). Lane l draws exactly what Pcg32(seed, stream l)
// would.
template <int N>
struct Pcg32Lanes {
  alignas(64) std::uint64_t state[N], inc[N];
  void seed(int lane, std::uint64_t seed, std::uint64_t stream) { Pcg32::seed_state(seed, stream, state[lane], inc[lane]); }
  // One uniform from each of lanes [0, n) into out.
  void uniform(float* out, int n) {
    for (int l = 0; l < n; ++l) out[l] = Pcg32::to_uniform(Pcg32::step(state[l], inc[l]));
  }
};

}  // namespace octgi
