#include "skelmo/core/files.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "skelmo/core/error.h"

namespace skelmo {
namespace fs = std::filesystem;

void write_atomic_with(const std::string& path,
                       const std::function<void(const std::string&)>& write) {
  std::error_code ec;
  if (fs::is_directory(path, ec))  // checked first: nothing is written for a name that cannot be
    throw InputError(path + ": is a folder; give a file name");
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  try {
    write(tmp);
    fs::rename(tmp, path);
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
}

void write_file_atomic(const std::string& path, const std::string& content) {
  write_atomic_with(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot write (" + std::strerror(errno) + ")");
    out << content;
    out.close();
    if (!out) throw Error(path + ": write failed (" + std::strerror(errno) + ")");
  });
}

void create_directories_or_throw(const std::string& dir, const std::string& what) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError(what + " '" + dir + "': cannot create folder (" +
                     (ec ? ec.message() : std::string("exists and is not a folder")) + ")");
  if (::access(dir.c_str(), W_OK) != 0)
    throw InputError(what + " '" + dir + "': folder is not writable");
}

}  // namespace skelmo
