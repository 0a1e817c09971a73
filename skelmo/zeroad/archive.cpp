#include "skelmo/zeroad/archive.h"

#include <zip.h>

#include <algorithm>

#include "skelmo/core/checksum.h"
#include "skelmo/core/error.h"

namespace skelmo::zeroad {

Archive::Archive(const std::string& path) : path_(path) {
  int code = 0;
  zip_ = zip_open(path.c_str(), ZIP_RDONLY, &code);
  if (!zip_)
    throw InputError(path + ": cannot open as a zip archive (" + zip_error_text(code) + ")");
  const zip_int64_t count = zip_get_num_entries(zip_, 0);
  for (zip_int64_t i = 0; i < count; ++i)
    if (const char* name = zip_get_name(zip_, zip_uint64_t(i), 0)) names_.emplace_back(name);
  std::sort(names_.begin(), names_.end());
}

Archive::~Archive() {
  if (zip_) zip_discard(zip_);
}

bool Archive::contains(const std::string& entry) const {
  return std::binary_search(names_.begin(), names_.end(), entry);
}

std::vector<std::string> Archive::list(const std::string& prefix, const std::string& suffix) const {
  std::vector<std::string> out;
  for (auto it = std::lower_bound(names_.begin(), names_.end(), prefix);
       it != names_.end() && it->compare(0, prefix.size(), prefix) == 0; ++it)
    if (it->size() >= suffix.size() &&
        it->compare(it->size() - suffix.size(), suffix.size(), suffix) == 0)
      out.push_back(*it);
  return out;
}

std::string Archive::read(const std::string& entry, uint64_t max_bytes) const {
  const std::string where = path_ + ": " + entry;
  zip_stat_t stat;
  zip_stat_init(&stat);
  if (zip_stat(zip_, entry.c_str(), 0, &stat) != 0 || !(stat.valid & ZIP_STAT_SIZE))
    throw InputError(where + ": no such entry");
  if (stat.size > max_bytes)
    throw InputError(where + ": " + std::to_string(stat.size) + " bytes (limit " +
                     std::to_string(max_bytes) + ")");
  zip_file_t* file = zip_fopen(zip_, entry.c_str(), 0);
  if (!file) throw InputError(where + ": cannot open (" + zip_strerror(zip_) + ")");
  std::string bytes(stat.size, '\0');
  zip_uint64_t done = 0;
  while (done < stat.size) {
    const zip_int64_t n = zip_fread(file, bytes.data() + done, stat.size - done);
    if (n <= 0) {
      const std::string message = n < 0 ? zip_file_strerror(file) : "entry ends early";
      zip_fclose(file);
      throw InputError(where + ": damaged entry (" + message + ")");
    }
    done += zip_uint64_t(n);
  }
  // libzip verifies the CRC when the last byte has been read; a mismatch shows up here.
  char extra;
  const zip_int64_t tail = zip_fread(file, &extra, 1);
  const std::string tail_error = tail < 0 ? zip_file_strerror(file) : "";
  zip_fclose(file);
  if (tail != 0)
    throw InputError(where + ": damaged entry (" +
                     (tail < 0 ? tail_error : "longer than its size") + ")");
  return bytes;
}

}  // namespace skelmo::zeroad
