#include "skelmo/zoo/texture.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace skelmo::zoo {
namespace {

SKELMO_ENUM(Pattern, solid, stripes, rings, spots, gradient, checker, mottled)

// HSV in [0, 1] (hue wraps) to 8-bit RGB.
cv::Vec3b hsv(float h, float s, float v) {
  h = (h - std::floor(h)) * 6.0f;
  const int i = int(h) % 6;
  const float f = h - std::floor(h), p = v * (1 - s), q = v * (1 - s * f),
              t = v * (1 - s * (1 - f));
  float r = v, g = t, b = p;
  switch (i) {
    case 1:
      r = q, g = v, b = p;
      break;
    case 2:
      r = p, g = v, b = t;
      break;
    case 3:
      r = p, g = q, b = v;
      break;
    case 4:
      r = t, g = p, b = v;
      break;
    case 5:
      r = v, g = p, b = q;
      break;
    default:
      break;
  }
  auto byte = [](float x) { return uchar(std::lround(std::clamp(x, 0.0f, 1.0f) * 255.0f)); };
  return {byte(r), byte(g), byte(b)};
}

cv::Vec3b mix(const cv::Vec3b& a, const cv::Vec3b& b, float t) {
  cv::Vec3b out;
  for (int c = 0; c < 3; ++c) out[c] = uchar(std::lround(a[c] + (float(b[c]) - a[c]) * t));
  return out;
}

// Fills `band` (u across, v down) with `pattern` in colours a and b.
void paint(cv::Mat band, Pattern pattern, const cv::Vec3b& a, const cv::Vec3b& b, Rng& rng) {
  const int W = band.cols, H = band.rows;
  const int count = rng.integer(2, 6);         // stripes, rings, checker cells
  const float width = rng.range(0.25f, 0.6f);  // duty of the second colour
  const float noise = rng.range(0.0f, 0.12f);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const float u = (x + 0.5f) / W, v = (y + 0.5f) / H;
      float t = 0;
      switch (pattern) {
        case Pattern::solid:
          t = 0;
          break;
        case Pattern::stripes:
          t = std::fmod(v * count * 2, 1.0f) < width ? 1.0f : 0.0f;
          break;
        case Pattern::rings:
          t = std::fmod(u * count * 2, 1.0f) < width ? 1.0f : 0.0f;
          break;
        case Pattern::gradient:
          t = v;
          break;
        case Pattern::checker:
          t = (int(u * count * 2) + int(v * count)) % 2 == 0 ? 1.0f : 0.0f;
          break;
        case Pattern::mottled:
          t = 0.5f + 0.25f * std::sin(17.0f * u + 5.0f * std::sin(9.0f * v)) +
              0.25f * std::sin(23.0f * v + 3.0f * u);
          break;
        case Pattern::spots:
          t = 0;
          break;
      }
      band.at<cv::Vec3b>(y, x) = mix(a, b, t);
    }
  if (pattern == Pattern::spots) {
    const int spots = rng.integer(4, 12);
    for (int k = 0; k < spots; ++k) {
      const cv::Point centre(rng.integer(0, W - 1), rng.integer(0, H - 1));
      const int radius = rng.integer(2, 6);
      for (int wrap = -1; wrap <= 1; ++wrap)  // u wraps around the tube
        cv::circle(band, centre + cv::Point(wrap * W, 0), radius, cv::Scalar(b[0], b[1], b[2]),
                   cv::FILLED, cv::LINE_AA);
    }
  }
  // Per-texel grain, deterministic from the rng.
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const float g = 1.0f + noise * (rng.uniform() * 2.0f - 1.0f);
      cv::Vec3b& p = band.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) p[c] = uchar(std::clamp(p[c] * g, 0.0f, 255.0f));
    }
}

}  // namespace

cv::Mat part_atlas(Rng& rng) {
  const int parts = int(enum_names(Part{}).size());
  cv::Mat atlas(kAtlasBand * parts, kAtlasWidth, CV_8UC3);
  const float hue = rng.uniform(), saturation = rng.range(0.35f, 0.85f);
  for (int p = 0; p < parts; ++p) {
    // Each part its own hue offset from the character's, so parts differ and characters too.
    const float h = hue + 0.11f * float(p) + rng.range(-0.05f, 0.05f);
    const float s = std::clamp(saturation + rng.range(-0.25f, 0.25f), 0.1f, 1.0f);
    const float v = rng.range(0.45f, 0.95f);
    const cv::Vec3b a = hsv(h, s, v);
    const cv::Vec3b b = hsv(h + rng.range(0.1f, 0.5f), rng.range(0.2f, 1.0f),
                            v > 0.7f ? rng.range(0.15f, 0.45f) : rng.range(0.75f, 1.0f));
    const Pattern pattern = Pattern(rng.integer(0, int(enum_names(Pattern{}).size()) - 1));
    paint(atlas(cv::Rect(0, p * kAtlasBand, kAtlasWidth, kAtlasBand)), pattern, a, b, rng);
  }
  return atlas;
}

float atlas_v(Part part, float v) {
  const float parts = float(enum_names(Part{}).size());
  return (float(int(part)) + 0.06f + 0.88f * std::clamp(v, 0.0f, 1.0f)) / parts;
}

}  // namespace skelmo::zoo
