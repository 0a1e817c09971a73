// skelmo config -c FILE... [--set k=v...] [--keys]: the fully resolved config as YAML.
#include <iostream>
#include <memory>

#include "skelmo/cli/commands.h"

namespace skelmo::cli {

void add_config_command(CLI::App& app) {
  auto* command = app.add_subcommand("config", "print the fully resolved config as YAML");
  auto options = std::make_shared<ConfigOptions>();
  auto keys = std::make_shared<bool>(false);
  options->add_to(command);
  command->add_flag("--keys", *keys, "list every key with its type, default, rule and comment");
  command->callback([options, keys] {
    if (*keys) {
      std::cout << describe_keys();
      return;
    }
    const ResolvedConfig resolved = options->resolve();
    std::vector<std::string> header = {"SkelMo config, resolved from the C++ defaults"};
    for (const auto& f : resolved.files) header.push_back("  < " + f);
    for (const auto& o : resolved.overrides) header.push_back("  < --set " + o);
    std::cout << dump_config(resolved.config, header);
  });
}

}  // namespace skelmo::cli
