#pragma once
// Runs another program with its arguments as given: no shell, so nothing in an argument (a path
// with a quote, a semicolon or `$(...)`) is parsed or run.
#include <string>
#include <vector>

namespace skelmo {

struct ProcessResult {
  int exit_code = -1;  // -1: it could not start, or a signal ended it
  std::string output;  // its stdout (and stderr, interleaved as written, unless discarded)
};

// Runs argv[0] (searched on the PATH) and waits for it.
ProcessResult run_process(const std::vector<std::string>& argv, bool keep_stderr = true);

}  // namespace skelmo
