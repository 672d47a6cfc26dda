// The photon record: what the photon tracer produces and every irradiance store consumes. Data
// only (no tracer, no Embree), so a store's object files see nothing of ray tracing.
#pragma once
#include <cstdint>

#include "tracer/core/huge_pages.h"
#include "tracer/core/math.h"

namespace octgi {

struct Photon {
  vec3 position;
  vec3 normal;    // unit surface normal on the side the photon arrived from
  vec3 incident;  // unit direction back toward where the photon came from
  Rgb power;      // W per channel
  std::uint32_t bounce;  // 0 for a photon straight from the light
};

// Photon lists run to hundreds of MB: in huge pages, where a 4 KiB page fault would cost more
// than the work done on the page (tracer/core/huge_pages.h).
using PhotonList = big_vector<Photon>;

}  // namespace octgi
