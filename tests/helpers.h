#pragma once
// Small fixtures shared by the tests: a temporary folder and running the `skelmo` binary.
// Tests run with the source tree as working directory (catch_discover_tests WORKING_DIRECTORY).
#include <sys/wait.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace skelmo::test {

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / ("skelmo-test-" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string path(const std::string& name = "") const { return (path_ / name).string(); }
  // Writes `text` to `name` inside the folder and returns its path.
  std::string write(const std::string& name, const std::string& text) const {
    const auto file = path_ / name;
    std::filesystem::create_directories(file.parent_path());
    std::ofstream(file) << text;
    return file.string();
  }

 private:
  std::filesystem::path path_;
};

inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

#ifdef SKELMO_BINARY  // defined for the test files that run the binary (CMakeLists.txt)
struct Run {
  int code;
  std::string out, err;
};

// Runs a shell command line and returns its exit code, stdout and stderr.
inline Run run_command(const std::string& command) {
  TempDir dir;
  const std::string line = command + " >" + dir.path("out") + " 2>" + dir.path("err");
  const int status = std::system(line.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file(dir.path("out")),
          read_file(dir.path("err"))};
}

// Runs `skelmo ARGS`.
inline Run run_skelmo(const std::string& args) {
  return run_command(std::string(SKELMO_BINARY) + " " + args);
}

// Runs `skelmo ARGS` with files limited to `kib` KiB (ulimit -f, SIGXFSZ ignored so that a write
// past it fails with EFBIG, as on a full disk).
inline Run run_skelmo_file_limit(const std::string& args, int kib) {
  return run_command("ulimit -f " + std::to_string(kib) + "; trap '' XFSZ; " +
                     std::string(SKELMO_BINARY) + " " + args);
}

// Starts `skelmo ARGS` (output discarded), sends it SIGKILL after `seconds` and waits for it.
// True when it was killed, false when it had ended before.
inline bool run_skelmo_killed_after(const std::string& args, double seconds) {
  const std::string line = "bash -c '" + std::string(SKELMO_BINARY) + " " + args +
                           " >/dev/null 2>&1 & p=$!; sleep " + std::to_string(seconds) +
                           "; kill -9 $p 2>/dev/null; wait $p' 2>/dev/null";
  const int status = std::system(line.c_str());
  return WIFEXITED(status) && WEXITSTATUS(status) == 128 + SIGKILL;
}

// `count` moments drawn uniformly in [low, high] seconds (a fresh seed each run: the moments
// are printed by the tests that use them).
inline std::vector<double> random_moments(int count, double low, double high) {
  std::mt19937 rng{std::random_device{}()};
  std::uniform_real_distribution<double> moment(low, high);
  std::vector<double> out;
  for (int i = 0; i < count; ++i) out.push_back(moment(rng));
  return out;
}
#endif

}  // namespace skelmo::test
