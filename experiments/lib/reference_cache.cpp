// Reference cache keys, noise and files; see reference_cache.h.
#include "experiments/lib/reference_cache.h"

#include <cstdio>
#include <cstring>
#include <filesystem>

namespace octgi {
namespace {

// FNV-1a, 64 bit: enough to tell scenes apart, no dependency.
struct Hasher {
  std::uint64_t h = 0xcbf29ce484222325ull;
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 0x100000001b3ull;
  }
  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof v);
  }
};

}  // namespace

std::string reference_key(const Scene& scene, const ReferenceSpec& spec) {
  Hasher h;
  h.value(kPathTracerVersion);
  h.value(spec.width), h.value(spec.height), h.value(spec.spp), h.value(spec.seed);
  h.value(scene.triangles.size());
  h.bytes(scene.triangles.data(), scene.triangles.size() * sizeof(Triangle));
  h.bytes(scene.material_of.data(), scene.material_of.size() * sizeof(std::uint32_t));
  h.value(scene.materials.size());
  for (const Material& m : scene.materials) h.value(m.albedo), h.value(m.emission);
  h.value(scene.point_lights.size());
  for (const PointLight& l : scene.point_lights) h.value(l.position), h.value(l.intensity);
  const Camera& c = scene.camera;
  h.value(c.eye), h.value(c.look_at), h.value(c.up), h.value(c.fov_deg), h.value(c.width), h.value(c.height);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h.h));
  return hex;
}

CombinedHalves combine_halves(const Image& a, int na, const Image& b, int nb, const std::vector<std::uint8_t>& mask) {
  const double n = na + nb;
  CombinedHalves c{Image(a.width, a.height)};
  for (std::size_t i = 0; i < a.pixels.size(); ++i)
    c.mean.pixels[i] = (a.pixels[i] * static_cast<float>(na) + b.pixels[i] * static_cast<float>(nb)) / static_cast<float>(n);
  c.noise = difference_noise(a, b, c.mean, static_cast<double>(na) * nb / (n * n), mask);
  return c;
}

std::string reference_path(const std::string& dir, const std::string& stem, const ReferenceSpec& spec, const std::string& key) {
  return dir + "/" + stem + "_" + std::to_string(spec.width) + "x" + std::to_string(spec.height) + "_" +
         std::to_string(spec.spp) + "spp_seed" + std::to_string(spec.seed) + "_" + key + ".exr";
}

bool read_cached_reference(const std::string& path, const std::string& key, Reference& out) {
  if (!std::filesystem::exists(path)) return false;
  try {
    std::string stored_key, noise;
    for (const auto& [name, value] : read_exr_attributes(path)) {
      if (name == "octgi_reference_key") stored_key = value;
      if (name == "octgi_reference_noise") noise = value;
    }
    if (stored_key != key || noise.empty()) return false;  // not ours, or written before keys: render again
    out.image = read_exr(path);
    out.noise = std::stod(noise);
    out.rendered = false;
    return true;
  } catch (const std::exception&) {
    return false;  // unreadable: render again, overwriting it
  }
}

void write_cached_reference(const Reference& r) {
  char noise[32];
  std::snprintf(noise, sizeof noise, "%.9g", r.noise);
  write_exr(r.image, r.path, {{"octgi_reference_key", r.key}, {"octgi_reference_noise", noise}});
  write_png(r.image, r.path.substr(0, r.path.size() - 4) + ".png");
}

}  // namespace octgi
