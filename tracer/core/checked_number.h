// The one place where a number read from input becomes a narrower type. A read value is a
// double (PLY, TOML, glTF accessors); before it becomes a float or an index it must be finite,
// in range *as a double* (a cast of NaN, 1e30 or inf to an integer is undefined behaviour, and
// a double of 1e39 narrows to an infinite float), and for an index, integral. Each check
// returns false instead of converting, so the caller names the file, line and field.
#pragma once
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

namespace octgi {

// Largest coordinate magnitude a scene may have: a triangle's area is the length of a cross
// product of edges, so float must hold edge^4: (2e9)^4 * 3 = 4.8e37 < FLT_MAX = 3.4e38. Scenes
// from 1e-4 to 1e6 units are tested (tests/scene_input_test.cpp).
inline constexpr double kMaxCoordinate = 1e9;
// Largest total emitted power per channel (W): photon powers and image sums of it stay finite
// in float with a margin of 1e8 for sums over a render.
inline constexpr double kMaxTotalPower = 1e30;

// Largest |component| of v, in double.
template <class V>
double max_abs(const V& v) {
  return std::fmax(std::fabs(static_cast<double>(v.x)), std::fmax(std::fabs(static_cast<double>(v.y)), std::fabs(static_cast<double>(v.z))));
}

// v as a float if it is finite and within float range.
inline bool to_float(double v, float& out) {
  if (!std::isfinite(v) || std::fabs(v) > static_cast<double>(FLT_MAX)) return false;
  out = static_cast<float>(v);
  return true;
}

// v as an index if it is an integer in [0, limit).
inline bool to_index(double v, std::uint64_t limit, std::uint64_t& out) {
  if (!(v >= 0.0 && v < static_cast<double>(limit)) || v != std::floor(v)) return false;
  out = static_cast<std::uint64_t>(v);
  return true;
}

// A number for a message, whatever it is (nan, inf, 1e30): never a cast.
inline std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace octgi
