// Image writers and reader; see image_io.h.
#include "experiments/render/image_io.h"

#include <ImfArray.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <png.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

#include "tracer/core/atomic_file.h"
#include "tracer/core/error.h"

namespace octgi {

void write_exr(const Image& img, const std::string& path, const ExrAttributes& attributes) {
  make_parent_dirs(path);
  std::string tmp = temp_path_for(path);
  try {
    Imf::Header header(img.width, img.height);
    const char* names[3] = {"R", "G", "B"};
    for (const char* n : names) header.channels().insert(n, Imf::Channel(Imf::FLOAT));
    for (const auto& [name, value] : attributes) header.insert(name, Imf::StringAttribute(value));
    Imf::OutputFile file(tmp.c_str(), header);
    Imf::FrameBuffer fb;
    char* base = const_cast<char*>(reinterpret_cast<const char*>(img.pixels.data()));
    for (int c = 0; c < 3; ++c)
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), sizeof(Rgb), sizeof(Rgb) * img.width));
    file.setFrameBuffer(fb);
    file.writePixels(img.height);
  } catch (const std::exception& e) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path + ": " + e.what());
  }
  commit_temp(tmp, path);
}

Image read_exr(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path, 0, "file", "cannot open (missing)");
  try {
    Imf::InputFile file(path.c_str());
    Imath::Box2i dw = file.header().dataWindow();
    Image img(dw.max.x - dw.min.x + 1, dw.max.y - dw.min.y + 1);
    Imf::FrameBuffer fb;
    char* base = reinterpret_cast<char*>(img.pixels.data()) -
                 (static_cast<std::ptrdiff_t>(dw.min.x) + static_cast<std::ptrdiff_t>(dw.min.y) * img.width) * sizeof(Rgb);
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c)
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), sizeof(Rgb), sizeof(Rgb) * img.width));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    return img;
  } catch (const std::exception& e) {
    throw InputError(path, 0, "exr", e.what());
  }
}

ExrAttributes read_exr_attributes(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path, 0, "file", "cannot open (missing)");
  try {
    Imf::InputFile file(path.c_str());
    ExrAttributes out;
    for (auto it = file.header().begin(); it != file.header().end(); ++it)
      if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute())) out.emplace_back(it.name(), s->value());
    return out;
  } catch (const std::exception& e) {
    throw InputError(path, 0, "exr", e.what());
  }
}

void write_png(const Image& img, const std::string& path, float exposure) {
  make_parent_dirs(path);
  std::string tmp = temp_path_for(path);
  FILE* fp = std::fopen(tmp.c_str(), "wb");
  if (!fp) throw std::runtime_error("cannot write " + tmp);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(fp);
    std::filesystem::remove(tmp);
    throw std::runtime_error("libpng failed writing " + path);
  }
  png_init_io(png, fp);
  png_set_IHDR(png, info, img.width, img.height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  std::vector<unsigned char> row(static_cast<std::size_t>(img.width) * 3);
  auto srgb = [](float v) {
    v = std::clamp(v, 0.0f, 1.0f);
    v = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
    return static_cast<unsigned char>(std::lround(v * 255.0f));
  };
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      Rgb c = img.at(x, y) * exposure;
      if (!all_finite(c)) c = Rgb(1.0f, 0.0f, 1.0f);  // make NaN visible, never silently black
      row[3 * x + 0] = srgb(c.r);
      row[3 * x + 1] = srgb(c.g);
      row[3 * x + 2] = srgb(c.b);
    }
    png_write_row(png, row.data());
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(fp) != 0) {  // a full disk shows here: leave no temp file behind
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path + " (disk full or not writable)");
  }
  commit_temp(tmp, path);
}

}  // namespace octgi
