#pragma once
// Small fixtures shared by the tests: a temporary folder and running the `skelmo` binary.
// Tests run with the source tree as working directory (catch_discover_tests WORKING_DIRECTORY).
#include <sys/wait.h>
#include <filesystem>
#include <fstream>

#include <cstdlib>
#include <random>
#include <sstream>
#include <string>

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
#endif

}  // namespace skelmo::test
