#pragma once
// Files that matter are written to a temporary name in the same folder and renamed into place,
// so an interrupted program never leaves a truncated file where a good one was.
#include <filesystem>
#include <functional>
#include <string>

namespace skelmo {

void write_file_atomic(const std::string& path, const std::string& content);

// `write` fills the temporary path; on success it is renamed to `path`, on failure removed.
void write_atomic_with(const std::string& path,
                       const std::function<void(const std::string&)>& write);

// Removes the temporaries ("NAME.tmp<pid>...") that processes no longer running left in `dir`
// (a killed run); those of a live process stay. Nothing happens for a missing folder.
void remove_stale_temporaries(const std::string& dir);

// Creates the folder (and parents) or throws InputError naming it.
void create_directories_or_throw(const std::string& dir, const std::string& what);

// A private folder under the system's temporary folder ("skelmo-<purpose>-<pid>-<random>") for
// a program's work files, removed with everything in it when it goes out of scope.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& purpose);
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  std::string path() const { return path_.string(); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace skelmo
