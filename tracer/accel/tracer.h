// The Tracer contract and the name-to-tracer table ("kd_wald", "kd_mt", "embree").
// Hot loops are templated on a concrete tracer; AnyTracer (a variant) carries the runtime
// choice to them once, via with_tracer, outside the loop.
#pragma once
#include <concepts>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "tracer/accel/embree_tracer.h"
#include "tracer/accel/kdtree.h"

namespace octgi {

template <class T>
concept Tracer = requires(const T& t, const Ray& r) {
  { t.intersect(r) } -> std::same_as<Hit>;
  { t.occluded(r) } -> std::same_as<bool>;
  { t.build_seconds() } -> std::convertible_to<double>;
  { t.memory_bytes() } -> std::convertible_to<std::size_t>;
};

// A tracer that also traces packets of up to kRayPacket rays of one origin together, each hit
// the one intersect() gives (the gatherer's primary rays use it where it exists).
template <class T>
concept PacketTracer = Tracer<T> && requires(const T& t, const Ray* rays, Hit* hits, int n) {
  t.intersect_packet(rays, hits, n);
};

// A packet tracer that also culls the primary rays of one camera by precomputed image-plane
// rectangles of its triangles (eye_windows.h), each hit still intersect()'s.
template <class T>
concept EyeCullingTracer = PacketTracer<T> && requires(const T& t, const Ray* rays, Hit* hits, int n,
                                                       const std::vector<Triangle>& tris, const Camera& cam) {
  { t.eye_windows(tris, cam, 1) } -> std::same_as<EyeWindows>;
  t.intersect_packet(rays, hits, n, static_cast<const EyeWindows*>(nullptr));
};

static_assert(Tracer<KdWaldTracer>);
static_assert(Tracer<KdMtTracer>);
static_assert(Tracer<EmbreeTracer>);
static_assert(PacketTracer<KdWaldTracer> && PacketTracer<KdMtTracer>);
static_assert(EyeCullingTracer<KdWaldTracer> && !EyeCullingTracer<KdMtTracer> && !EyeCullingTracer<EmbreeTracer>);

using AnyTracer = std::variant<std::unique_ptr<KdWaldTracer>, std::unique_ptr<KdMtTracer>,
                               std::unique_ptr<EmbreeTracer>>;

inline const std::vector<std::string>& tracer_names() {
  static const std::vector<std::string> names = {"kd_wald", "kd_mt", "embree"};
  return names;
}

// Throws std::invalid_argument naming the unknown tracer and the valid ones.
AnyTracer make_tracer(const std::string& name, const Scene& scene);

template <class F>
decltype(auto) with_tracer(const AnyTracer& t, F&& f) {
  return std::visit([&](const auto& p) -> decltype(auto) { return f(*p); }, t);
}

}  // namespace octgi
