#include "skelmo/core/run_dir.h"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <ctime>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "skelmo/core/build_info.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/log.h"

namespace skelmo {
namespace {

namespace fs = std::filesystem;

std::string timestamp(const char* format) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  ::localtime_r(&now, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, format, &tm);
  return buf;
}

std::string choose_path(const RunConfig& run, const std::string& command) {
  if (!run.name.empty()) {
    const fs::path path = fs::path(run.dir) / run.name;
    if (fs::exists(path / "config.yaml"))
      throw InputError("run.name: run directory '" + path.string() +
                       "' already exists; choose another run.name");
    return path.string();
  }
  const std::string base =
      (fs::path(run.dir) / (command + "-" + timestamp("%Y%m%d-%H%M%S"))).string();
  std::string path = base;
  for (int i = 2; fs::exists(path); ++i) path = base + "-" + std::to_string(i);
  return path;
}

std::string layers_yaml(const ResolvedConfig& resolved) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "files" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : resolved.files) out << f;
  out << YAML::EndSeq;
  out << YAML::Key << "overrides" << YAML::Value << YAML::BeginSeq;
  for (const auto& o : resolved.overrides) out << o;
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace

RunDir RunDir::create(const ResolvedConfig& resolved, const std::string& command,
                      const std::vector<std::string>& argv) {
  const std::string path = choose_path(resolved.config.run, command);
  create_directories_or_throw(path, "run directory");
  RunDir dir(path);

  const auto& build = build_info();
  write_file_atomic(dir.file("config.yaml"),
                    dump_config(resolved.config, {"SkelMo " + command + " run, resolved config",
                                                  "git " + build.git_commit}));
  write_file_atomic(dir.file("layers.yaml"), layers_yaml(resolved));

  char host[256] = "unknown";
  ::gethostname(host, sizeof host - 1);
  const nlohmann::json meta = {{"command", command},
                               {"argv", argv},
                               {"started", timestamp("%Y-%m-%dT%H:%M:%S%z")},
                               {"host", host},
                               {"skelmo_version", build.version},
                               {"git_commit", build.git_commit},
                               {"torch_version", build.torch_version},
                               {"compiler", build.compiler},
                               {"build_type", build.build_type}};
  write_file_atomic(dir.file("meta.json"), meta.dump(2) + "\n");

  log::add_file(dir.file("skelmo.log"));
  log::get("run")->info("run directory {}", path);
  return dir;
}

}  // namespace skelmo
