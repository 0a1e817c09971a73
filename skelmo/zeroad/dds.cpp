#include "skelmo/zeroad/dds.h"

#include <squish.h>

#include <cstdint>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "skelmo/core/error.h"

namespace skelmo::zeroad {
namespace {

// The header after the "DDS " magic (Microsoft's DDS_HEADER, 124 bytes).
struct Header {
  uint32_t size, flags, height, width, pitch, depth, mipmaps, reserved[11];
  uint32_t pf_size, pf_flags, fourcc, rgb_bits, r_mask, g_mask, b_mask, a_mask;
  uint32_t caps[4], reserved2;
};
static_assert(sizeof(Header) == 124, "DDS header layout");

constexpr uint32_t kFourCC = 0x4, kRgb = 0x40;
constexpr uint32_t fourcc(const char (&s)[5]) {
  return uint32_t(s[0]) | uint32_t(s[1]) << 8 | uint32_t(s[2]) << 16 | uint32_t(s[3]) << 24;
}

int shift_of(uint32_t mask) {
  int s = 0;
  while (mask && !(mask & 1)) mask >>= 1, ++s;
  return s;
}

}  // namespace

cv::Mat read_dds(const std::string& bytes, const std::string& where, int64_t max_pixels) {
  if (bytes.size() < 128 || bytes.compare(0, 4, "DDS ") != 0)
    throw InputError(where + ": not a DDS file (magic bytes)");
  Header h;
  std::memcpy(&h, bytes.data() + 4, sizeof h);
  if (h.size != 124 || h.pf_size != 32)
    throw InputError(where + ": DDS header size " + std::to_string(h.size) + " (expected 124)");
  // Unsigned: two 32-bit sizes overflow int64_t (fuzz_dds found the UB).
  if (h.width == 0 || h.height == 0 || uint64_t(h.width) * h.height > uint64_t(max_pixels))
    throw InputError(where + ": DDS size " + std::to_string(h.width) + " x " +
                     std::to_string(h.height) + " (limit " + std::to_string(max_pixels) +
                     " pixels)");
  const int W = int(h.width), H = int(h.height);
  const char* data = bytes.data() + 128;
  const size_t available = bytes.size() - 128;
  cv::Mat rgba(H, W, CV_8UC4);
  if (h.pf_flags & kFourCC) {
    int flags = 0;
    if (h.fourcc == fourcc("DXT1"))
      flags = squish::kDxt1;
    else if (h.fourcc == fourcc("DXT3"))
      flags = squish::kDxt3;
    else if (h.fourcc == fourcc("DXT5"))
      flags = squish::kDxt5;
    else
      throw InputError(where + ": DDS pixel format fourCC '" +
                       std::string(reinterpret_cast<const char*>(&h.fourcc), 4) +
                       "' (reads DXT1, DXT3, DXT5)");
    if (size_t(squish::GetStorageRequirements(W, H, flags)) > available)
      throw InputError(where + ": DDS data shorter than its " + std::to_string(W) + " x " +
                       std::to_string(H) + " blocks");
    squish::DecompressImage(rgba.data, W, H, data, flags);
  } else if ((h.pf_flags & kRgb) && (h.rgb_bits == 24 || h.rgb_bits == 32)) {
    const size_t step = h.rgb_bits / 8;
    if (size_t(W) * H * step > available)
      throw InputError(where + ": DDS data shorter than its " + std::to_string(W) + " x " +
                       std::to_string(H) + " pixels");
    const uint32_t masks[3] = {h.r_mask, h.g_mask, h.b_mask};
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        uint32_t p = 0;
        std::memcpy(&p, data + (size_t(y) * W + x) * step, step);
        auto* out = rgba.ptr<uint8_t>(y) + 4 * x;
        for (int c = 0; c < 3; ++c) out[c] = uint8_t((p & masks[c]) >> shift_of(masks[c]));
        out[3] = 255;
      }
  } else {
    throw InputError(where + ": DDS pixel format flags " + std::to_string(h.pf_flags) + " with " +
                     std::to_string(h.rgb_bits) + " bits (reads DXT1/3/5 and 24/32-bit RGB)");
  }
  cv::Mat rgb;
  cv::cvtColor(rgba, rgb, cv::COLOR_RGBA2RGB);
  return rgb;
}

std::string write_dds(const cv::Mat& rgb, bool dxt5) {
  cv::Mat rgba;
  cv::cvtColor(rgb, rgba, cv::COLOR_RGB2RGBA);
  const int flags = dxt5 ? squish::kDxt5 : squish::kDxt1;
  std::string blocks(squish::GetStorageRequirements(rgb.cols, rgb.rows, flags), '\0');
  squish::CompressImage(rgba.data, rgb.cols, rgb.rows, blocks.data(), flags);
  Header h{};
  h.size = 124;
  h.flags = 0x1 | 0x2 | 0x4 | 0x1000;  // caps, height, width, pixel format
  h.height = uint32_t(rgb.rows);
  h.width = uint32_t(rgb.cols);
  h.pf_size = 32;
  h.pf_flags = kFourCC;
  h.fourcc = dxt5 ? fourcc("DXT5") : fourcc("DXT1");
  h.caps[0] = 0x1000;  // texture
  std::string out = "DDS ";
  out.append(reinterpret_cast<const char*>(&h), sizeof h);
  return out + blocks;
}

}  // namespace skelmo::zeroad
