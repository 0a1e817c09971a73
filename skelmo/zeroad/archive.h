#pragma once
// The game's art archive (mods/public/public.zip, 36,000 entries, 3.2 GB), read in place through
// libzip: entries are listed once and read one at a time, each checked against a size limit.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

struct zip;

namespace skelmo::zeroad {

class Archive {
 public:
  // Throws InputError naming the path when it is not a readable zip.
  explicit Archive(const std::string& path);
  ~Archive();
  Archive(const Archive&) = delete;
  Archive& operator=(const Archive&) = delete;

  const std::string& path() const { return path_; }
  bool contains(const std::string& entry) const;
  // Entry names that start with `prefix` and end with `suffix`, sorted.
  std::vector<std::string> list(const std::string& prefix, const std::string& suffix) const;
  // The entry's bytes; InputError "<zip>: <entry>: ..." when it is missing, larger than
  // `max_bytes` or damaged (libzip checks each entry's CRC as it is read).
  std::string read(const std::string& entry, uint64_t max_bytes = uint64_t(256) << 20) const;

 private:
  std::string path_;
  zip* zip_ = nullptr;
  std::vector<std::string> names_;  // sorted
};

}  // namespace skelmo::zeroad
