// Image error metrics; see metrics.h.
#include "experiments/lib/metrics.h"

#include <stdexcept>

namespace octgi {

ImageError image_error(const Image& img, const Image& ref, const std::vector<std::uint8_t>& mask) {
  if (img.width != ref.width || img.height != ref.height)
    throw std::invalid_argument("image_error: image " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                                " vs reference " + std::to_string(ref.width) + "x" + std::to_string(ref.height));
  double se = 0, rel = 0, sm = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < img.pixels.size(); ++i) {
    if (!mask.empty() && mask[i]) continue;
    ++n;
    for (int c = 0; c < 3; ++c) {
      const double a = img.pixels[i][c], b = ref.pixels[i][c];
      const double d = a - b;
      se += d * d;
      rel += d * d / (b * b + 0.01);
      const double denom = std::abs(a) + std::abs(b);
      if (denom > 0) sm += 2.0 * std::abs(d) / denom;
    }
  }
  ImageError e;
  e.pixels = n;
  if (n == 0) return e;
  const double count = 3.0 * static_cast<double>(n);
  e.rmse = std::sqrt(se / count);
  e.relmse = rel / count;
  e.smape = sm / count;
  return e;
}

}  // namespace octgi
