// Files read through Assimp (assimp_import.h, import.h): a 3-bone skinned COLLADA strip with one
// animation written as text here (so CI always runs the path), its bad-input paths, and the
// skinned FBX files of Debian's assimp-testmodels compared with Assimp's own GLB conversion
// (`assimp export`, assimp-utils); those cases skip with a message when the packages are absent.
#include <assimp/scene.h>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "helpers.h"
#include "skelmo/asset/assimp_import.h"
#include "skelmo/asset/gltf_clip.h"
#include "skelmo/asset/gltf_export.h"
#include "skelmo/asset/gltf_import.h"
#include "skelmo/asset/import.h"
#include "skelmo/core/error.h"

using namespace skelmo;
using Catch::Matchers::Contains;
using skelmo::test::run_skelmo;
using skelmo::test::TempDir;

namespace {

// A strip of 8 vertices up +Y (rows at y = 0, 1, 2, 3), bones b0 -> b1 -> b2 at y = 0, 1, 2, each
// row bound to the bone below it (the top row to b2), and clip "bend": b1 turns 45 degrees about
// Z over 2 s. `skinned` false: the same strip without its controller (a plain mesh). `texture`:
// the image file its material's diffuse texture names ("": no material).
std::string collada_strip(bool skinned = true, const std::string& texture = "") {
  const std::string geometry = R"(
  <library_geometries><geometry id="strip-mesh" name="strip"><mesh>
    <source id="pos"><float_array id="pos-a" count="24">-0.1 0 0 0.1 0 0 -0.1 1 0 0.1 1 0 -0.1 2 0 0.1 2 0 -0.1 3 0 0.1 3 0</float_array>
      <technique_common><accessor source="#pos-a" count="8" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
    <vertices id="vtx"><input semantic="POSITION" source="#pos"/></vertices>
    <triangles count="6" material="skin"><input semantic="VERTEX" source="#vtx" offset="0"/><p>0 1 3 0 3 2 2 3 5 2 5 4 4 5 7 4 7 6</p></triangles>
  </mesh></geometry></library_geometries>)";
  const std::string controller = R"(
  <library_controllers><controller id="strip-skin"><skin source="#strip-mesh">
    <bind_shape_matrix>1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1</bind_shape_matrix>
    <source id="joints"><Name_array id="joints-a" count="3">b0 b1 b2</Name_array>
      <technique_common><accessor source="#joints-a" count="3" stride="1"><param name="JOINT" type="name"/></accessor></technique_common></source>
    <source id="binds"><float_array id="binds-a" count="48">1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 1 0 0 0 0 1 0 -1 0 0 1 0 0 0 0 1 1 0 0 0 0 1 0 -2 0 0 1 0 0 0 0 1</float_array>
      <technique_common><accessor source="#binds-a" count="3" stride="16"><param name="TRANSFORM" type="float4x4"/></accessor></technique_common></source>
    <source id="weights"><float_array id="weights-a" count="1">1</float_array>
      <technique_common><accessor source="#weights-a" count="1" stride="1"><param name="WEIGHT" type="float"/></accessor></technique_common></source>
    <joints><input semantic="JOINT" source="#joints"/><input semantic="INV_BIND_MATRIX" source="#binds"/></joints>
    <vertex_weights count="8"><input semantic="JOINT" source="#joints" offset="0"/><input semantic="WEIGHT" source="#weights" offset="1"/>
      <vcount>1 1 1 1 1 1 1 1</vcount><v>0 0 0 0 1 0 1 0 2 0 2 0 2 0 2 0</v></vertex_weights>
  </skin></controller></library_controllers>
  <library_animations><animation id="bend" name="bend">
    <source id="t"><float_array id="t-a" count="2">0 2</float_array>
      <technique_common><accessor source="#t-a" count="2" stride="1"><param name="TIME" type="float"/></accessor></technique_common></source>
    <source id="angle"><float_array id="angle-a" count="2">0 45</float_array>
      <technique_common><accessor source="#angle-a" count="2" stride="1"><param name="ANGLE" type="float"/></accessor></technique_common></source>
    <source id="interp"><Name_array id="interp-a" count="2">LINEAR LINEAR</Name_array>
      <technique_common><accessor source="#interp-a" count="2" stride="1"><param name="INTERPOLATION" type="name"/></accessor></technique_common></source>
    <sampler id="s"><input semantic="INPUT" source="#t"/><input semantic="OUTPUT" source="#angle"/><input semantic="INTERPOLATION" source="#interp"/></sampler>
    <channel source="#s" target="b1/rotZ.ANGLE"/>
  </animation></library_animations>)";
  const std::string material = texture.empty()
                                   ? ""
                                   : R"(
  <library_images><image id="img" name="img"><init_from>)" +
                                         texture + R"(</init_from></image></library_images>
  <library_effects><effect id="fx"><profile_COMMON>
    <newparam sid="surf"><surface type="2D"><init_from>img</init_from></surface></newparam>
    <newparam sid="samp"><sampler2D><source>surf</source></sampler2D></newparam>
    <technique sid="common"><lambert><diffuse><texture texture="samp" texcoord="UV0"/></diffuse></lambert></technique>
  </profile_COMMON></effect></library_effects>
  <library_materials><material id="mat" name="mat"><instance_effect url="#fx"/></material></library_materials>)";
  const std::string bind =
      texture.empty()
          ? ""
          : R"(<bind_material><technique_common><instance_material symbol="skin" target="#mat"/></technique_common></bind_material>)";
  const std::string instance =
      skinned ? R"(<instance_controller url="#strip-skin"><skeleton>#b0</skeleton>)" + bind +
                    "</instance_controller>"
              : R"(<instance_geometry url="#strip-mesh"/>)";
  return R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Y_UP</up_axis></asset>)" +
         material + geometry + (skinned ? controller : "") + R"(
  <library_visual_scenes><visual_scene id="scene">
    <node id="b0" sid="b0" name="b0" type="JOINT"><translate sid="location">0 0 0</translate>
      <node id="b1" sid="b1" name="b1" type="JOINT"><translate sid="location">0 1 0</translate><rotate sid="rotZ">0 0 1 0</rotate>
        <node id="b2" sid="b2" name="b2" type="JOINT"><translate sid="location">0 1 0</translate></node>
      </node>
    </node>
    <node id="strip" name="strip">)" +
         instance + R"(</node>
  </visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
)";
}

std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

// The strip skinned twice: a second controller on the same geometry whose bind shape matrix
// moves it 5 along +X, instanced by node "strip2" (two Assimp meshes whose offset matrices differ).
std::string collada_two_strips() {
  const std::string doc = collada_strip();
  const size_t begin = doc.find("<controller id=\"strip-skin\">");
  const size_t end = doc.find("</controller>", begin) + std::string("</controller>").size();
  std::string copy = doc.substr(begin, end - begin);
  for (const char* id : {"strip-skin", "joints", "binds", "weights"})
    copy = replace_all(copy, std::string("\"") + id, std::string("\"two-") + id);
  for (const char* id : {"strip-skin", "joints", "binds", "weights"})
    copy = replace_all(copy, std::string("#") + id, std::string("#two-") + id);
  copy = replace_all(copy, "<bind_shape_matrix>1 0 0 0 ", "<bind_shape_matrix>1 0 0 5 ");
  std::string out = doc;
  out.insert(out.find("</library_controllers>"), copy);
  out.insert(out.find("</visual_scene>"),
             R"(<node id="strip2" name="strip2"><instance_controller url="#two-strip-skin">)"
             R"(<skeleton>#b0</skeleton></instance_controller></node>)");
  return out;
}

std::string testmodel(const std::string& relative) {
  const std::string path = "/usr/share/assimp/models/" + relative;
  return std::filesystem::exists(path) ? path : "";
}

bool have_assimp_cli() {
  return std::system("command -v assimp >/dev/null 2>&1") == 0;
}

}  // namespace

TEST_CASE("a skinned COLLADA file imports through Assimp: joints, rest, weights, clip",
          "[asset][assimp]") {
  TempDir dir;
  const std::string file = dir.write("strip.dae", collada_strip());
  const Asset asset = import_asset(file);
  const Skeleton& sk = asset.skeleton;
  REQUIRE(sk.num_joints() == 3);
  CHECK(sk.names == std::vector<std::string>{"b0", "b1", "b2"});
  CHECK(sk.parents == std::vector<int>{-1, 0, 1});
  // Rest joints 1 apart on a line, in normalized space: equal bone lengths, collinear.
  const auto p = sk.rest_positions();
  CHECK((p[1] - p[0]).norm() == Approx((p[2] - p[1]).norm()).epsilon(1e-4));
  CHECK((p[1] - p[0]).normalized().dot((p[2] - p[1]).normalized()) == Approx(1).epsilon(1e-5));
  CHECK(asset.mesh.num_vertices() == 8);
  CHECK(asset.mesh.faces.size() == 6);
  CHECK(asset.mesh.max_influences() == 1);
  // The top row follows b2, the bottom row b0.
  for (int v = 0; v < 8; ++v) {
    const int j = asset.mesh.influence_joints[asset.mesh.influence_offsets[v]];
    const float y = asset.mesh.vertices[v].y() - p[0].y();
    CHECK(j == (y < 0.5f * (p[1] - p[0]).norm() ? 0 : y < 1.5f * (p[1] - p[0]).norm() ? 1 : 2));
  }
  REQUIRE(asset.clips.size() == 1);
  CHECK(asset.clips[0].duration == Approx(2.0f).margin(1e-4));
  CHECK(asset.clips[0].frames(24) == 49);
}

TEST_CASE("an Assimp file's texture is read from the asset's folder, and only from there",
          "[asset][assimp]") {
  TempDir dir;
  const std::string file = dir.write("sub/strip.dae", collada_strip(true, "tex.png"));
  REQUIRE(cv::imwrite(dir.path("sub/tex.png"), cv::Mat(4, 4, CV_8UC3, cv::Scalar(0, 0, 255))));
  const Asset asset = import_asset(file);
  const Material& material = asset.mesh.materials.at(asset.mesh.face_materials.at(0));
  REQUIRE(material.has_texture());
  const cv::Vec3b rgb = material.texture.at<cv::Vec3b>(0, 0);
  CHECK((rgb[0] == 255 && rgb[1] == 0 && rgb[2] == 0));
  // The glTF rule: a reference out of the asset's folder is refused, naming the material.
  REQUIRE(cv::imwrite(dir.path("outside.png"), cv::Mat(4, 4, CV_8UC3, cv::Scalar(0, 0, 255))));
  CHECK_THROWS_WITH(import_asset(dir.write("sub/out.dae", collada_strip(true, "../outside.png"))),
                    Contains("out.dae: material 0: texture '../outside.png': outside the asset's "
                             "folder"));
  // A missing texture leaves the base colour (FBX and COLLADA files often travel without theirs).
  const Asset bare = import_asset(dir.write("sub/bare.dae", collada_strip(true, "missing.png")));
  CHECK_FALSE(bare.mesh.materials.at(bare.mesh.face_materials.at(0)).has_texture());
}

// The strip with its texture embedded (a PNG as Assimp's compressed aiTexture, the material
// naming it "*0"), written by Assimp's exporter as .assbin: the embedded path of import_assimp.
TEST_CASE("an embedded texture written by Assimp's exporter is read", "[asset][assimp]") {
  TempDir dir;
  Assimp::Importer importer;
  REQUIRE(importer.ReadFile(dir.write("strip.dae", collada_strip(true, "tex.png")), 0));
  aiScene* scene = importer.GetOrphanedScene();
  std::vector<uchar> png;
  REQUIRE(cv::imencode(".png", cv::Mat(2, 2, CV_8UC3, cv::Scalar(255, 0, 0)), png));  // blue
  auto* texture = new aiTexture;
  texture->mWidth = unsigned(png.size());
  texture->mHeight = 0;  // compressed: mWidth bytes
  std::strcpy(texture->achFormatHint, "png");
  texture->pcData = reinterpret_cast<aiTexel*>(new char[png.size()]);
  std::memcpy(texture->pcData, png.data(), png.size());
  scene->mNumTextures = 1;
  scene->mTextures = new aiTexture* [1] { texture };
  const aiString name("*0");
  for (unsigned m = 0; m < scene->mNumMaterials; ++m)
    scene->mMaterials[m]->AddProperty(&name, AI_MATKEY_TEXTURE_DIFFUSE(0));
  const std::string file = dir.path("embedded.assbin");
  REQUIRE(Assimp::Exporter().Export(scene, "assbin", file) == AI_SUCCESS);
  delete scene;
  std::filesystem::remove(dir.path("strip.dae"));
  const Asset asset = import_asset(file);
  CHECK(asset.skeleton.num_joints() == 3);
  const Material& material = asset.mesh.materials.at(asset.mesh.face_materials.at(0));
  REQUIRE(material.has_texture());
  const cv::Vec3b rgb = material.texture.at<cv::Vec3b>(0, 0);
  CHECK((rgb[0] == 0 && rgb[1] == 0 && rgb[2] == 255));
}

TEST_CASE("an Assimp rig exports a GLB the Khronos validator accepts", "[asset][assimp]") {
  if (!std::filesystem::exists("tests/tools/node_modules/gltf-validator")) {
    WARN("tests/tools/node_modules/gltf-validator missing (scripts/setup.sh): skipped");
    return;
  }
  TempDir dir;
  const Asset asset = import_asset(dir.write("strip.dae", collada_strip()));
  const std::string glb = dir.path("animated.glb");
  export_glb(asset, sample_clip(asset, 0, 24), glb);
  const std::string cmd = "node tests/tools/validate.js '" + glb + "' > " + dir.path("report");
  REQUIRE(std::system(cmd.c_str()) == 0);
  const auto report = nlohmann::json::parse(skelmo::test::read_file(dir.path("report")));
  INFO(report.dump());
  CHECK(report["numErrors"] == 0);
  CHECK(report["numWarnings"] == 0);
  CHECK(import_gltf(glb).skeleton.names == asset.skeleton.names);
}

TEST_CASE("Assimp files without a skin, unreadable or unknown are refused naming the file",
          "[asset][assimp]") {
  TempDir dir;
  const std::string plain = dir.write("plain.dae", collada_strip(false));
  CHECK_THROWS_WITH(import_asset(plain), Contains("plain.dae: no skin") &&
                                             Contains("SkelMo needs a mesh skinned to joints"));
  const std::string garbage = dir.write("garbage.fbx", "this is not an FBX file\n");
  CHECK_THROWS_WITH(import_asset(garbage), Contains("garbage.fbx: Assimp cannot read it"));
  CHECK_THROWS_AS(import_asset(garbage), InputError);
  CHECK_THROWS_WITH(import_asset(dir.path("missing.fbx")), Contains("missing.fbx: cannot open"));
  const std::string empty = dir.write("empty.dae", "");
  CHECK_THROWS_WITH(import_asset(empty), Contains("empty.dae: empty file"));
  const std::string other = dir.write("rig.xyz", "x");
  CHECK_THROWS_WITH(import_asset(other), Contains("rig.xyz: unknown format '.xyz'") &&
                                             Contains("glb gltf") && Contains("fbx") &&
                                             Contains("dae"));
  CHECK(assimp_reads(".FBX"));
  CHECK_FALSE(assimp_reads(".glb"));  // SkelMo's own glTF path
}

// Assimp gives each mesh its own offset matrices; the one glTF skin takes the first mesh's, and
// the other mesh's vertices move into that bind space (Assimp's glTF exporter does not: its GLB
// of this file puts both strips at x = 0).
TEST_CASE("skinned meshes with different offset matrices merge where Assimp puts them",
          "[asset][assimp]") {
  TempDir dir;
  ImportOptions raw;
  raw.normalize = false;
  const Asset asset = import_asset(dir.write("two.dae", collada_two_strips()), raw);
  REQUIRE(asset.mesh.num_vertices() == 16);
  float max_x = -1e9f, min_x = 1e9f;
  for (const auto& v : asset.mesh.vertices) {
    max_x = std::max(max_x, v.x());
    min_x = std::min(min_x, v.x());
  }
  CHECK(min_x == Approx(-0.1f).margin(1e-5));
  CHECK(max_x == Approx(5.1f).margin(1e-5));
  CHECK(asset.skeleton.num_joints() == 3);
}

TEST_CASE("an Assimp file meets the glTF path's limits and messages", "[asset][assimp]") {
  TempDir dir;
  const std::string file = dir.write("strip.dae", collada_strip());
  ImportOptions few_joints;
  few_joints.max_joints = 2;
  CHECK_THROWS_WITH(import_asset(file, few_joints),
                    Contains("strip.dae: skin 0: 3 joints, more than data.max_joints = 2"));
  ImportOptions few_vertices;
  few_vertices.max_vertices = 4;
  CHECK_THROWS_AS(import_asset(file, few_vertices), InputError);
  CHECK_THROWS_WITH(import_asset(file, few_vertices),
                    Contains("strip.dae") && Contains("max_vertices"));
}

TEST_CASE("skelmo info reads a COLLADA rig; a file without skin exits 2", "[asset][assimp][cli]") {
  TempDir dir;
  const auto ok = run_skelmo("info " + dir.write("strip.dae", collada_strip()));
  CHECK(ok.code == 0);
  CHECK_THAT(ok.out + ok.err, Contains("b1"));
  const auto bad = run_skelmo("info " + dir.write("plain.dae", collada_strip(false)));
  CHECK(bad.code == 2);
  CHECK_THAT(bad.err, Contains("plain.dae: no skin"));
}

// The done criterion of the issue: the same joints, rest positions (1e-4 after normalization)
// and clip lengths as Assimp's own GLB conversion.
TEST_CASE("assimp-testmodels' skinned FBX and COLLADA files import as their GLB conversions do",
          "[asset][assimp]") {
  struct Model {
    const char* file;
    int joints, clips;
    bool converts = true;  // false: Assimp 5.2's own glTF exporter fails on it ("Failed to write")
  };
  // Every FBX and COLLADA file of assimp-testmodels whose meshes Assimp reads with bones (the
  // cameras and lights files: a mesh bound to the scene's nodes). library_animation_clips.dae
  // has a skin too, but Assimp cannot read it: exit 2 naming it, like a garbage file.
  for (const Model& m :
       {Model{"FBX/animation_with_skeleton.fbx", 15, 1}, Model{"FBX/huesitos.fbx", 9, 1},
        Model{"Collada/box_nested_animation.dae", 1, 1, false}, Model{"Collada/cameras.dae", 4, 0},
        Model{"Collada/lights.dae", 6, 0}}) {
    const std::string file = testmodel(m.file);
    if (file.empty()) {
      WARN(std::string(m.file) + ": not installed (apt-get install assimp-testmodels): skipped");
      continue;
    }
    INFO(file);
    const Asset asset = import_asset(file);
    CHECK(asset.skeleton.num_joints() == m.joints);
    REQUIRE(int(asset.clips.size()) == m.clips);
    for (const auto& clip : asset.clips) CHECK(clip.duration > 0);
    if (!have_assimp_cli()) {
      WARN("assimp (assimp-utils) not installed: the comparison with its GLB conversion skipped");
      continue;
    }
    if (!m.converts) continue;
    TempDir dir;
    const std::string glb = dir.path("converted.glb");
    REQUIRE(std::system(("assimp export '" + file + "' '" + glb + "' >/dev/null 2>&1").c_str()) ==
            0);
    const Asset converted = import_gltf(glb);
    REQUIRE(converted.skeleton.names == asset.skeleton.names);
    CHECK(converted.skeleton.parents == asset.skeleton.parents);
    // The joints compared in one normalized space (ours): Assimp's glTF exporter keeps 4
    // influences per vertex where SkelMo keeps all (animation_with_skeleton has up to 6), and the
    // rest mesh, skinned by them, sets the normalization (its floor moves by 4e-4 there).
    const Eigen::Matrix4f to_ours =
        asset.normalization.matrix() * converted.normalization.inverse();
    const auto a = asset.skeleton.rest_positions(), c = converted.skeleton.rest_positions();
    for (size_t j = 0; j < a.size(); ++j) {
      INFO("joint " << j << " " << asset.skeleton.names[j]);
      const Eigen::Vector3f cj = (to_ours * c[j].homogeneous()).head<3>();
      CHECK((a[j] - cj).norm() < 1e-4f);
    }
    CHECK(asset.normalization.scale == Approx(converted.normalization.scale).epsilon(1e-4));
    if (asset.mesh.max_influences() <= 4)  // the same weights: the same normalization
      CHECK((asset.normalization.translation - converted.normalization.translation).norm() < 1e-4f);
    REQUIRE(converted.clips.size() == asset.clips.size());
    for (size_t k = 0; k < asset.clips.size(); ++k)
      CHECK(asset.clips[k].duration == Approx(converted.clips[k].duration).margin(1e-4));
  }
}
