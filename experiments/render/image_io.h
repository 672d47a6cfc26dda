// Float RGB images; EXR (OpenEXR, half or float) and PNG (sRGB, 8 bit) writers, EXR reader.
// Every writer goes through a temp file renamed into place (tracer/core/atomic_file.h), so an
// interrupted run never leaves a truncated image that looks valid.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "tracer/core/huge_pages.h"
#include "tracer/core/math.h"

namespace octgi {

struct Image {
  int width = 0, height = 0;
  // Row-major, y down. A huge-page buffer: 2 MiB aligned, so a 16-pixel tile row (192 bytes,
  // three cache lines) shares no line with the neighbouring tile another thread renders.
  big_vector<Rgb> pixels;
  Image() = default;
  Image(int w, int h) : width(w), height(h), pixels(static_cast<std::size_t>(w) * h, Rgb(0.0f)) {}
  Rgb& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
  const Rgb& at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

// String attributes carried in an EXR header (name, value), e.g. a reference's cache key.
using ExrAttributes = std::vector<std::pair<std::string, std::string>>;

void write_exr(const Image& img, const std::string& path, const ExrAttributes& attributes = {});  // float channels
Image read_exr(const std::string& path);  // throws InputError when unreadable
// The header's string attributes (throws InputError when unreadable).
ExrAttributes read_exr_attributes(const std::string& path);
// Exposure multiplies before the sRGB curve; values clamp to [0, 1].
void write_png(const Image& img, const std::string& path, float exposure = 1.0f);

}  // namespace octgi
