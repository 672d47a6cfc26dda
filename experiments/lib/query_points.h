// Recorded store-query points (gather hits) on disk, for store benchmarks: a little-endian
// binary file, magic "OCTGIQP1", a uint64 count, then count x 6 float32 (position, normal).
// Written atomically; reading checks the magic, the count against the file size, and finiteness.
#pragma once
#include <string>
#include <vector>

#include "stores/irradiance_store.h"

namespace octgi {

void write_query_points(const std::string& path, const std::vector<QueryPoint>& points);
std::vector<QueryPoint> read_query_points(const std::string& path);  // InputError when malformed

}  // namespace octgi
