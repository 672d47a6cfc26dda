// Density-estimation kernels over a disk of radius r (Silverman 1986; Jensen 2001, 7.2).
// biweight: K(t) = 3/pi (1 - t^2)^2 for t = d/r < 1, integrates to 1 over the unit disk, so
//   E(x) = (1/r^2) sum_i P_i K(d_i / r)      (the paper's eq. in its 3.3)
// cone (Jensen): w = 1 - d / (k r), normalized by (1 - 2/(3k)) pi r^2.
#pragma once
#include <string>

#include "tracer/core/math.h"

namespace octgi {

enum class Kernel { biweight, cone };

inline float biweight(float t2) {  // t2 = (d/r)^2
  float a = 1.0f - t2;
  return t2 < 1.0f ? (3.0f / kPi) * a * a : 0.0f;
}

inline Kernel parse_kernel(const std::string& s, bool& ok) {
  ok = s == "biweight" || s == "cone";
  return s == "cone" ? Kernel::cone : Kernel::biweight;
}

// Weight of a photon at squared distance d2 from the query, for radius^2 r2; multiply the sum
// by kernel_norm(r2).
inline float kernel_weight(Kernel k, float d2, float r2, float cone_k) {
  if (k == Kernel::biweight) return biweight(d2 / r2);
  float w = 1.0f - std::sqrt(d2 / r2) / cone_k;
  return w > 0.0f ? w : 0.0f;
}

inline float kernel_norm(Kernel k, float r2, float cone_k) {
  if (k == Kernel::biweight) return 1.0f / r2;
  return 1.0f / ((1.0f - 2.0f / (3.0f * cone_k)) * kPi * r2);
}

}  // namespace octgi
