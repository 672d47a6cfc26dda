// EmbreeTracer: Intel Embree 3 (rtcIntersect1 / rtcOccluded1) over the scene's triangles, the
// speed reference every other tracer is measured against in the same process.
// `robust` sets RTC_SCENE_FLAG_ROBUST (watertight edge handling, slower).
// Embree memory is reported by its device memory monitor callback.
#pragma once
#include <atomic>
#include <embree3/rtcore.h>

#include "tracer/core/math.h"
#include "tracer/scene/scene.h"

namespace octgi {

class EmbreeTracer {
 public:
  static constexpr std::string_view name = "embree";
  explicit EmbreeTracer(const Scene& scene, bool robust = false);
  ~EmbreeTracer();
  EmbreeTracer(const EmbreeTracer&) = delete;
  EmbreeTracer& operator=(const EmbreeTracer&) = delete;

  Hit intersect(const Ray& ray) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    rh.ray.org_x = ray.origin.x;
    rh.ray.org_y = ray.origin.y;
    rh.ray.org_z = ray.origin.z;
    rh.ray.dir_x = ray.dir.x;
    rh.ray.dir_y = ray.dir.y;
    rh.ray.dir_z = ray.dir.z;
    rh.ray.tnear = ray.tmin;
    rh.ray.tfar = ray.tmax;
    rh.ray.mask = 0xffffffffu;
    rh.ray.flags = 0;
    rh.ray.time = 0.0f;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene_, &ctx, &rh);
    Hit hit;
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
      hit.t = rh.ray.tfar;
      hit.prim = rh.hit.primID;
      hit.u = rh.hit.u;
      hit.v = rh.hit.v;
    }
    return hit;
  }

  bool occluded(const Ray& ray) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r;
    r.org_x = ray.origin.x;
    r.org_y = ray.origin.y;
    r.org_z = ray.origin.z;
    r.dir_x = ray.dir.x;
    r.dir_y = ray.dir.y;
    r.dir_z = ray.dir.z;
    r.tnear = ray.tmin;
    r.tfar = ray.tmax;
    r.mask = 0xffffffffu;
    r.flags = 0;
    r.time = 0.0f;
    rtcOccluded1(scene_, &ctx, &r);
    return r.tfar < 0.0f;  // Embree sets tfar = -inf on occlusion
  }

  double build_seconds() const { return build_seconds_; }
  std::size_t memory_bytes() const { return memory_bytes_; }

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  double build_seconds_ = 0;
  std::size_t memory_bytes_ = 0;
  std::atomic<long long> memory_counter_{0};
  static bool memory_monitor(void* self, ssize_t bytes, bool post);
};

}  // namespace octgi
