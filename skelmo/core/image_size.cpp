#include "skelmo/core/image_size.h"

#include <cstring>

#include "skelmo/core/error.h"
#include "skelmo/core/limits.h"

namespace skelmo {
namespace {

int64_t big_endian(const unsigned char* p, int bytes) {
  int64_t v = 0;
  for (int k = 0; k < bytes; ++k) v = v << 8 | p[k];
  return v;
}

// A JPEG's size is in its start-of-frame segment (markers C0-CF but C4, C8 and CC), after any
// number of other segments (EXIF, ICC, thumbnails).
ImageSize jpeg_size(const unsigned char* b, size_t size) {
  size_t i = 2;
  while (i + 9 < size) {
    if (b[i] != 0xFF) return {};
    const unsigned char marker = b[i + 1];
    if (marker == 0xFF) {  // fill byte
      ++i;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) {  // no length
      i += 2;
      continue;
    }
    if (marker == 0xD9 || marker == 0xDA) return {};  // end or scan data before a frame
    if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC)
      return {big_endian(b + i + 7, 2), big_endian(b + i + 5, 2)};
    i += 2 + size_t(big_endian(b + i + 2, 2));
  }
  return {};
}

}  // namespace

ImageSize encoded_image_size(const unsigned char* b, size_t size) {
  if (size >= 24 && std::memcmp(b, "\x89PNG\r\n\x1a\n", 8) == 0 &&
      std::memcmp(b + 12, "IHDR", 4) == 0)
    return {big_endian(b + 16, 4), big_endian(b + 20, 4)};
  if (size >= 4 && b[0] == 0xFF && b[1] == 0xD8) return jpeg_size(b, size);
  return {};
}

void check_image_size(const unsigned char* bytes, size_t size, const std::string& where) {
  const ImageSize s = encoded_image_size(bytes, size);
  const int64_t side = limits().image_side;
  if (s.width > side || s.height > side)
    throw InputError(where + ": " + std::to_string(s.width) + " x " + std::to_string(s.height) +
                     " pixels, more than the run.limits.image_side limit of " +
                     std::to_string(side) + " pixels per side");
}

}  // namespace skelmo
