// Sample patterns shared by the gatherer and the path tracer: stratified 2D points for pixel
// samples, gather directions and reference irradiance estimates. O(1) per sample.
#pragma once
#include <cmath>

namespace octgi::detail {

// Stratified sample k of n in 2D: a grid when n is a square, else a Fibonacci lattice.
inline void stratified_2d(int k, int n, float shift_u, float shift_v, float& u, float& v) {
  int side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n))));
  if (side * side == n) {
    u = (static_cast<float>(k % side) + shift_u) / static_cast<float>(side);
    v = (static_cast<float>(k / side) + shift_v) / static_cast<float>(side);
    return;
  }
  u = (static_cast<float>(k) + shift_u) / static_cast<float>(n);
  float f = static_cast<float>(k) * 0.61803398875f + shift_v;
  v = f - std::floor(f);
}

}  // namespace octgi::detail
