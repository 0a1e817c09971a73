// The inputs the fuzzers found (tests/fuzz/regressions/<target>/) go through the same readers in
// the normal build: each must be read or refused with the project's own error (skelmo::Error),
// never crash or throw anything else (tests/fuzz/README.md).
#include <catch2/catch.hpp>

#include <filesystem>
#include <typeinfo>

#include "skelmo/core/error.h"
#include "tests/fuzz/readers.h"
#include "tests/helpers.h"

namespace fs = std::filesystem;
using namespace skelmo;

namespace {

// Feeds every file of root/<target>/ to that target's reader; returns how many there were.
int feed_all(const fs::path& root) {
  REQUIRE(fs::is_directory(root));
  int inputs = 0;
  for (const auto& folder : fs::directory_iterator(root)) {
    if (!folder.is_directory()) continue;
    const std::string target = folder.path().filename().string();
    INFO(root.string() << "/" << target << ": a folder per fuzz target");
    REQUIRE(fuzz::readers().count(target) == 1);
    for (const auto& file : fs::directory_iterator(folder.path())) {
      INFO(file.path().string());
      const std::string bytes = test::read_file(file.path().string());
      try {
        fuzz::readers().at(target)(bytes);
      } catch (const Error&) {
      } catch (const std::exception& e) {
        FAIL_CHECK("escaped " << typeid(e).name() << ": " << e.what());
      }
      ++inputs;
    }
  }
  return inputs;
}

}  // namespace

TEST_CASE("fuzz: every regression input is read or refused with a skelmo::Error", "[fuzz]") {
  CHECK(feed_all("tests/fuzz/regressions") > 0);
}

// Without ASan the first finding only read past a buffer; its hand-made twin names the problem.
TEST_CASE("fuzz: a GLB image whose buffer view lies past its buffer is refused", "[fuzz][asset]") {
  const std::string bytes =
      test::read_file("tests/fuzz/regressions/gltf/image-view-past-buffer.glb");
  CHECK_THROWS_WITH(fuzz::read_gltf(bytes), Catch::Contains("image 0: bufferView 0 lies outside "
                                                            "its buffer"));
}

TEST_CASE("fuzz: a config that extends a name the system refuses is a ConfigError",
          "[fuzz][config]") {
  CHECK_THROWS_WITH(
      fuzz::read_config("extends: " + std::string(300, 'n')),
      Catch::Contains("extends: cannot read config file") && Catch::Contains("File name too long"));
}

TEST_CASE("fuzz: a BVH Frames count the text cannot hold is refused before allocating",
          "[fuzz][asset]") {
  CHECK_THROWS_WITH(
      fuzz::read_bvh(test::read_file("tests/fuzz/regressions/bvh/frames-past-text.bvh")),
      Catch::Contains("Frames: 2000000000 needs 2000000000 values"));
  CHECK_THROWS_WITH(
      fuzz::read_bvh(test::read_file("tests/fuzz/regressions/bvh/joint-without-channels.bvh")),
      Catch::Contains("joint 'a' has no CHANNELS"));
}

TEST_CASE("fuzz: a DDS of 2^32-1 x 2^32-1 pixels is refused by its size, without overflow",
          "[fuzz][zeroad]") {
  CHECK_THROWS_WITH(
      fuzz::read_dds(test::read_file("tests/fuzz/regressions/dds/size-overflows-int64.dds")),
      Catch::Contains("DDS size 4294967295 x 4294967295 (limit"));
}
