#pragma once
// What every fuzz target shares: the bytes as a string or a file, and the rule that the
// project's own errors are a clean refusal. Any other exception escapes to libFuzzer (a finding:
// std::terminate aborts), as do crashes, sanitizer reports, hangs and leaks.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "skelmo/core/error.h"
#include "skelmo/core/log.h"

namespace skelmo::fuzz {

inline std::string text(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// A folder of this process's own, made once and reused (the readers that take a path get their
// input there); a process's inputs never meet another fuzzer's.
// Removed at exit; a crash leaves it (the input is in libFuzzer's artifact anyway).
struct ScratchDir {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("skelmo-fuzz-" + std::to_string(getpid()));
  ScratchDir() { std::filesystem::create_directories(path); }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
};
inline const std::filesystem::path& scratch_dir() {
  static const ScratchDir dir;
  return dir.path;
}

// Writes `bytes` to `name` in the scratch folder, replacing what was there; returns its path.
inline std::string write_input(const std::string& name, const std::string& bytes) {
  const std::string path = (scratch_dir() / name).string();
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), bytes.size());
  return path;
}

// Runs the reader; skelmo::Error (InputError, ConfigError) is how it refuses bad bytes.
template <class F>
int refuse_or_read(F&& read) {
  static const bool quiet = [] {  // the readers' warnings would flood the fuzzer's output
    log::set_level(LogLevel::error);
    return true;
  }();
  (void)quiet;
  try {
    read();
  } catch (const Error&) {
  }
  return 0;
}

}  // namespace skelmo::fuzz
