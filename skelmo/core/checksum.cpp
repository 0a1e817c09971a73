#include "skelmo/core/checksum.h"

#include <zip.h>
#include <zlib.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "skelmo/core/error.h"

namespace skelmo {

uint32_t crc32_of(const uint8_t* data, size_t size) {
  uLong crc = crc32(0L, Z_NULL, 0);
  while (size > 0) {  // zlib takes at most uInt bytes per call
    const uInt n = uInt(std::min<size_t>(size, 1u << 30));
    crc = crc32(crc, data, n);
    data += n;
    size -= n;
  }
  return uint32_t(crc);
}

std::string zip_error_text(int code) {
  zip_error_t error;
  zip_error_init_with_code(&error, code);
  const std::string message = zip_error_strerror(&error);
  zip_error_fini(&error);
  return message;
}

void verify_zip_checksums(const std::string& path, const std::string& what) {
  const std::string where = what + " '" + path + "'";
  int code = 0;
  std::unique_ptr<zip_t, decltype(&zip_discard)> zip(
      zip_open(path.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &code), zip_discard);
  if (!zip)
    throw InputError(where + ": cannot be read: damaged or not a zip archive (" +
                     zip_error_text(code) + ")");
  std::vector<char> buffer(1 << 16);
  const zip_int64_t count = zip_get_num_entries(zip.get(), 0);
  for (zip_int64_t i = 0; i < count; ++i) {
    const char* name = zip_get_name(zip.get(), zip_uint64_t(i), 0);
    const std::string entry = name ? name : "#" + std::to_string(i);
    zip_file_t* file = zip_fopen_index(zip.get(), zip_uint64_t(i), 0);
    if (!file)
      throw InputError(where + ": entry '" + entry + "' cannot be read (" +
                       zip_strerror(zip.get()) + ")");
    zip_int64_t n = 0;
    while ((n = zip_fread(file, buffer.data(), buffer.size())) > 0) {
    }
    const std::string message = n < 0 ? zip_file_strerror(file) : "";
    zip_fclose(file);
    if (n < 0) throw InputError(where + ": entry '" + entry + "' is damaged (" + message + ")");
  }
}

}  // namespace skelmo
