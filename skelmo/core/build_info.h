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

}  // namespace skelmo
