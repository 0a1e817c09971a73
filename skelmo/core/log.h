#pragma once
// Logging: one console sink (stderr) set up once, a run-directory log file added when a program
// opens its run dir, and one named logger per area (`log::get("train")` prints `[train]`).
// Numbers meant for plots go to metrics.jsonl, not into log text.
#include <spdlog/spdlog.h>

#include <memory>
#include <string>

#include "skelmo/core/config.h"

namespace skelmo::log {

void set_level(LogLevel level);
// Every logger, existing and future, also writes to this file.
void add_file(const std::string& path);
std::shared_ptr<spdlog::logger> get(const std::string& area);

}  // namespace skelmo::log
