// Rigs built in code, written as glTF (skelmo/asset/gltf_build.h).
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "helpers.h"
#include "skelmo/asset/gltf_build.h"
#include "skelmo/asset/gltf_clip.h"
#include "skelmo/asset/gltf_export.h"
#include "skelmo/asset/gltf_import.h"
#include "skelmo/core/error.h"
#include "skelmo/zoo/character.h"

using namespace skelmo;
using Catch::Matchers::Contains;
using skelmo::test::TempDir;

TEST_CASE("a rig built in code becomes an asset, exports with a clip, validates and reads back",
          "[asset]") {
  const zoo::Character worm = zoo::worm(6, 2000);
  const Motion motion = zoo::wave_motion(worm.skeleton, 12, 24);
  const Asset asset = make_asset("worm", worm.skeleton, worm.mesh);
  CHECK(asset.path == "worm");
  REQUIRE(asset.skeleton.num_joints() == 6);
  CHECK(asset.skeleton.names == worm.skeleton.names);
  CHECK(asset.mesh.num_vertices() == worm.mesh.num_vertices());
  CHECK(asset.mesh.faces.size() == worm.mesh.faces.size());
  REQUIRE(asset.mesh.materials.size() == 2);  // the file's one, and the importer's fallback
  CHECK(asset.mesh.materials[0].has_texture());
  // Already normalized, so import keeps it where it is.
  const auto rest = asset.skeleton.rest_positions(), built = worm.skeleton.rest_positions();
  for (size_t j = 0; j < rest.size(); ++j) CHECK((rest[j] - built[j]).norm() < 1e-5f);

  TempDir dir;
  const std::string file = dir.path("worm.glb");
  export_glb(asset, motion, file);
  const std::string cmd = "node tests/tools/validate.js '" + file + "' > " + dir.path("report");
  REQUIRE(std::system(cmd.c_str()) == 0);
  const auto report = nlohmann::json::parse(skelmo::test::read_file(dir.path("report")));
  INFO(report.dump());
  CHECK(report["numErrors"] == 0);
  CHECK(report["numWarnings"] == 0);

  const Asset back = import_gltf(file);
  REQUIRE(back.clips.size() == 1);
  const Motion sampled = sample_clip(back, 0, 24);
  REQUIRE(sampled.frames == motion.frames);
  const JointPositions a = joint_positions(worm.skeleton, motion),
                       b = joint_positions(back.skeleton, sampled);
  for (size_t i = 0; i < a.xyz.size(); ++i) REQUIRE(std::abs(a.xyz[i] - b.xyz[i]) < 1e-4f);
}

TEST_CASE("a rig that is not bound or skinned is refused by name", "[asset]") {
  zoo::Character worm = zoo::worm(4, 500);
  SkinnedMesh unbound = worm.mesh;
  unbound.inverse_bind.clear();
  CHECK_THROWS_WITH(build_glb("w", worm.skeleton, unbound),
                    Contains("w: 0 inverse bind matrices for 4 joints"));
  SkinnedMesh empty = worm.mesh;
  empty.faces.clear();
  CHECK_THROWS_WITH(build_glb("w", worm.skeleton, empty), Contains("w: the mesh has no triangles"));
}
