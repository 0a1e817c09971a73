#include "skelmo/core/build_info.h"

#include <torch/version.h>

#include <array>
#include <cstdio>
#include <memory>

namespace skelmo {
namespace {

std::string run_command(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(command.c_str(), "r"), ::pclose);
  if (!pipe) return "";
  std::string out;
  std::array<char, 256> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe.get())) out += buf.data();
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

// Asked at run time (not baked in at configure time, where it would go stale between commits).
std::string git_commit() {
  const std::string git = "git -C '" SKELMO_SOURCE_DIR "' ";
  std::string commit = run_command(git + "rev-parse --verify --quiet HEAD 2>/dev/null");
  if (commit.empty()) return "unknown";
  if (!run_command(git + "status --porcelain --untracked-files=no 2>/dev/null").empty())
    commit += "+dirty";
  return commit;
}

}  // namespace

const BuildInfo& build_info() {
  static const BuildInfo info{SKELMO_VERSION, git_commit(), TORCH_VERSION, __VERSION__,
                              SKELMO_BUILD_TYPE};
  return info;
}

std::string source_dir() {
  return SKELMO_SOURCE_DIR;
}

}  // namespace skelmo
