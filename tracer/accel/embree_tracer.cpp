// Embree 3 scene setup; see embree_tracer.h.
#include "tracer/accel/embree_tracer.h"

#include <chrono>
#include <cstring>
#include <unordered_map>
#include <vector>

#include "tracer/core/rng.h"
#include <stdexcept>
#include <string>

namespace octgi {

bool EmbreeTracer::memory_monitor(void* self, ssize_t bytes, bool) {
  static_cast<EmbreeTracer*>(self)->memory_counter_ += bytes;
  return true;
}

EmbreeTracer::EmbreeTracer(const Scene& scene, bool robust) {
  device_ = rtcNewDevice("verbose=0");
  if (!device_) throw std::runtime_error("embree: rtcNewDevice failed");
  rtcSetDeviceMemoryMonitorFunction(device_, &EmbreeTracer::memory_monitor, this);
  auto t0 = std::chrono::steady_clock::now();
  scene_ = rtcNewScene(device_);
  rtcSetSceneFlags(scene_, robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  // Shared vertices (bit-identical positions merged): Embree's watertightness guarantee in
  // robust mode holds for triangles that index the same vertex, not for equal copies.
  const std::size_t n = scene.triangles.size();
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> buckets;
  std::vector<vec3> unique;
  std::vector<unsigned> tri_index(3 * n);
  auto bits = [](float f) { std::uint32_t b; std::memcpy(&b, &f, 4); return static_cast<std::uint64_t>(b); };
  for (std::size_t i = 0; i < n; ++i) {
    const Triangle& t = scene.triangles[i];
    const vec3* v[3] = {&t.v0, &t.v1, &t.v2};
    for (int j = 0; j < 3; ++j) {
      const vec3& p = *v[j];
      std::uint64_t key = mix64(bits(p.x) ^ mix64(bits(p.y) ^ mix64(bits(p.z))));
      auto& bucket = buckets[key];
      std::uint32_t found = kNoPrim;
      for (std::uint32_t k : bucket)
        if (unique[k] == p) found = k;
      if (found == kNoPrim) {
        found = static_cast<std::uint32_t>(unique.size());
        unique.push_back(p);
        bucket.push_back(found);
      }
      tri_index[3 * i + j] = found;
    }
  }
  auto* verts = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                            3 * sizeof(float), unique.size()));
  auto* index = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                               3 * sizeof(unsigned), n));
  for (std::size_t i = 0; i < unique.size(); ++i) {
    verts[3 * i + 0] = unique[i].x;
    verts[3 * i + 1] = unique[i].y;
    verts[3 * i + 2] = unique[i].z;
  }
  std::memcpy(index, tri_index.data(), tri_index.size() * sizeof(unsigned));
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene_, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(scene_);
  build_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  memory_bytes_ = static_cast<std::size_t>(std::max<long long>(0, memory_counter_.load()));
  if (rtcGetDeviceError(device_) != RTC_ERROR_NONE) throw std::runtime_error("embree: scene build failed");
}

EmbreeTracer::~EmbreeTracer() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

}  // namespace octgi
