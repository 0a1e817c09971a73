#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "helpers.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/progress.h"
#include "skelmo/core/run_dir.h"
#include "skelmo/core/subprocess.h"

using namespace skelmo;
using Catch::Matchers::Contains;
using skelmo::test::read_file;
using skelmo::test::TempDir;

TEST_CASE("durations and progress lines are formatted for people", "[core]") {
  CHECK(format_duration(0) == "0:00");
  CHECK(format_duration(5.4) == "0:05");
  CHECK(format_duration(65) == "1:05");
  CHECK(format_duration(3725) == "1:02:05");
  const std::string line = format_progress("gemm", 12, 30, 4.0);
  CHECK_THAT(line, Contains("[gemm] [########............] 12/30  40% 3/s ETA 0:06"));
  CHECK_THAT(format_progress("gemm", 30, 30, 10.0), Contains("30/30 100% 3/s took 0:10"));
  CHECK_THAT(format_progress("x", 0, 10, 0.0), Contains("ETA ?"));
}

TEST_CASE("atomic writes replace the file whole or leave the old one", "[core]") {
  TempDir dir;
  const auto path = dir.path("out.txt");
  write_file_atomic(path, "first");
  CHECK(read_file(path) == "first");
  write_file_atomic(path, "second");
  CHECK(read_file(path) == "second");
  CHECK_THROWS(write_atomic_with(path, [](const std::string& tmp) {
    std::ofstream(tmp) << "half";
    throw Error("interrupted");
  }));
  CHECK(read_file(path) == "second");
  CHECK(std::distance(std::filesystem::directory_iterator(dir.path()), {}) == 1);  // no temp left
  CHECK_THROWS_AS(write_file_atomic(dir.path("missing/out.txt"), "x"), InputError);
  // A folder where the file should go (`skelmo export --out /tmp`): exit 2, nothing written.
  std::filesystem::create_directories(dir.path("folder"));
  CHECK_THROWS_WITH(write_file_atomic(dir.path("folder"), "x"),
                    Catch::Contains("folder: is a folder; give a file name"));
  CHECK(std::distance(std::filesystem::directory_iterator(dir.path()), {}) == 2);
}

TEST_CASE("creating a folder under a file is a clear input error", "[core]") {
  TempDir dir;
  const auto file = dir.write("file", "x");
  CHECK_THROWS_WITH(create_directories_or_throw(file + "/sub", "run directory"),
                    Contains("run directory '" + file + "/sub': cannot create folder"));
}

TEST_CASE("a run directory records the config, its layers and the build", "[core]") {
  TempDir dir;
  const auto overlay = dir.write("overlay.yaml", "train:\n  lr: 0.5\n");
  ResolvedConfig resolved = load_config({overlay}, {"run.dir=" + dir.path("runs"), "run.name=r1"});
  const RunDir run = RunDir::create(resolved, "test", {"skelmo", "test"});
  CHECK(run.path() == dir.path("runs") + "/r1");

  // config.yaml loads back to the same config; layers.yaml names the layers.
  CHECK(load_config({run.file("config.yaml")}).config == resolved.config);
  const std::string layers = read_file(run.file("layers.yaml"));
  CHECK_THAT(layers, Contains(overlay));
  CHECK_THAT(layers, Contains("run.name=r1"));
  const auto meta = nlohmann::json::parse(read_file(run.file("meta.json")));
  CHECK(meta["command"] == "test");
  CHECK(meta["torch_version"].get<std::string>().size() >= 3);
  CHECK(!meta["git_commit"].get<std::string>().empty());
  CHECK(std::filesystem::exists(run.file("skelmo.log")));

  // A named run is never overwritten; an unnamed one gets a fresh folder.
  CHECK_THROWS_WITH(RunDir::create(resolved, "test", {}), Contains("run.name: run directory"));
  resolved.config.run.name = "";
  const RunDir a = RunDir::create(resolved, "test", {});
  const RunDir b = RunDir::create(resolved, "test", {});
  CHECK(a.path() != b.path());
  CHECK_THAT(a.path(), Contains("/test-"));
}

TEST_CASE("a program runs with its arguments as given, no shell between", "[core]") {
  // A quote, a semicolon and a command substitution reach the program as text.
  const std::string text = "it's; $(touch /tmp/skelmo-injected) `id`";
  std::filesystem::remove("/tmp/skelmo-injected");
  const ProcessResult echoed = run_process({"printf", "%s", text});
  CHECK(echoed.exit_code == 0);
  CHECK(echoed.output == text);
  CHECK_FALSE(std::filesystem::exists("/tmp/skelmo-injected"));
  // stderr is read with stdout, or discarded.
  CHECK(run_process({"sh", "-c", "echo out; echo err >&2"}).output == "out\nerr\n");
  CHECK(run_process({"sh", "-c", "echo out; echo err >&2"}, false).output == "out\n");
  CHECK(run_process({"sh", "-c", "exit 3"}).exit_code == 3);
  CHECK(run_process({"skelmo-no-such-program"}).exit_code == -1);
  CHECK(run_process({}).exit_code == -1);
}
