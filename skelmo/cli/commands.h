#pragma once
// The `skelmo` subcommands. Each file in skelmo/cli/ adds one subcommand; its callback is a thin
// layer over the library and throws skelmo errors, which main() turns into exit codes.
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "skelmo/core/config_io.h"
#include "skelmo/core/error.h"

namespace skelmo::cli {

// -c/--config FILE (repeatable) and --set section.key=value (repeatable), shared by every program.
struct ConfigOptions {
  std::vector<std::string> files, overrides;
  void add_to(CLI::App* command);
  ResolvedConfig resolve() const;
};

// The value of enum E named by an option's text; InputError naming the flag and the allowed values.
template <class E>
E enum_option(const std::string& text, const char* flag) {
  E value{};
  if (!enum_from_string(text, value))
    throw InputError(std::string(flag) + ": '" + text +
                     "' is not allowed (allowed: " + enum_list<E>() + ")");
  return value;
}

// A number option's check: finite and in [min, max]. CLI::Range alone lets "nan" through (every
// comparison with NaN is false) and "inf" where max is not finite.
CLI::Validator finite_range(double min, double max);
// --yaw: degrees about +Y, finite and within ten turns.
CLI::Validator angle_degrees();

// Applies run.* to this process (log level, limits, threads); returns the thread count in use.
int start_program(const Config& config);

// argv as given to main, recorded in run directories.
const std::vector<std::string>& command_line();
void set_command_line(int argc, char** argv);

void add_config_command(CLI::App& app);
void add_dataset_command(CLI::App& app);
void add_version_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_bench_render_command(CLI::App& bench);  // under `bench`
void add_bench_data_command(CLI::App& bench);    // under `bench`
void add_bench_sample_command(CLI::App& bench);  // under `bench`
void add_eval_command(CLI::App& app);
void add_export_command(CLI::App& app);
void add_import_command(CLI::App& app);
void add_info_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_sample_command(CLI::App& app);
void add_train_command(CLI::App& app);
void add_zoo_command(CLI::App& app);

}  // namespace skelmo::cli
