// skelmo: one binary, one subcommand per program. Exit codes: 0 ok, 2 bad input or config
// (including bad arguments), 130 interrupted by Ctrl-C (state saved), 1 anything else; errors
// are one line on stderr.
#include <iostream>

#include "skelmo/cli/commands.h"
#include "skelmo/core/error.h"
#include "skelmo/core/machine.h"

namespace {

std::string first_line(const std::string& text) {
  return text.substr(0, text.find('\n'));
}

// The command argv[1] names, when it is not a flag and not one of the app's commands: CLI11 would
// answer "A subcommand is required" without naming it. Empty when the name is known.
std::string unknown_command(CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return "";
  std::string known;
  for (const CLI::App* command : app.get_subcommands([](CLI::App*) { return true; })) {
    if (command->get_name() == argv[1]) return "";
    known += (known.empty() ? "" : ", ") + command->get_name();
  }
  return std::string("unknown command '") + argv[1] + "' (commands: " + known + ")";
}

}  // namespace

int main(int argc, char** argv) {
  skelmo::keep_freed_memory();
  CLI::App app{"SkelMo: skeletal animation for any rigged 3D shape from a monocular driving video.",
               "skelmo"};
  app.require_subcommand(1);
  skelmo::cli::set_command_line(argc, argv);
  skelmo::cli::add_config_command(app);
  skelmo::cli::add_version_command(app);
  skelmo::cli::add_bench_command(app);
  skelmo::cli::add_bench_sample_command(*app.get_subcommand("bench"));
  skelmo::cli::add_eval_command(app);
  skelmo::cli::add_export_command(app);
  skelmo::cli::add_import_command(app);
  skelmo::cli::add_info_command(app);
  skelmo::cli::add_render_command(app);
  skelmo::cli::add_sample_command(app);
  skelmo::cli::add_train_command(app);
  skelmo::cli::add_zoo_command(app);
  skelmo::cli::add_dataset_command(app);
  if (const std::string unknown = unknown_command(app, argc, argv); !unknown.empty()) {
    std::cerr << "skelmo: error: " << unknown << " (see skelmo --help)\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
    return 0;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::cerr << "skelmo: error: " << e.what() << " (see skelmo --help)\n";
    return 2;
  } catch (const skelmo::InputError& e) {
    std::cerr << "skelmo: error: " << first_line(e.what()) << "\n";
    return 2;
  } catch (const skelmo::Interrupted& e) {
    std::cerr << "skelmo: " << first_line(e.what()) << "\n";
    return 130;
  } catch (const std::exception& e) {
    std::cerr << "skelmo: failed: " << first_line(e.what()) << "\n";
    return 1;
  }
}
