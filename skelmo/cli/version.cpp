// skelmo version: what built this binary and what it runs on.
#include <iostream>

#include "skelmo/cli/commands.h"
#include "skelmo/core/build_info.h"
#include "skelmo/core/machine.h"

namespace skelmo::cli {

void add_version_command(CLI::App& app) {
  auto* command = app.add_subcommand("version", "print versions, build and machine facts");
  command->callback([] {
    const auto& b = build_info();
    std::cout << "skelmo " << b.version << " (" << b.build_type << ", " << b.compiler << ")\n"
              << "git commit  " << b.git_commit << "\n"
              << "libtorch    " << b.torch_version << "\n"
              << "threads     " << configure_threads(0) << " (all cores)\n"
              << "device      " << resolve_device(Device::auto_).str() << " (run.device: auto)\n"
              << "blas        " << blas_library() << "\n";
  });
}

}  // namespace skelmo::cli
