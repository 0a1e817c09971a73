#pragma once
// Keys that older configs still carry: a checkpoint's config, a run's config.yaml or an overlay
// written before a switch was renamed or removed. Every config layer passes through
// `upgrade_retired_keys` before it is read (config_io.cpp), so such configs keep loading:
//  - a renamed key, or a renamed enum value, is read under its new name;
//  - a removed switch is accepted only at the value the code now always behaves as, and dropped;
//    any other value cannot be honoured and is refused, naming the last commit that had it.
// Internal to the config reader.
#include <yaml-cpp/yaml.h>

#include <functional>
#include <string>

namespace skelmo {

// The last commit whose code still had every removed switch.
inline constexpr const char* kLastCommitWithRemovedKeys = "ff04a3e";

// Rewrites `root` (a layer's mapping of sections) in place. `where` gives a node's place for
// errors (file:line:col or the --set text). Throws ConfigError.
void upgrade_retired_keys(YAML::Node root,
                          const std::function<std::string(const YAML::Node&)>& where);

}  // namespace skelmo
