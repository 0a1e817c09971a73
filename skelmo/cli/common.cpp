#include "skelmo/cli/commands.h"

#include <cmath>
#include <cstdlib>

#include "skelmo/core/limits.h"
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

CLI::Validator finite_range(double min, double max) {
  const std::string range =
      "[" + CLI::detail::to_string(min) + ", " + CLI::detail::to_string(max) + "]";
  return CLI::Validator(
      [min, max, range](std::string& text) {
        char* end = nullptr;
        const double value = std::strtod(text.c_str(), &end);  // "nan" and "inf" parse
        return end != text.c_str() && *end == '\0' && std::isfinite(value) && value >= min &&
                       value <= max
                   ? std::string()
                   : "'" + text + "' is not a number in " + range;
      },
      "NUMBER in " + range);
}

CLI::Validator angle_degrees() {
  return CLI::Validator(
      [](std::string& text) {
        const double degrees = std::strtod(text.c_str(), nullptr);  // "nan" parses as NaN
        return std::isfinite(degrees) && std::abs(degrees) <= 3600.0
                   ? std::string()
                   : "'" + text + "' is not an angle in [-3600, 3600] degrees";
      },
      "DEG");
}

int start_program(const Config& config) {
  log::set_level(config.run.log_level);
  set_limits(config.run.limits);
  return configure_threads(config.run.threads);
}

const std::vector<std::string>& command_line() {
  return argv_copy;
}

void set_command_line(int argc, char** argv) {
  argv_copy.assign(argv, argv + argc);
}

}  // namespace skelmo::cli
