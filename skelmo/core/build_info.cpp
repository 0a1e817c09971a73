#include "skelmo/core/build_info.h"

#include <torch/version.h>

#include <vector>

#include "skelmo/core/subprocess.h"

namespace skelmo {
namespace {

// git's output with trailing white space trimmed, or "" where it failed.
std::string git(const std::vector<std::string>& arguments) {
  std::vector<std::string> argv = {"git", "-C", SKELMO_SOURCE_DIR};
  argv.insert(argv.end(), arguments.begin(), arguments.end());
  ProcessResult r = run_process(argv, /*keep_stderr=*/false);
  if (r.exit_code != 0) return "";
  while (!r.output.empty() && (r.output.back() == '\n' || r.output.back() == ' '))
    r.output.pop_back();
  return r.output;
}

// Asked at run time (not baked in at configure time, where it would go stale between commits).
std::string git_commit() {
  std::string commit = git({"rev-parse", "--verify", "--quiet", "HEAD"});
  if (commit.empty()) return "unknown";
  if (!git({"status", "--porcelain", "--untracked-files=no"}).empty()) commit += "+dirty";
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
