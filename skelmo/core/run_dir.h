#pragma once
// A run directory: where a program that writes results puts them, with what is needed to
// reproduce them.
//   <run.dir>/<run.name>/config.yaml   resolved config (loadable with -c)
//                        layers.yaml   the files and --set overrides it was resolved from
//                        meta.json     command line, start time, host, git commit, LibTorch version
//                        skelmo.log    this run's log (every area logger writes to it)
#include <string>
#include <vector>

#include "skelmo/core/config_io.h"

namespace skelmo {

class RunDir {
 public:
  // Creates the folder (run.name, or "<command>-<YYYYmmdd-HHMMSS>" when empty) and its records.
  // A named run whose folder already holds a config.yaml is refused rather than overwritten.
  static RunDir create(const ResolvedConfig& resolved, const std::string& command,
                       const std::vector<std::string>& argv);

  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  explicit RunDir(std::string path) : path_(std::move(path)) {}
  std::string path_;
};

}  // namespace skelmo
