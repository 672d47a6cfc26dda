// Error metrics; see metrics.h.
#include "experiments/lib/metrics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace octgi {

RelativeError relative_error(const double* x, const double* r, std::size_t n, double fixed_mean_ref) {
  RelativeError e;
  e.samples = n;
  if (n == 0) return e;
  double mean_r = 0, mean_diff = 0, se = 0, sm = 0;
  for (std::size_t i = 0; i < n; ++i) mean_r += r[i];
  mean_r /= static_cast<double>(n);
  const double eps = relmse_eps(fixed_mean_ref >= 0 ? fixed_mean_ref : mean_r);
  std::vector<double> terms(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double d = x[i] - r[i];
    se += d * d;
    mean_diff += d;
    terms[i] = relmse_term(x[i], r[i], eps);
    const double s = std::abs(x[i]) + std::abs(r[i]);
    if (s > 0) sm += 2.0 * std::abs(d) / s;
  }
  const double count = static_cast<double>(n);
  double total = 0;
  for (double t : terms) total += t;
  e.relmse = total / count;
  // Trimmed: the largest floor(0.1% n) terms dropped.
  const std::size_t drop = n / 1000;
  if (drop > 0) {
    std::nth_element(terms.begin(), terms.end() - static_cast<std::ptrdiff_t>(drop), terms.end());
    double dropped = 0;
    for (std::size_t i = n - drop; i < n; ++i) dropped += terms[i];
    e.relmse_trimmed = (total - dropped) / static_cast<double>(n - drop);
  } else {
    e.relmse_trimmed = e.relmse;
  }
  e.bias = mean_r > 0 ? mean_diff / count / mean_r : 0.0;
  e.rmse = std::sqrt(se / count);
  e.smape = sm / count;
  return e;
}

namespace {

// The reference's mean over unmasked samples (channels), and how many there are.
std::pair<double, std::size_t> masked_mean(const Image& ref, const std::vector<std::uint8_t>& mask) {
  double mean = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < ref.pixels.size(); ++i)
    if (mask.empty() || !mask[i])
      for (int c = 0; c < 3; ++c) mean += ref.pixels[i][c], ++count;
  return {count ? mean / static_cast<double>(count) : 0.0, count};
}

}  // namespace

double difference_noise(const Image& a, const Image& b, const Image& ref, double weight,
                        const std::vector<std::uint8_t>& mask) {
  if (a.pixels.size() != ref.pixels.size() || b.pixels.size() != ref.pixels.size())
    throw std::invalid_argument("difference_noise: image sizes differ");
  const auto [mean, count] = masked_mean(ref, mask);
  if (!count) return 0;
  const double eps = relmse_eps(mean);
  double sum = 0;
  for (std::size_t i = 0; i < ref.pixels.size(); ++i) {
    if (!mask.empty() && mask[i]) continue;
    for (int c = 0; c < 3; ++c) {
      const double d = static_cast<double>(a.pixels[i][c]) - b.pixels[i][c], r = ref.pixels[i][c];
      const double denom = r * r + eps;
      if (denom > 0) sum += weight * d * d / denom;
    }
  }
  return sum / static_cast<double>(count);
}

ErrorDecomposition decompose_error(const Image& run, const Image& other_seed, const Image& converged, double samples_ratio,
                                   const Image& ref, double reference_noise, const std::vector<std::uint8_t>& mask) {
  ErrorDecomposition d;
  d.total = image_error(run, ref, mask).relmse;
  d.noise = difference_noise(run, other_seed, ref, 0.5, mask);
  d.converged = image_error(converged, ref, mask).relmse;
  d.reference_noise = reference_noise;
  d.store = d.converged - d.noise * samples_ratio - reference_noise;
  return d;
}

ImageError image_error(const Image& img, const Image& ref, const std::vector<std::uint8_t>& mask) {
  if (img.width != ref.width || img.height != ref.height)
    throw std::invalid_argument("image_error: image " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                                " vs reference " + std::to_string(ref.width) + "x" + std::to_string(ref.height));
  std::vector<double> x, r;
  x.reserve(3 * img.pixels.size());
  r.reserve(3 * img.pixels.size());
  std::size_t pixels = 0;
  for (std::size_t i = 0; i < img.pixels.size(); ++i) {
    if (!mask.empty() && mask[i]) continue;
    ++pixels;
    for (int c = 0; c < 3; ++c) {
      x.push_back(img.pixels[i][c]);
      r.push_back(ref.pixels[i][c]);
    }
  }
  ImageError e;
  static_cast<RelativeError&>(e) = relative_error(x.data(), r.data(), x.size());
  e.pixels = pixels;
  return e;
}

Image error_map(const Image& img, const Image& ref, const std::vector<std::uint8_t>& mask) {
  if (img.width != ref.width || img.height != ref.height) throw std::invalid_argument("error_map: image sizes differ");
  const double eps = relmse_eps(masked_mean(ref, mask).first);
  // Ramp stops (sRGB), evenly spaced over log10(term) in [-4, 0].
  static const float stops[5][3] = {{0, 0, 0}, {0.1f, 0.2f, 0.9f}, {0.9f, 0.1f, 0.1f}, {1.0f, 0.85f, 0.1f}, {1, 1, 1}};
  auto linear = [](float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); };
  Image out(img.width, img.height);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) {
    if (!mask.empty() && mask[i]) {
      out.pixels[i] = Rgb(linear(0.5f));
      continue;
    }
    double term = 0;
    for (int c = 0; c < 3; ++c) term += relmse_term(img.pixels[i][c], ref.pixels[i][c], eps);
    term /= 3;
    const double u = std::clamp((std::log10(std::max(term, 1e-12)) + 4.0) / 4.0, 0.0, 1.0) * 4.0;
    const int k = std::min(3, static_cast<int>(u));
    const float a = static_cast<float>(u - k);
    for (int c = 0; c < 3; ++c) out.pixels[i][c] = linear(stops[k][c] * (1 - a) + stops[k + 1][c] * a);
  }
  return out;
}

Image box_downscale(const Image& img, int f) {
  if (f <= 1) return img;
  Image out(img.width / f, img.height / f);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      Rgb s(0.0f);
      for (int j = 0; j < f; ++j)
        for (int i = 0; i < f; ++i) s += img.at(x * f + i, y * f + j);
      out.at(x, y) = s / static_cast<float>(f * f);
    }
  return out;
}

std::size_t black_where_lit(const Image& img, const Image& ref, int f, const std::vector<std::uint8_t>& mask) {
  if (f < 1 || img.width != ref.width * f || img.height != ref.height * f)
    throw std::invalid_argument("black_where_lit: image is not the reference's size times " + std::to_string(f));
  std::size_t count = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const std::size_t r = static_cast<std::size_t>(y / f) * ref.width + static_cast<std::size_t>(x / f);
      if (!mask.empty() && mask[r]) continue;
      const Rgb a = img.at(x, y), b = ref.pixels[r];
      count += a.r == 0 && a.g == 0 && a.b == 0 && (b.r > 0 || b.g > 0 || b.b > 0);
    }
  return count;
}

}  // namespace octgi
