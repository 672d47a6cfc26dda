// Name-to-tracer table; see tracer.h.
#include "tracer/accel/tracer.h"

#include <stdexcept>

namespace octgi {

AnyTracer make_tracer(const std::string& name, const Scene& scene) {
  if (name == "kd_wald") return std::make_unique<KdWaldTracer>(scene);
  if (name == "kd_mt") return std::make_unique<KdMtTracer>(scene);
  if (name == "embree") return std::make_unique<EmbreeTracer>(scene);
  std::string valid;
  for (const auto& n : tracer_names()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown tracer '" + name + "' (valid: " + valid + ")");
}

}  // namespace octgi
