// Embree 3 scene setup; see embree_tracer.h.
#include "tracer/embree_tracer.h"

#include <chrono>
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
  const std::size_t n = scene.triangles.size();
  auto* verts = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                            RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * n));
  auto* index = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                               RTC_FORMAT_UINT3, 3 * sizeof(unsigned), n));
  for (std::size_t i = 0; i < n; ++i) {
    const Triangle& t = scene.triangles[i];
    const vec3* v[3] = {&t.v0, &t.v1, &t.v2};
    for (int j = 0; j < 3; ++j) {
      verts[9 * i + 3 * j + 0] = v[j]->x;
      verts[9 * i + 3 * j + 1] = v[j]->y;
      verts[9 * i + 3 * j + 2] = v[j]->z;
      index[3 * i + j] = static_cast<unsigned>(3 * i + j);
    }
  }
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
