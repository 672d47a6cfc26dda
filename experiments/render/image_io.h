// Float RGB images; EXR (OpenEXR, half or float) and PNG (sRGB, 8 bit) writers, EXR reader.
// Every writer goes through a temp file renamed into place (tracer/core/atomic_file.h), so an
// interrupted run never leaves a truncated image that looks valid.
#pragma once
#include <string>
#include <vector>

#include "tracer/core/math.h"

namespace octgi {

struct Image {
  int width = 0, height = 0;
  std::vector<Rgb> pixels;  // row-major, y down
  Image() = default;
  Image(int w, int h) : width(w), height(h), pixels(static_cast<std::size_t>(w) * h, Rgb(0.0f)) {}
  Rgb& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
  const Rgb& at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

void write_exr(const Image& img, const std::string& path);  // 32-bit float channels
Image read_exr(const std::string& path);                      // throws InputError when unreadable
// Exposure multiplies before the sRGB curve; values clamp to [0, 1].
void write_png(const Image& img, const std::string& path, float exposure = 1.0f);

}  // namespace octgi
