// Sample patterns shared by the gatherer and the path tracer: stratified 2D points for pixel
// samples, gather directions and reference irradiance estimates. O(1) per sample.
#pragma once
#include <cmath>

namespace octgi::detail {

// Sample k of n in 2D: a rank-1 lattice (k / n, frac(k / phi)), the Fibonacci lattice's
// generator for any n, shifted by (shift_u, shift_v) modulo 1 (Cranley-Patterson rotation, a
// fresh shift per pixel). Every n gets the same kind of point set: the regular grid once used
// for square n, with one shared shift, was measurably noisier at 16 and 64 gather rays than at
// the counts beside them (issue 11).
inline void stratified_2d(int k, int n, float shift_u, float shift_v, float& u, float& v) {
  u = (static_cast<float>(k) + shift_u) / static_cast<float>(n);
  // f >= 0 (k >= 0, shifts in [0, 1)) and below 2^31, so truncation is floor; unlike floor it
  // vectorizes without -fno-trapping-math (the gatherer's per-block loop).
  const float f = static_cast<float>(k) * 0.61803398875f + shift_v;
  v = f - static_cast<float>(static_cast<int>(f));
}

}  // namespace octgi::detail
