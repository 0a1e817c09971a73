#pragma once
// The pixel size an encoded PNG or JPEG declares, read from its header without decoding: a file
// of a few dozen bytes can claim 60,000 x 60,000 pixels, which a decoder would allocate whole
// (10 GB) before finding the data missing.
#include <cstddef>
#include <cstdint>
#include <string>

namespace skelmo {

struct ImageSize {
  int64_t width = 0, height = 0;  // 0 x 0: not a PNG or JPEG, or its header is cut short
};
ImageSize encoded_image_size(const unsigned char* bytes, size_t size);

// Throws InputError "<where>: W x H pixels, more than the run.limits.image_side limit of 16384
// pixels per side" when the header declares more than run.limits.image_side on a side.
void check_image_size(const unsigned char* bytes, size_t size, const std::string& where);

}  // namespace skelmo
