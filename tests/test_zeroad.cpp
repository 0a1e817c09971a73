// The 0 A.D. importer on a small game archive made in code: a three-bone worm mesh (PMD), its
// clips (PSA), skeleton and actor XMLs and a DDS texture, zipped with libzip.
#include <zip.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

#include "helpers.h"
#include "skelmo/asset/gltf_clip.h"
#include "skelmo/asset/gltf_import.h"
#include "skelmo/core/error.h"
#include "skelmo/zeroad/archive.h"
#include "skelmo/zeroad/dds.h"
#include "skelmo/zeroad/library.h"
#include "skelmo/zeroad/rig.h"

namespace skelmo::zeroad {
namespace {

// Bones, in the game's model space: 0 base at the origin; 1 body at (0, 0, 1) below it; 2 tip at
// (0, 0, 2) below the body; 3 an IK target no vertex follows. The worm lies along +z.
Pmd worm_pmd() {
  Pmd pmd;
  for (int b = 0; b < 4; ++b) {
    BoneState s;
    s.translation = {0, 0, b < 3 ? float(b) : 3.0f};
    pmd.rest.push_back(s);
  }
  // Rings of 4 vertices at z = 0, 0.5, ..., 2.5, each following the bone below it.
  for (int ring = 0; ring < 6; ++ring)
    for (int k = 0; k < 4; ++k) {
      PmdVertex v;
      const float a = float(k) * float(M_PI) / 2;
      v.position = {0.2f * std::cos(a), 0.2f * std::sin(a), 0.5f * float(ring)};
      v.normal = {std::cos(a), std::sin(a), 0};
      v.uv = {float(k) / 4, float(ring) / 6};
      v.bones[0] = uint8_t(std::min(2, ring / 2));
      v.weights[0] = 1;
      pmd.vertices.push_back(v);
    }
  for (int ring = 0; ring < 5; ++ring)
    for (int k = 0; k < 4; ++k) {
      const auto a = uint16_t(ring * 4 + k), b = uint16_t(ring * 4 + (k + 1) % 4);
      pmd.faces.push_back({a, b, uint16_t(a + 4)});
      pmd.faces.push_back({b, uint16_t(b + 4), uint16_t(a + 4)});
    }
  return pmd;
}

// Forward kinematics of the worm: the body turns by `bend` about x, the tip by `bend` again;
// bone states are model space, as in a PSA. The IK target stays put.
std::vector<BoneState> worm_pose(float bend, float lift) {
  const Eigen::Quaternionf r(Eigen::AngleAxisf(bend, Eigen::Vector3f::UnitX()));
  std::vector<BoneState> pose(4);
  pose[0].translation = {0, lift, 0};
  pose[1].translation = pose[0].translation + Eigen::Vector3f(0, 0, 1);
  pose[1].rotation = r;
  pose[2].translation = pose[1].translation + r * Eigen::Vector3f(0, 0, 1);
  pose[2].rotation = r * r;
  pose[3].translation = {0, 0, 3};
  return pose;
}

Psa worm_psa(int frames, int bones = 4) {
  Psa psa;
  psa.bones = bones;
  psa.frames = frames;
  for (int f = 0; f < frames; ++f) {
    const auto pose = worm_pose(0.3f * float(f), 0.1f * float(f));
    for (int b = 0; b < bones; ++b) psa.states.push_back(pose[size_t(b) % 4]);
  }
  return psa;
}

// The worm's tree, and a decoy with as many bones whose tree is wrong (the tip under the base).
const char* kSkeletons = R"(<?xml version="1.0"?>
<skeletons>
  <standard_skeleton id="Decoy"><bone name="d0"><bone name="d1"/><bone name="d2"/><bone name="d3"/></bone></standard_skeleton>
  <standard_skeleton id="Worm"><bone name="base"><bone name="body"><bone name="tip"/></bone><bone name="ik"/></bone></standard_skeleton>
</skeletons>)";

const char* kActor = R"(<?xml version="1.0"?>
<actor version="1">
  <group><variant file="worm/base.xml" name="Base"><mesh>skeletal/worm.dae</mesh></variant></group>
  <group><variant name="Skin"><textures><texture file="skeletal/worm.png" name="baseTex"/></textures></variant></group>
</actor>)";

const char* kVariant = R"(<?xml version="1.0"?>
<variant name="Base">
  <animations>
    <animation file="other/worm_wiggle.dae" name="Walk" speed="40"/>
    <animation file="other/worm_other.dae" name="Idle" speed="100"/>
    <animation file="other/worm_missing.dae" name="Death"/>
  </animations>
</variant>)";

// A zip of `entries`, stored uncompressed (so a test can find and damage an entry's bytes).
void write_zip(const std::string& path, const std::map<std::string, std::string>& entries) {
  int error = 0;
  zip_t* z = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  REQUIRE(z != nullptr);
  for (const auto& [name, bytes] : entries) {
    zip_source_t* source = zip_source_buffer(z, bytes.data(), bytes.size(), 0);
    const zip_int64_t index = zip_file_add(z, name.c_str(), source, ZIP_FL_OVERWRITE);
    REQUIRE(index >= 0);
    REQUIRE(zip_set_file_compression(z, zip_uint64_t(index), ZIP_CM_STORE, 0) == 0);
  }
  REQUIRE(zip_close(z) == 0);
}

std::map<std::string, std::string> worm_archive() {
  cv::Mat texture(16, 16, CV_8UC3, cv::Scalar(200, 120, 40));
  std::map<std::string, std::string> entries = {
      {"art/skeletons/worm.xml", kSkeletons},
      {"art/actors/fauna/worm.xml", kActor},
      {"art/variants/worm/base.xml", kVariant},
      {"art/meshes/skeletal/worm.dae.cached.pmd", write_pmd(worm_pmd())},
      {"art/animation/other/worm_wiggle.dae.cached.psa", write_psa(worm_psa(5))},
      {"art/animation/other/worm_other.dae.cached.psa", write_psa(worm_psa(3, 7))},
      {"art/textures/skins/skeletal/worm.png.cached.dds", write_dds(texture, true)},
  };
  // The same worm as a reserved species: never read unless asked for.
  std::string giraffe = kActor;
  giraffe.replace(giraffe.find("skeletal/worm.dae"), 17, "skeletal/giraffe.dae");
  entries["art/actors/fauna/giraffe.xml"] = giraffe;
  entries["art/meshes/skeletal/giraffe.dae.cached.pmd"] = write_pmd(worm_pmd());
  return entries;
}

}  // namespace

TEST_CASE("zeroad: PMD and PSA round-trip through the writers; damaged files name the field",
          "[zeroad]") {
  const Pmd pmd = read_pmd(write_pmd(worm_pmd()), "worm.pmd");
  CHECK(pmd.vertices.size() == 24);
  CHECK(pmd.faces.size() == 40);
  REQUIRE(pmd.rest.size() == 4);
  CHECK(pmd.rest[2].translation.isApprox(Eigen::Vector3f(0, 0, 2)));
  const Psa psa = read_psa(write_psa(worm_psa(5)), "worm.psa");
  CHECK(psa.bones == 4);
  CHECK(psa.frames == 5);
  CHECK(psa.at(4, 2).translation.isApprox(worm_pose(1.2f, 0.4f)[2].translation));

  std::string bytes = write_pmd(worm_pmd());
  CHECK_THROWS_WITH(read_pmd(bytes.substr(0, bytes.size() - 10), "a.pmd"),
                    Catch::Contains("a.pmd: data_size"));
  std::string bad_face = bytes;
  const size_t face0 = 12 + 8 + 24 * (24 + 8 + 20) + 4;  // header, counts, vertices, numFaces
  bad_face[face0] = char(99);
  CHECK_THROWS_WITH(read_pmd(bad_face, "a.pmd"), Catch::Contains("face vertex 99 of 24"));
  CHECK_THROWS_WITH(read_psa("PSMD1234", "a.psa"), Catch::Contains("a.psa"));
  std::string huge = write_psa(worm_psa(1));
  huge[huge.size() - 7 * 4 * 4 - 4] = char(0x7f);  // numFrames' low byte: far more than fit
  CHECK_THROWS_WITH(read_psa(huge, "a.psa"), Catch::Contains("do not fit"));
}

TEST_CASE("zeroad: DXT1 and DXT5 textures decode to the image", "[zeroad]") {
  cv::Mat image(8, 12, CV_8UC3, cv::Scalar(10, 200, 90));
  for (bool dxt5 : {false, true}) {
    const cv::Mat decoded = read_dds(write_dds(image, dxt5), "t.dds");
    REQUIRE(decoded.size() == image.size());
    CHECK(cv::norm(decoded, image, cv::NORM_INF) <= 8);
  }
  CHECK_THROWS_WITH(read_dds("DDS nope", "t.dds"), Catch::Contains("t.dds: not a DDS"));
}

TEST_CASE("zeroad: the rig's joints follow the PSA's bone positions to 1e-4 through a GLB",
          "[zeroad]") {
  const auto skeletons = read_skeletons(kSkeletons, "worm.xml");
  REQUIRE(skeletons.size() == 2);
  const Psa psa = worm_psa(5);
  const Rig rig = build_rig("worm", worm_pmd(), cv::Mat(), skeletons, {{{"Walk", "w.psa"}, psa}});
  CHECK(rig.skeleton_id == "Worm");  // the decoy's bones do not stay rigid
  CHECK(rig.skeleton.names == std::vector<std::string>{"base", "body", "tip"});
  CHECK(rig.dropped_bones == std::vector<std::string>{"ik"});
  REQUIRE(rig.clips.size() == 1);
  CHECK(rig.clips[0].name == "w");
  CHECK(rig.clips[0].motion.fps == Approx(30));

  test::TempDir dir;
  const auto glb = build_glb("worm", rig.skeleton, rig.mesh, rig.clips);
  const std::string file = dir.write("worm.glb", std::string(glb.begin(), glb.end()));
  ImportOptions options;
  options.normalize = false;
  options.fps = 30;
  const Asset asset = import_gltf(file, options);
  REQUIRE(asset.clips.size() == 1);
  const JointPositions joints = joint_positions(asset.skeleton, sample_clip(asset, 0, 30));
  REQUIRE(joints.frames == 5);
  double worst = 0;
  for (int f = 0; f < 5; ++f)
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3f game = psa.at(f, j).translation;
      const Eigen::Vector3f gltf(game.x(), game.y(), -game.z());  // left- to right-handed
      worst = std::max(worst, double((joints.at(f, j) - gltf).norm()));
    }
  CHECK(worst < 1e-4);
  // Mirrored triangles are rewound: the first face's normal still points out of the worm.
  const auto& f0 = asset.mesh.faces[0];
  const Eigen::Vector3f a = asset.mesh.vertices[f0[0]], b = asset.mesh.vertices[f0[1]],
                        c = asset.mesh.vertices[f0[2]];
  const Eigen::Vector3f centre = (a + b + c) / 3;
  CHECK((b - a).cross(c - a).dot(Eigen::Vector3f(centre.x(), centre.y(), 0)) > 0);
}

TEST_CASE("zeroad: a clip of another bone count is skipped; no fitting skeleton is an error",
          "[zeroad]") {
  const auto skeletons = read_skeletons(kSkeletons, "worm.xml");
  const Rig rig =
      build_rig("worm", worm_pmd(), cv::Mat(), skeletons,
                {{{"Walk", "a.psa"}, worm_psa(5)}, {{"Idle", "b.psa"}, worm_psa(3, 7)}});
  REQUIRE(rig.skipped_clips.size() == 1);
  CHECK(rig.skipped_clips[0] == "b.psa: 7 bones, the mesh has 4");
  const auto decoy_only = std::vector<StandardSkeleton>{skeletons[0]};
  CHECK_THROWS_WITH(
      build_rig("worm", worm_pmd(), cv::Mat(), decoy_only, {{{"Walk", "a.psa"}, worm_psa(5)}}),
      Catch::Contains("worm: no standard skeleton with 4 bones keeps the bone lengths"));
  Pmd static_mesh = worm_pmd();
  static_mesh.rest.clear();
  for (auto& v : static_mesh.vertices) v.bones[0] = kNoBone;
  CHECK_THROWS_WITH(build_rig("rock", static_mesh, cv::Mat(), skeletons, {}),
                    Catch::Contains("rock: the mesh has no bones"));
}

TEST_CASE("zeroad: import_library converts the archive, lists what it skips, holds out reserved",
          "[zeroad]") {
  test::TempDir dir;
  const std::string zip = dir.path("public.zip");
  write_zip(zip, worm_archive());
  ImportRequest request;
  request.archive = zip;
  request.out = dir.path("out");
  const ImportReport report = import_library(request);
  CHECK(report.characters == 1);
  CHECK(report.clips == 1);
  CHECK(report.reserved_characters == 1);
  const auto index = nlohmann::json::parse(test::read_file(report.index));
  REQUIRE(index["characters"].size() == 1);
  const auto& worm = index["characters"][0];
  CHECK(worm["name"] == "worm");
  CHECK(worm["species"] == "worm");
  CHECK(worm["family"] == "other");
  CHECK(worm["joints"] == 3);
  CHECK(worm["clips"][0]["state"] == "Walk");
  CHECK(worm["clips"][0]["frames"] == 5);
  CHECK(worm["clips"][0]["actor_speed"] == Approx(0.4));
  REQUIRE(worm["skipped_clips"].size() == 2);  // the missing PSA and the 7-bone one
  CHECK(worm["skipped_clips"][0].get<std::string>().find("worm_missing") != std::string::npos);
  CHECK(std::filesystem::exists(dir.path("out/worm.glb")));
  CHECK_FALSE(std::filesystem::exists(dir.path("out/giraffe.glb")));
  CHECK(index["license"].get<std::string>().find("CC-BY-SA 3.0") != std::string::npos);

  request.reserved = {"giraffe"};
  CHECK(import_library(request).characters == 2);
  request.reserved = {"worm"};
  CHECK_THROWS_WITH(import_library(request), Catch::Contains("--reserved worm: not a reserved"));
}

TEST_CASE("zeroad: a damaged archive entry or a file that is not a zip names the file",
          "[zeroad]") {
  test::TempDir dir;
  auto entries = worm_archive();
  write_zip(dir.path("public.zip"), entries);
  // Flip a byte inside the stored PMD's data: its CRC no longer matches.
  std::string bytes = test::read_file(dir.path("public.zip"));
  const size_t at = bytes.rfind("PSMD");  // the worm's (the giraffe's comes first)
  REQUIRE(at != std::string::npos);
  bytes[at + 40] = char(bytes[at + 40] ^ 0x55);
  dir.write("damaged.zip", bytes);
  const Archive damaged(dir.path("damaged.zip"));
  CHECK_THROWS_WITH(damaged.read("art/meshes/skeletal/worm.dae.cached.pmd"),
                    Catch::Contains("damaged entry"));
  CHECK_THROWS_WITH(Archive(dir.write("not.zip", "hello")),
                    Catch::Contains("not.zip: cannot open as a zip archive"));
  const Archive archive(dir.path("public.zip"));
  CHECK_THROWS_WITH(archive.read("art/none.xml"), Catch::Contains("art/none.xml: no such entry"));
  CHECK_THROWS_WITH(archive.read("art/actors/fauna/worm.xml", 10), Catch::Contains("limit 10"));
}

TEST_CASE("zeroad: species rules name the families; reserved species", "[zeroad]") {
  CHECK(species_of("art/meshes/skeletal/new/m_tunic_short.dae.cached.pmd").species == "human");
  CHECK(species_of("art/meshes/skeletal/wolfhound.dae.cached.pmd").species == "dog");
  CHECK(species_of("art/meshes/skeletal/horse_barb.dae.cached.pmd").family == "quadruped");
  CHECK(species_of("art/meshes/skeletal/seagull.dae.cached.pmd").family == "bird");
  CHECK(reserved_species().size() == 6);
}

}  // namespace skelmo::zeroad
