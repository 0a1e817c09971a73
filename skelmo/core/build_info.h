#pragma once
// What built this binary: recorded in every run directory and checkpoint.
#include <string>

namespace skelmo {

struct BuildInfo {
  std::string version;        // project version from CMake
  std::string git_commit;     // of the source tree, "+dirty" when it has uncommitted changes
  std::string torch_version;  // LibTorch the binary was compiled against
  std::string compiler, build_type;
};

const BuildInfo& build_info();

// The source tree this binary was built from (CMake's source directory), where the programs find
// the repository's own files, such as the scripts they run (scripts/*.py).
std::string source_dir();

}  // namespace skelmo
