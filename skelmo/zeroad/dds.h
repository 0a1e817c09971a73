#pragma once
// DDS textures as the game ships them: DXT1 or DXT5 blocks (decoded by libsquish) or uncompressed
// 24/32-bit pixels; only the top mipmap level is read.
#include <opencv2/core.hpp>

#include <string>

namespace skelmo::zeroad {

// The image as CV_8UC3 RGB (alpha dropped, as Material::texture wants); InputError naming
// `where` and the header field that is wrong. Images over `max_pixels` are refused.
cv::Mat read_dds(const std::string& bytes, const std::string& where,
                 int64_t max_pixels = int64_t(8192) * 8192);

// A DXT1/DXT5 (`dxt5`) DDS of an RGB image, one mip level (test fixtures and fuzz seeds).
std::string write_dds(const cv::Mat& rgb, bool dxt5);

}  // namespace skelmo::zeroad
