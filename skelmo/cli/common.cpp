#include "skelmo/cli/commands.h"
#include "skelmo/core/log.h"
#include "skelmo/core/machine.h"

namespace skelmo::cli {
namespace {
std::vector<std::string> argv_copy;
}

void ConfigOptions::add_to(CLI::App* command) {
  command->add_option("-c,--config", files, "config file; repeat to layer overlays left to right")
      ->type_name("FILE");
  command->add_option("--set", overrides, "override one key, e.g. --set train.lr=3e-4 (repeatable)")
      ->type_name("KEY=VALUE");
}

ResolvedConfig ConfigOptions::resolve() const {
  return load_config(files, overrides);
}

int start_program(const Config& config) {
  log::set_level(config.run.log_level);
  return configure_threads(config.run.threads);
}

const std::vector<std::string>& command_line() {
  return argv_copy;
}

void set_command_line(int argc, char** argv) {
  argv_copy.assign(argv, argv + argc);
}

}  // namespace skelmo::cli
