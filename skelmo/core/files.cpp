#include "skelmo/core/files.h"

#include <signal.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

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
    // A full disk or a file size limit is the output place's fault: exit 2, nothing renamed.
    if (!out) throw InputError(path + ": write failed (" + std::strerror(errno) + ")");
  });
}

void remove_stale_temporaries(const std::string& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const size_t at = name.rfind(".tmp");
    if (at == std::string::npos || !entry.is_regular_file(ec)) continue;
    size_t end = at + 4;
    while (end < name.size() && std::isdigit(static_cast<unsigned char>(name[end]))) ++end;
    if (end == at + 4 || end - at > 14) continue;  // no pid after ".tmp"
    const long pid = std::stol(name.substr(at + 4, end - at - 4));
    if (pid > 0 && ::kill(pid_t(pid), 0) != 0 && errno == ESRCH) fs::remove(entry.path(), ec);
  }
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

ScratchDir::ScratchDir(const std::string& purpose) {
  std::random_device random;
  path_ = std::filesystem::temp_directory_path() /
          ("skelmo-" + purpose + "-" + std::to_string(::getpid()) + "-" + std::to_string(random()));
  create_directories_or_throw(path_.string(), "temporary folder");
}

ScratchDir::~ScratchDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

}  // namespace skelmo
