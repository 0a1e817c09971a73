// The command line: the `skelmo` binary's exit codes (0 ok, 2 bad input or config) and one-line
// errors, and the table script of scripts/sweep.sh.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "helpers.h"
#include "skelmo/core/build_info.h"
#include "skelmo/core/config_io.h"
#include "skelmo/core/tensor_file.h"
#include "skelmo/data/dataset.h"

using Catch::Matchers::Contains;
using skelmo::test::read_file;
using skelmo::test::TempDir;

using skelmo::test::Run;
using skelmo::test::run_command;
using skelmo::test::run_skelmo;

TEST_CASE("skelmo config: a --set typo exits 2 and names the key", "[cli]") {
  const Run r = run_skelmo("config -c configs/base.yaml --set train.lrr=1");
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Contains("train.lrr"));
  CHECK_THAT(r.err, Contains("unknown key"));
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);  // one line
  CHECK(r.out.empty());
}

TEST_CASE("skelmo config: a value out of range exits 2 and names the rule", "[cli]") {
  const Run r = run_skelmo("config -c configs/base.yaml --set train.lr=-1");
  CHECK(r.code == 2);
  CHECK_THAT(r.err,
             Contains("--set train.lr=-1: train.lr: -1 is out of range (must be in (0, 1])"));
}

TEST_CASE("skelmo config prints YAML that loads back to the same config", "[cli]") {
  const Run r = run_skelmo("config -c configs/small.yaml --set train.lr=0.002");
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Contains("# SkelMo config, resolved"));
  TempDir dir;
  const auto dumped = dir.write("resolved.yaml", r.out);
  CHECK(skelmo::load_config({dumped}).config ==
        skelmo::load_config({"configs/small.yaml"}, {"train.lr=0.002"}).config);
  CHECK_THAT(run_skelmo("config --keys").out, Contains("model.injection.enabled = true"));
}

TEST_CASE("bad arguments and bad files exit 2, --help exits 0", "[cli]") {
  CHECK(run_skelmo("").code == 2);
  CHECK(run_skelmo("frobnicate").code == 2);
  CHECK(run_skelmo("config --no-such-flag").code == 2);
  const Run missing = run_skelmo("config -c /nonexistent.yaml");
  CHECK(missing.code == 2);
  CHECK_THAT(missing.err, Contains("/nonexistent.yaml"));
  CHECK(run_skelmo("--help").code == 0);
  CHECK(run_skelmo("config --help").code == 0);
  const Run no_game = run_skelmo("import 0ad --root /nonexistent --out /tmp/skelmo-unused");
  CHECK(no_game.code == 2);
  CHECK_THAT(no_game.err, Contains("/nonexistent/mods/public/public.zip: no such file"));
}

TEST_CASE("skelmo version names the build and LibTorch", "[cli]") {
  const Run r = run_skelmo("version");
  CHECK(r.code == 0);
  CHECK_THAT(r.out, Contains("libtorch    1."));
  CHECK_THAT(r.out, Contains("git commit"));
}

TEST_CASE("skelmo bench matmul writes its figures into a run directory", "[cli]") {
  TempDir dir;
  const Run r =
      run_skelmo("bench matmul -c configs/ci.yaml --sizes 32,64 --seconds 0.01 --set run.dir=" +
                 dir.path("runs") + " --set run.name=b");
  REQUIRE(r.code == 0);
  const auto results = nlohmann::json::parse(read_file(dir.path("runs/b/results.json")));
  CHECK(results["rows"].size() == 4);  // 2 sizes x (1 thread, 2 threads)
  CHECK(results["peak_gflops"].get<double>() > 0.0);
  CHECK(std::filesystem::exists(dir.path("runs/b/config.yaml")));
  const Run again =
      run_skelmo("bench matmul --sizes 32 --seconds 0.01 --set run.dir=" + dir.path("runs") +
                 " --set run.name=b");
  CHECK(again.code == 2);  // a named run is not overwritten
  CHECK(run_skelmo("bench matmul --sizes 0 --set run.dir=" + dir.path("runs")).code == 2);
}

TEST_CASE("skelmo bench render writes its figures into a run directory", "[cli]") {
  TempDir dir;
  const Run r = run_skelmo(
      "bench render -c configs/ci.yaml --sizes 16 --frames 2 --triangles 200 --seconds 0 "
      "--set run.dir=" +
      dir.path("runs") + " --set run.name=r");
  REQUIRE(r.code == 0);
  const auto results = nlohmann::json::parse(read_file(dir.path("runs/r/results.json")));
  CHECK(results["frames"] == 2);
  CHECK(results["views"] == 2);  // data.views of ci.yaml
  REQUIRE(results["rows"].size() == 1);
  const auto& row = results["rows"][0];
  CHECK(row["size"] == 16);
  CHECK(row["frames_timed"].get<int>() >= 2);  // every frame at least once
  CHECK((row.contains("blender_ms_per_frame") || row.contains("blender_note")));
  CHECK_THAT(r.out, Contains("| size | skin ms/frame |"));
  CHECK_THAT(r.out, Contains("multi-view + visibility: 2 views at 32x32"));
  // The Blender script it runs is the repository's own.
  CHECK(std::filesystem::is_regular_file(skelmo::source_dir() + "/scripts/blender_render.py"));
  const Run bad = run_skelmo("bench render --sizes 16,0 --set run.dir=" + dir.path("runs") +
                             " --set run.name=bad");
  CHECK(bad.code == 2);
  CHECK_THAT(bad.err, Contains("--sizes: 0 must be in [1, data.max_render_size]"));
  CHECK_FALSE(std::filesystem::exists(dir.path("runs/bad")));  // refused before any timing
}

TEST_CASE("skelmo zoo sample and skelmo render write a character and its videos", "[cli]") {
  TempDir dir;
  const Run made =
      run_skelmo("zoo sample --family spider --motion walk --seed 2 --frames 6 --size 48 --out " +
                 dir.path("spider"));
  REQUIRE(made.code == 0);
  for (const char* file : {"spider/character.glb", "spider/video.mp4", "spider/joints.json",
                           "spider/camera.json", "spider/preview.mp4", "spider/frames/0005.png"})
    CHECK(std::filesystem::exists(dir.path(file)));
  const Run rendered = run_skelmo("render " + dir.path("spider/character.glb") +
                                  " --view orbit --size 32 --no-png --out " + dir.path("orbit"));
  REQUIRE(rendered.code == 0);
  CHECK(std::filesystem::exists(dir.path("orbit/video.mp4")));
  CHECK_FALSE(std::filesystem::exists(dir.path("orbit/frames")));
  const auto camera = nlohmann::json::parse(read_file(dir.path("orbit/camera.json")));
  CHECK(camera["per_frame"].size() == 6);  // the orbit moves the camera every frame
}

TEST_CASE("skelmo zoo and render refuse bad input with exit 2 and one line", "[cli]") {
  TempDir dir;
  const Run motion = run_skelmo("zoo sample --family fish --motion walk --out " + dir.path("f"));
  CHECK(motion.code == 2);
  CHECK_THAT(motion.err, Contains("walk"));
  const Run kind = run_skelmo("zoo sample --family fish --motion fly --out " + dir.path("f"));
  CHECK(kind.code == 2);
  CHECK_THAT(kind.err, Contains("--motion: 'fly' is not allowed (allowed: walk, trot"));
  CHECK(run_skelmo("zoo sample --family dragon --out " + dir.path("f")).code == 2);
  const Run missing = run_skelmo("render /nonexistent.glb --out " + dir.path("r"));
  CHECK(missing.code == 2);
  CHECK_THAT(missing.err, Contains("/nonexistent.glb: cannot open file"));
  const Run size = run_skelmo("render /nonexistent.glb --size 0 --out " + dir.path("r"));
  CHECK(size.code == 2);
  CHECK_THAT(size.err, Contains("--size: 0 must be in [1, 2048] (data.max_render_size)"));
  const auto file = dir.write("file", "x");
  const Run unwritable = run_skelmo("zoo sample --family fish --frames 2 --out " + file + "/sub");
  CHECK(unwritable.code == 2);
  CHECK_THAT(unwritable.err, Contains("cannot create folder"));
  // Inside the flags' ranges, but 10,000 frames of 2048 px would hold 117 GiB: refused at once.
  const Run huge =
      run_skelmo("zoo sample --family fish --frames 10000 --size 2048 --out " + dir.path("h"));
  CHECK(huge.code == 2);
  CHECK_THAT(huge.err, Contains("10000 frames of 2048 x 2048 pixels") &&
                           Contains("run.limits.video_gib limit of 4"));
  CHECK_FALSE(std::filesystem::exists(dir.path("h")));
  for (const Run* r : {&motion, &kind, &missing, &size, &unwritable, &huge})
    CHECK(std::count(r->err.begin(), r->err.end(), '\n') == 1);
}

TEST_CASE("skelmo dataset build and stats, and their bad-input exits", "[cli]") {
  TempDir dir;
  const std::string ds = dir.path("ds"), report = dir.path("report");
  const Run built = run_skelmo("dataset build -c configs/ci.yaml --count 10 --out " + ds);
  REQUIRE(built.code == 0);
  CHECK(std::filesystem::exists(ds + "/manifest.json"));
  const Run stats = run_skelmo("dataset stats " + ds + " --out " + report);
  REQUIRE(stats.code == 0);
  for (const char* file : {"stats.md", "joints.png", "frames.png", "characters.png", "videos.png"})
    CHECK(std::filesystem::exists(report + "/" + file));
  CHECK_THAT(read_file(report + "/stats.md"), Contains("| spider |"));

  const Run missing = run_skelmo("dataset stats " + dir.path("none") + " --out " + report);
  const Run shard = run_skelmo("dataset build -c configs/ci.yaml --shard 3/2 --out " + ds);
  const Run family =
      run_skelmo("dataset build -c configs/ci.yaml --set data.test_families=[spidr] --out " + ds);
  const Run changed =
      run_skelmo("dataset build -c configs/ci.yaml --count 10 --set data.fps=30 --out " + ds);
  const Run none = run_skelmo("dataset build -c configs/ci.yaml --count 0 --out " + dir.path("n"));
  CHECK_THAT(missing.err, Contains("not a dataset"));
  CHECK_THAT(none.err, Contains("--count"));
  CHECK_FALSE(std::filesystem::exists(dir.path("n")));
  CHECK_THAT(shard.err, Contains("--shard 3/2"));
  CHECK_THAT(family.err, Contains("data.test_families: 'spidr' is not a zoo family"));
  CHECK_THAT(changed.err, Contains("dataset.json: fps: the dataset was built with 24"));
  for (const Run* r : {&missing, &shard, &family, &changed, &none}) {
    CHECK(r->code == 2);
    CHECK(std::count(r->err.begin(), r->err.end(), '\n') == 1);
  }
}

namespace {

std::string dataset_args(const std::string& out) {
  return "dataset build -c configs/ci.yaml --count 24 --set data.shard_size=4 --out " + out;
}

// Every shard in the folder reads whole: its header, and every sample (each tensor's CRC-32).
void check_shards_whole(const std::string& dir) {
  for (const auto& entry : std::filesystem::directory_iterator(dir + "/shards")) {
    const std::string name = entry.path().filename().string();
    if (name.find(".tmp") != std::string::npos) continue;
    INFO(name);
    const skelmo::TensorFileHeader header = skelmo::read_tensor_header(entry.path().string());
    for (int slot = 0; slot < 4; ++slot) CHECK_NOTHROW(skelmo::data::read_sample(header, slot));
  }
}

}  // namespace

TEST_CASE("skelmo dataset build killed (SIGKILL) at random moments resumes to the same bytes",
          "[cli][faults]") {
  TempDir dir;
  const std::string whole = dir.path("whole"), parts = dir.path("parts");
  REQUIRE(run_skelmo(dataset_args(whole)).code == 0);
  int killed = 0;
  for (const double moment : skelmo::test::random_moments(3, 0.1, 1.0)) {
    INFO("killed after " << moment << " s");
    killed += skelmo::test::run_skelmo_killed_after(dataset_args(parts), moment);
    if (std::filesystem::exists(parts + "/shards")) check_shards_whole(parts);
  }
  INFO(killed << " of 3 builds killed");
  REQUIRE(run_skelmo(dataset_args(parts)).code == 0);
  CHECK(read_file(parts + "/manifest.json") == read_file(whole + "/manifest.json"));
  for (const auto& entry : std::filesystem::directory_iterator(whole + "/shards")) {
    const std::string name = entry.path().filename().string();
    INFO(name);
    CHECK(read_file(parts + "/shards/" + name) == read_file(entry.path().string()));
  }
  size_t files = 0;  // no temporary of a killed build is left once a build has run again
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(parts + "/shards"))
    ++files;
  CHECK(files == 6);
}

TEST_CASE("dataset build and stats on a full disk or a damaged shard: exit 2, no false report",
          "[cli][faults]") {
  TempDir dir;
  const std::string ds = dir.path("ds");
  const Run full = skelmo::test::run_skelmo_file_limit(dataset_args(ds), 100);  // < one shard
  CHECK(full.code == 2);
  CHECK_THAT(full.err, Contains(".safetensors") && Contains("write failed"));
  CHECK_FALSE(std::filesystem::exists(ds + "/manifest.json"));
  check_shards_whole(ds);

  REQUIRE(run_skelmo(dataset_args(ds)).code == 0);
  const std::string shard = ds + "/shards/shard-00000.safetensors";
  std::string bytes = read_file(shard);
  const size_t header =
      size_t(uint8_t(bytes[0])) | size_t(uint8_t(bytes[1])) << 8 | size_t(uint8_t(bytes[2])) << 16;
  bytes[8 + header + 16] ^= 0x01;  // inside the first tensor of slot 0 (stats reads sample 0)
  std::ofstream(shard, std::ios::binary) << bytes;
  const Run stats = run_skelmo("dataset stats " + ds + " --out " + dir.path("report"));
  CHECK(stats.code == 2);
  CHECK_THAT(stats.err, Contains("shard-00000.safetensors") && Contains("CRC-32"));
  CHECK_FALSE(std::filesystem::exists(dir.path("report/stats.md")));
}

// tests/data/sweep: three cases; "worse" adds 0.01 to each, "mixed" +0.02 and -0.02 to the two
// unseen-family cases and 0 to the third.
TEST_CASE("sweep_tables.py: paired differences, marked only where the interval excludes 0",
          "[cli]") {
  const Run r = run_command("/usr/bin/python3 scripts/sweep_tables.py tests/data/sweep");
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Contains("| worse | 0.1600 +- 0.0000 | 0.3100 +- 0.0000 | 0.2100 +- 0.0000 |"));
  CHECK_THAT(r.out, Contains("| worse | +0.0100 [+0.0100, +0.0100] (worse) |"));
  CHECK_THAT(r.out,
             Contains("| mixed | +0.0000 [-0.0200, +0.0200] | +0.0000 [+0.0000, +0.0000] |"));
  CHECK_THAT(r.out, !Contains("| full | +"));  // the reference is not compared to itself
}
