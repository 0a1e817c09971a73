// The inputs the fuzzers found (tests/fuzz/regressions/<target>/, minimized) go through the same
// readers in the normal build: each must be read or refused with the project's own error
// (skelmo::Error), never crash or throw anything else (tests/fuzz/README.md).
#include <catch2/catch.hpp>

#include <filesystem>
#include <typeinfo>

#include "tests/fuzz/readers.h"
#include "tests/helpers.h"

namespace fs = std::filesystem;
using namespace skelmo;

TEST_CASE("fuzz: every regression input is read or refused with a skelmo::Error", "[fuzz]") {
  const fs::path root = "tests/fuzz/regressions";
  REQUIRE(fs::is_directory(root));
  int inputs = 0;
  for (const auto& folder : fs::directory_iterator(root)) {
    if (!folder.is_directory()) continue;
    const std::string target = folder.path().filename().string();
    INFO("tests/fuzz/regressions/" << target << ": a folder per fuzz target");
    REQUIRE(fuzz::readers().count(target) == 1);
    for (const auto& file : fs::directory_iterator(folder.path())) {
      INFO(file.path().string());
      const std::string bytes = test::read_file(file.path().string());
      try {
        fuzz::readers().at(target)(bytes);
      } catch (const Error&) {
      } catch (const std::exception& e) {
        FAIL("escaped " << typeid(e).name() << ": " << e.what());
      }
      ++inputs;
    }
  }
  CHECK(inputs > 0);
}

// Without ASan the first finding only read past a buffer; its hand-made twin names the problem.
TEST_CASE("fuzz: a GLB image whose buffer view lies past its buffer is refused", "[fuzz][asset]") {
  const std::string bytes =
      test::read_file("tests/fuzz/regressions/gltf/image-view-past-buffer.glb");
  CHECK_THROWS_WITH(fuzz::read_gltf(bytes), Catch::Contains("image 0: bufferView 0 lies outside "
                                                            "its buffer"));
}
