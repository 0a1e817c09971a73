#pragma once
// Reading and writing configs. Layers are applied one at a time:
//   C++ defaults < files left to right (each after the files it `extends:`) < `--set key=value`.
// Each layer is checked as it is read, so an unknown key, a wrong type, a bad enum name or an
// out-of-range value is reported as `file:line:col: section.key: problem` (for an override, the
// `--set` text instead of the file position). Cross-field rules run once, after the last layer.
#include <string>
#include <vector>

#include "skelmo/core/config.h"

namespace skelmo {

struct ResolvedConfig {
  Config config;
  std::vector<std::string> files;      // in the order applied, extended files before their children
  std::vector<std::string> overrides;  // `section.key=value` texts, in order
};

// Throws ConfigError naming the file, line, key and rule.
ResolvedConfig load_config(const std::vector<std::string>& files,
                           const std::vector<std::string>& overrides = {});

// One YAML text as a layer over the defaults; `source` names it in errors. No `extends:`.
Config parse_config(const std::string& yaml, const std::string& source = "<text>");

// The whole config as commented YAML that `load_config` reads back to an equal Config.
// `header` lines are written first as comments.
std::string dump_config(const Config& config, const std::vector<std::string>& header = {});

// One line per key: name, type, default, rule and comment (for `skelmo config --keys`).
std::string describe_keys();

}  // namespace skelmo
