// Rigged assets: skeleton topology, FK and skinning, keyframe interpolation, glTF import (with
// every bad-input path), GLB export checked by the Khronos validator, BVH and joints JSON, and
// `skelmo info`. Fixtures are built in code (gltf_builder.h).
#include <sys/stat.h>
#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

#include <sys/wait.h>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "gltf_builder.h"
#include "helpers.h"
#include "skelmo/asset/animation_sampling.h"
#include "skelmo/asset/bvh.h"
#include "skelmo/asset/gltf_clip.h"
#include "skelmo/asset/gltf_export.h"
#include "skelmo/asset/gltf_import.h"
#include "skelmo/asset/joints_json.h"
#include "skelmo/core/config.h"
#include "skelmo/core/error.h"

using namespace skelmo;
using Catch::Matchers::Contains;
using Eigen::Quaternionf;
using Eigen::Vector3f;
using nlohmann::json;
using skelmo::test::GltfBuilder;
using skelmo::test::read_file;
using skelmo::test::TempDir;

namespace {

Quaternionf axis_angle(float degrees, const Vector3f& axis) {
  return Quaternionf(Eigen::AngleAxisf(degrees * float(M_PI) / 180, axis.normalized()));
}

std::vector<float> xyzw(const Quaternionf& q) {
  return {q.x(), q.y(), q.z(), q.w()};
}

bool near(const Vector3f& a, const Vector3f& b, float tol = 1e-5f) {
  return (a - b).norm() < tol;
}

// One node of a fixture: a joint (in the skin) or an intermediate node.
struct NodeSpec {
  std::string name;
  int parent = -1;
  Vector3f t = Vector3f::Zero();
  Quaternionf r = Quaternionf::Identity();
  bool joint = true;
};

// A skinned rig: the spec's nodes (node i = spec i), then a mesh node at the scene root skinned to
// the joints: a small triangle per joint (weight 1) and one per bone midpoint (0.5 / 0.5).
GltfBuilder make_rig(const std::vector<NodeSpec>& spec) {
  GltfBuilder b;
  std::vector<Eigen::Matrix4f> global(spec.size());
  std::vector<int> joints, skin_index(spec.size(), -1);
  for (size_t i = 0; i < spec.size(); ++i) {
    const auto& s = spec[i];
    json node = {{"name", s.name}};
    if (!s.t.isZero()) node["translation"] = {s.t.x(), s.t.y(), s.t.z()};
    if (!s.r.coeffs().isApprox(Quaternionf::Identity().coeffs())) node["rotation"] = xyzw(s.r);
    b.add_node(node, s.parent);
    Transform tr;
    tr.translation = s.t;
    tr.rotation = s.r;
    global[i] = s.parent < 0 ? tr.matrix() : Eigen::Matrix4f(global[s.parent] * tr.matrix());
    if (s.joint) {
      skin_index[i] = int(joints.size());
      joints.push_back(int(i));
    }
  }
  std::vector<float> pos, nrm, uv, wts, ibm;
  std::vector<uint16_t> jnt, idx;
  auto triangle = [&](const Vector3f& c, int j0, int j1, float w0) {
    const Vector3f corners[3] = {c + Vector3f(-0.05f, 0, 0), c + Vector3f(0.05f, 0, 0),
                                 c + Vector3f(0, 0.05f, 0.02f)};
    for (const auto& p : corners) {
      idx.push_back(uint16_t(pos.size() / 3));
      pos.insert(pos.end(), {p.x(), p.y(), p.z()});
      nrm.insert(nrm.end(), {0, 0, 1});
      uv.insert(uv.end(), {0.5f, 0.5f});
      jnt.insert(jnt.end(), {uint16_t(j0), uint16_t(j1), 0, 0});
      wts.insert(wts.end(), {w0, 1 - w0, 0, 0});
    }
  };
  for (size_t i = 0; i < spec.size(); ++i) {
    if (!spec[i].joint) continue;
    const Vector3f p = global[i].topRightCorner<3, 1>();
    triangle(p, skin_index[i], 0, 1.0f);
    int up = spec[i].parent;
    while (up >= 0 && !spec[up].joint) up = spec[up].parent;
    if (up >= 0)
      triangle((p + Vector3f(global[up].topRightCorner<3, 1>())) / 2, skin_index[up], skin_index[i],
               0.5f);
  }
  for (int j : joints) {
    const Eigen::Matrix4f inv = global[j].inverse();
    ibm.insert(ibm.end(), inv.data(), inv.data() + 16);
  }
  json prim = {{"attributes",
                {{"POSITION", b.add_floats(pos, "VEC3", true, 34962)},
                 {"NORMAL", b.add_floats(nrm, "VEC3", false, 34962)},
                 {"TEXCOORD_0", b.add_floats(uv, "VEC2", false, 34962)},
                 {"JOINTS_0", b.add_u16(jnt, "VEC4", 34962)},
                 {"WEIGHTS_0", b.add_floats(wts, "VEC4", false, 34962)}}},
               {"indices", b.add_u16(idx, "SCALAR", 34963)}};
  b.doc["meshes"].push_back({{"name", "body"}, {"primitives", {prim}}});
  b.doc["skins"].push_back(
      {{"joints", joints}, {"inverseBindMatrices", b.add_floats(ibm, "MAT4")}});
  b.add_node({{"name", "mesh"}, {"mesh", 0}, {"skin", 0}});
  return b;
}

// hip (origin) -> knee (+1 y) -> foot (+1 y), and a clip "Bend": the knee turns 90 deg about +Z
// and the hip moves +1 x over one second.
GltfBuilder chain_rig() {
  auto b = make_rig({{"hip", -1}, {"knee", 0, {0, 1, 0}}, {"foot", 1, {0, 1, 0}}});
  b.add_animation("Bend", {{1,
                            "rotation",
                            {0, 1},
                            [] {
                              auto v = xyzw(Quaternionf::Identity());
                              auto w = xyzw(axis_angle(90, Vector3f::UnitZ()));
                              v.insert(v.end(), w.begin(), w.end());
                              return v;
                            }()},
                           {0, "translation", {0, 1}, {0, 0, 0, 1, 0, 0}}});
  return b;
}

ImportOptions unnormalized() {
  ImportOptions o;
  o.normalize = false;
  return o;
}

std::string import_error(const std::string& path, const ImportOptions& options = {}) {
  try {
    import_gltf(path, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

json validate(const std::string& file) {
  REQUIRE(std::filesystem::exists("tests/tools/node_modules/gltf-validator"));  // scripts/setup.sh
  TempDir dir;
  const std::string cmd = "node tests/tools/validate.js '" + file + "' > " + dir.path("report");
  REQUIRE(std::system(cmd.c_str()) == 0);
  return json::parse(read_file(dir.path("report")));
}

void check_valid(const std::string& file) {
  const json report = validate(file);
  INFO(report.dump());
  CHECK(report["numErrors"] == 0);
  CHECK(report["numWarnings"] == 0);
}

}  // namespace

TEST_CASE("FK on a 3-joint chain gives hand-computed positions", "[asset]") {
  Skeleton sk;
  sk.names = {"a", "b", "c"};
  sk.parents = {-1, 0, 1};
  sk.rest_local.resize(3);
  sk.rest_local[1].translation = {0, 1, 0};
  sk.rest_local[2].translation = {0, 1, 0};
  Motion m = Motion::rest(sk, 2, 24);
  m.root_translations[1] = {1, 0, 0};
  m.rotation(1, 0) = axis_angle(90, Vector3f::UnitZ());   // the whole chain turns to -x
  m.rotation(1, 1) = axis_angle(-90, Vector3f::UnitZ());  // and the second bone back to +y
  const JointPositions p = joint_positions(sk, m);
  CHECK(near(p.at(0, 2), {0, 2, 0}));
  CHECK(near(p.at(1, 0), {1, 0, 0}));
  CHECK(near(p.at(1, 1), {0, 0, 0}));
  CHECK(near(p.at(1, 2), {0, 1, 0}));
  CHECK(tree_depth(sk) == 2);

  // The whole motion turned 90 degrees about +Y (x' = x cos + z sin): every joint of every frame
  // turned as a point, the bones' articulation kept. Frame 1's root at (1, 0, 0) goes to (0, 0,
  // -1).
  const JointPositions turned = joint_positions(sk, turned_about_vertical(sk, m, float(M_PI / 2)));
  for (int l = 0; l < 2; ++l)
    for (int j = 0; j < 3; ++j) {
      const Vector3f x = p.at(l, j);
      CHECK(near(turned.at(l, j), {x.z(), x.y(), -x.x()}));
    }

  // Linear blend skinning: a vertex half on b, half on c, bound at rest.
  SkinnedMesh mesh;
  mesh.vertices = {{0.5f, 1, 0}};
  mesh.add_influences({{1, 0.25f}, {2, 0.25f}, {0, 0.0f}});  // normalized to 0.5 / 0.5
  mesh.bind_to_rest(sk.rest_global());
  CHECK(mesh.max_influences() == 2);
  CHECK(mesh.influence_weights == std::vector<float>{0.5f, 0.5f});
  const auto skinned = skin_vertices(mesh, global_transforms(sk, m, 1));
  // On b: rest offset (0.5, 0, 0) from b stays (b is unrotated globally) -> (0.5, 0, 0).
  // On c: offset (0.5, -1, 0) from c (at (0, 1, 0)) -> (0.5, 0, 0). Blend: (0.5, 0, 0).
  CHECK(near(skinned[0], {0.5f, 0, 0}));
}

TEST_CASE("hop distances and relation types on a branching tree", "[asset]") {
  // 0 root; 1 spine (0); 2 head (1); 3 arm (1); 4 leg (0)
  Skeleton sk;
  sk.names = {"root", "spine", "head", "arm", "leg"};
  sk.parents = {-1, 0, 1, 1, 0};
  sk.rest_local.resize(5);
  const auto d = hop_distances(sk, 2);
  auto D = [&](int i, int j) { return d[i * 5 + j]; };
  CHECK(D(0, 0) == 0);
  CHECK(D(2, 3) == 2);
  CHECK(D(2, 4) == 2);  // 3 hops, capped at 2
  CHECK(D(4, 1) == 2);
  CHECK(hop_distances(sk, 5)[2 * 5 + 4] == 3);
  const auto r = relations(sk);
  auto R = [&](int i, int j) { return r[i * 5 + j]; };
  CHECK(R(0, 0) == Relation::self);
  CHECK(R(2, 2) == Relation::end_effector);
  CHECK(R(2, 1) == Relation::parent);
  CHECK(R(1, 2) == Relation::child);
  CHECK(R(2, 3) == Relation::sibling);
  CHECK(R(1, 4) == Relation::sibling);
  CHECK(R(2, 4) == Relation::none);
  CHECK(std::string(to_string(Relation::end_effector)) == "end_effector");
  CHECK(tree_depth(sk) == 2);
}

TEST_CASE("removing and inserting joints keeps the other joints where they were", "[asset]") {
  Skeleton sk;
  sk.names = {"root", "spine", "head", "arm"};
  sk.parents = {-1, 0, 1, 1};
  sk.rest_local.resize(4);
  sk.rest_local[1].translation = {0, 1, 0};
  sk.rest_local[1].rotation = axis_angle(90, Vector3f::UnitZ());
  sk.rest_local[2].translation = {0, 1, 0};
  sk.rest_local[3].translation = {1, 0, 0};
  const auto rest = sk.rest_positions();

  const Skeleton removed = remove_joint(sk, 1);
  CHECK(removed.names == std::vector<std::string>{"root", "head", "arm"});
  CHECK(removed.parents == std::vector<int>{-1, 0, 0});
  CHECK(near(removed.rest_positions()[1], rest[2]));
  CHECK(near(removed.rest_positions()[2], rest[3]));
  CHECK_THROWS_AS(remove_joint(sk, 0), InputError);

  const Skeleton inserted = insert_joint(sk, 2, 0.25f);
  CHECK(inserted.names == std::vector<std::string>{"root", "spine", "head_in", "head", "arm"});
  CHECK(inserted.parents == std::vector<int>{-1, 0, 1, 2, 1});
  const auto ip = inserted.rest_positions();
  CHECK(near(ip[2], rest[1] + 0.25f * (rest[2] - rest[1])));
  CHECK(near(ip[3], rest[2]));
  CHECK(near(ip[4], rest[3]));

  JointPositions p;
  p.frames = 1;
  p.joints = 4;
  for (const auto& r : rest) p.xyz.insert(p.xyz.end(), {r.x(), r.y(), r.z()});
  const auto pr = remove_joint(p, 1);
  CHECK(pr.joints == 3);
  CHECK(near(pr.at(0, 1), rest[2]));
  const auto pi = insert_joint(p, sk, 2, 0.25f);
  CHECK(pi.joints == 5);
  CHECK(near(pi.at(0, 2), ip[2]));
  CHECK(near(pi.at(0, 4), rest[3]));
}

TEST_CASE("keyframe interpolation follows the glTF spec's formulas", "[asset]") {
  float out[4];
  Keyframes lin;
  lin.times = {1, 3};
  lin.values = {0, 0, 0, 2, 4, 6};
  sample_keyframes(lin, 1.5f, out);
  CHECK(out[0] == Approx(0.5f));
  CHECK(out[2] == Approx(1.5f));
  sample_keyframes(lin, 0, out);  // before the first key: the first value
  CHECK(out[1] == 0);
  sample_keyframes(lin, 9, out);  // after the last: the last
  CHECK(out[1] == 4);

  Keyframes step = lin;
  step.interpolation = Interpolation::step;
  sample_keyframes(step, 2.9f, out);
  CHECK(out[0] == 0);

  // Slerp halfway from identity to 90 deg about z is 45 deg about z, also when the second key
  // is given as -q (the shorter arc).
  Keyframes rot;
  rot.rotation = true;
  rot.width = 4;
  rot.times = {0, 1};
  const auto q90 = axis_angle(90, Vector3f::UnitZ());
  rot.values = {0, 0, 0, 1, q90.x(), q90.y(), q90.z(), q90.w()};
  sample_keyframes(rot, 0.5f, out);
  const auto q45 = axis_angle(45, Vector3f::UnitZ());
  CHECK(std::fabs(Quaternionf(out[3], out[0], out[1], out[2]).dot(q45)) == Approx(1));
  for (int i = 4; i < 8; ++i) rot.values[i] = -rot.values[i];
  sample_keyframes(rot, 0.5f, out);
  CHECK(std::fabs(Quaternionf(out[3], out[0], out[1], out[2]).dot(q45)) == Approx(1));
  CHECK(std::fabs(out[2]) == Approx(std::sin(M_PI / 8)).epsilon(1e-5));

  // Cubic spline: p(s) = (2s^3-3s^2+1) v0 + td (s^3-2s^2+s) b0 + (-2s^3+3s^2) v1 + td (s^3-s^2) a1.
  // v0 = 0, b0 = 1 (out-tangent), v1 = 1, a1 = 0 (in-tangent), td = 2, s = 0.5:
  // 2 * 0.125 * 1 + 0.5 * 1 = 0.75. Per key: (in-tangent, value, out-tangent).
  Keyframes cubic;
  cubic.interpolation = Interpolation::cubic_spline;
  cubic.width = 3;
  cubic.times = {0, 2};
  cubic.values = {9, 9, 9, 0, 0, 0, 1, 2, 0, 0, 0, 0, 1, -1, 1, 7, 7, 7};
  sample_keyframes(cubic, 1, out);
  CHECK(out[0] == Approx(0.75f));
  // y: b0 = 2, v1 = -1: 2 * 0.125 * 2 + 0.5 * -1 = 0; z: v1 = 1: 0.5.
  CHECK(out[1] == Approx(0.0f).margin(1e-6));
  CHECK(out[2] == Approx(0.5f));
  sample_keyframes(cubic, 2, out);  // at a key: its value, not a tangent
  CHECK(out[1] == Approx(-1));
}

TEST_CASE("import of a 3-joint chain: skeleton, mesh, influences, normalization", "[asset]") {
  TempDir dir;
  const auto file = chain_rig().write(dir.path("chain.glb"));
  const Asset a = import_gltf(file);
  CHECK(a.skeleton.names == std::vector<std::string>{"hip", "knee", "foot"});
  CHECK(a.skeleton.parents == std::vector<int>{-1, 0, 1});
  CHECK(a.joint_nodes == std::vector<int>{0, 1, 2});
  CHECK(a.mesh.num_vertices() == 15);  // 3 joint triangles + 2 bone triangles
  CHECK(a.mesh.faces.size() == 5);
  CHECK(a.mesh.max_influences() == 2);
  CHECK(a.mesh.uvs.size() == 15);
  CHECK(a.mesh.normals.size() == 15);
  // Rest bbox: x in [-0.05, 0.05], y in [0, 2.05], z in [0, 0.02]: side 2.05, centre y 1.025.
  CHECK(a.normalization.scale == Approx(1 / 2.05f));
  CHECK(a.normalization.translation.y() == Approx(-1.025f / 2.05f));
  Vector3f lo = Vector3f::Constant(1e9f), hi = -lo;
  for (const auto& v : a.mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  CHECK((hi - lo).maxCoeff() == Approx(1));
  CHECK(near((hi + lo) / 2, Vector3f::Zero()));
  CHECK(near(a.skeleton.rest_positions()[2],
             Vector3f(0, 2, 0) / 2.05f + a.normalization.translation));
  REQUIRE(a.clips.size() == 1);
  CHECK(a.clips[0].name == "Bend");
  CHECK(a.clips[0].duration == Approx(1));
  CHECK(a.clips[0].frames(24) == 25);
  CHECK(find_clip(a, "Bend") == 0);
  CHECK(find_clip(a, "0") == 0);
  CHECK_THROWS_WITH(find_clip(a, "Run"), Contains("no animation 'Run' (clips: 0 'Bend')"));
}

TEST_CASE("a clip resampled to 24 fps gives hand-computed FK", "[asset]") {
  TempDir dir;
  const Asset a = import_gltf(chain_rig().write(dir.path("chain.gltf")), unnormalized());
  JointPositions exact;
  const Motion m = sample_clip(a, 0, 24, &exact);
  REQUIRE(m.frames == 25);
  const JointPositions p = joint_positions(a.skeleton, m);
  // t = 1: hip at (1, 0, 0), knee above it, the foot turned 90 deg about z: (1, 1, 0) + (-1, 0, 0).
  CHECK(near(p.at(24, 0), {1, 0, 0}));
  CHECK(near(p.at(24, 1), {1, 1, 0}));
  CHECK(near(p.at(24, 2), {0, 1, 0}));
  // t = 0.5 (frame 12): slerp 45 deg, hip at 0.5.
  const float c = std::cos(float(M_PI) / 4);
  CHECK(near(p.at(12, 2), {0.5f - c, 1 + c, 0}));
  for (size_t i = 0; i < p.xyz.size(); ++i) CHECK(p.xyz[i] == Approx(exact.xyz[i]).margin(1e-5));
  // The mesh follows: the foot's triangle centre moves with the foot.
  const auto v = skin_vertices(a.mesh, global_transforms(a.skeleton, m, 24));
  CHECK(near((v[9] + v[10]) / 2, {0, 1, 0}));  // vertices 9-11: the foot's triangle

  // Normalized: the same positions through the recorded transform.
  const Asset n = import_gltf(dir.path("chain.gltf"));
  const JointPositions pn = joint_positions(n.skeleton, sample_clip(n, 0, 24));
  const Eigen::Matrix4f M = n.normalization.matrix();
  for (int f : {0, 12, 24})
    for (int j = 0; j < 3; ++j)
      CHECK(near(pn.at(f, j), (M * Vector3f(p.at(f, j)).homogeneous()).head<3>()));
  // A front yaw of 90 degrees turns +x into -z.
  ImportOptions yaw;
  yaw.yaw_degrees = 90;
  const Asset y = import_gltf(dir.path("chain.gltf"), yaw);
  const JointPositions py = joint_positions(y.skeleton, sample_clip(y, 0, 24));
  CHECK(py.at(24, 0).z() < -0.2f);
}

TEST_CASE("joints under intermediate nodes collapse into the child's rest transform", "[asset]") {
  // hip -> offset (not a joint: +0.5 y, 90 deg about y) -> knee (+0.5 y) -> foot (+1 x local)
  auto b = make_rig({{"hip", -1},
                     {"offset", 0, {0, 0.5f, 0}, axis_angle(90, Vector3f::UnitY()), false},
                     {"knee", 1, {0, 0.5f, 0}},
                     {"foot", 2, {1, 0, 0}}});
  b.add_animation("Turn", {{0, "rotation", {0, 1}, [] {
                              auto v = xyzw(Quaternionf::Identity());
                              auto w = xyzw(axis_angle(90, Vector3f::UnitX()));
                              v.insert(v.end(), w.begin(), w.end());
                              return v;
                            }()}});
  TempDir dir;
  const Asset a = import_gltf(b.write(dir.path("mid.glb")), unnormalized());
  CHECK(a.skeleton.names == std::vector<std::string>{"hip", "knee", "foot"});
  CHECK(a.skeleton.parents == std::vector<int>{-1, 0, 1});
  CHECK(a.joint_nodes == std::vector<int>{0, 2, 3});
  const auto rest = a.skeleton.rest_positions();
  CHECK(near(rest[1], {0, 1, 0}));
  CHECK(near(rest[2], {0, 1, -1}));  // local +x turned 90 deg about y is -z
  JointPositions exact;
  const Motion m = sample_clip(a, 0, 10, &exact);
  const JointPositions p = joint_positions(a.skeleton, m);
  // t = 1: the hip turns 90 deg about x: (0, 1, 0) -> (0, 0, 1); (0, 1, -1) -> (0, 1, 1).
  CHECK(near(p.at(10, 1), {0, 0, 1}));
  CHECK(near(p.at(10, 2), {0, 1, 1}));
  for (size_t i = 0; i < p.xyz.size(); ++i) CHECK(p.xyz[i] == Approx(exact.xyz[i]).margin(1e-5));
}

TEST_CASE("skin joints in several trees get their common ancestor or an added root", "[asset]") {
  TempDir dir;
  // Two legs under a non-joint "Armature" node.
  const Asset a = import_gltf(make_rig({{"Armature", -1, {0, 1, 0}, Quaternionf::Identity(), false},
                                        {"left", 0, {-1, 0, 0}},
                                        {"right", 0, {1, 0, 0}}})
                                  .write(dir.path("armature.glb")),
                              unnormalized());
  CHECK(a.skeleton.names == std::vector<std::string>{"Armature", "left", "right"});
  CHECK(a.skeleton.parents == std::vector<int>{-1, 0, 0});
  CHECK(a.joint_nodes == std::vector<int>{0, 1, 2});
  // Two scene roots with nothing above them: an added "root" at the origin.
  const Asset b = import_gltf(
      make_rig({{"left", -1, {-1, 0, 0}}, {"right", -1, {1, 0, 0}}}).write(dir.path("forest.glb")),
      unnormalized());
  CHECK(b.skeleton.names == std::vector<std::string>{"root", "left", "right"});
  CHECK(b.joint_nodes == std::vector<int>{-1, 0, 1});
  CHECK(near(b.skeleton.rest_positions()[2], {1, 0, 0}));
}

namespace {

// The chain rig plus a second primitive (textured material) and an unskinned "hat" mesh under the
// foot; `external`: .gltf with the texture as an external JPEG, else a PNG in the buffer.
GltfBuilder textured_rig(const std::string& dir, bool external) {
  auto b = chain_rig();
  cv::Mat image(4, 8, CV_8UC3, cv::Scalar(255, 0, 0));  // BGR blue
  std::vector<unsigned char> png;
  cv::imencode(external ? ".jpg" : ".png", image, png);
  if (external) {
    std::ofstream(dir + "/tex.jpg", std::ios::binary)
        .write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
    b.doc["images"].push_back({{"uri", "tex.jpg"}});
  } else {
    b.doc["images"].push_back(
        {{"bufferView", b.add_view(png.data(), png.size())}, {"mimeType", "image/png"}});
  }
  b.doc["textures"].push_back({{"source", 0}});
  b.doc["materials"].push_back(
      {{"name", "red"}, {"pbrMetallicRoughness", {{"baseColorFactor", {1, 0, 0, 1}}}}});
  b.doc["materials"].push_back(
      {{"name", "skin"}, {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
  b.doc["meshes"][0]["primitives"][0]["material"] = 0;
  auto second = b.doc["meshes"][0]["primitives"][0];
  std::vector<float> colors;
  for (int v = 0; v < 15; ++v) colors.insert(colors.end(), {0.5f, 0.25f, 1, 1});
  b.doc["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] =
      b.add_floats(colors, "VEC4", false, 34962);
  second["material"] = 1;
  b.doc["meshes"][0]["primitives"].push_back(second);
  // The hat: one triangle 0.5 above the foot, in the foot node's space.
  const std::vector<float> hat = {-0.1f, 0.5f, 0, 0.1f, 0.5f, 0, 0, 0.6f, 0};
  json hat_prim = {{"material", 0}};
  hat_prim["attributes"]["POSITION"] = b.add_floats(hat, "VEC3", true, 34962);
  json hat_mesh = {{"name", "hat"}};
  hat_mesh["primitives"].push_back(hat_prim);
  b.doc["meshes"].push_back(hat_mesh);
  b.add_node({{"name", "hat"}, {"mesh", 1}}, 2);
  return b;
}

}  // namespace

TEST_CASE("primitives keep their materials, textures decode, unskinned parts ride their joint",
          "[asset]") {
  TempDir dir;
  for (bool external : {false, true}) {
    INFO("external texture: " << external);
    const auto file = textured_rig(dir.path(), external)
                          .write(dir.path(external ? "tex.gltf" : "tex.glb"), external);
    const Asset a = import_gltf(file, unnormalized());
    CHECK(a.mesh.num_vertices() == 15 + 15 + 3);
    REQUIRE(a.mesh.faces.size() == 11);
    CHECK(a.mesh.face_materials[0] == 0);
    CHECK(a.mesh.face_materials[5] == 1);
    CHECK(a.mesh.face_materials[10] == 0);
    REQUIRE(a.mesh.materials.size() == 3);  // red, skin, the default
    CHECK(a.mesh.materials[0].base_color == Eigen::Vector4f(1, 0, 0, 1));
    REQUIRE(a.mesh.materials[1].has_texture());
    CHECK(a.mesh.materials[1].texture.cols == 8);
    CHECK(a.mesh.materials[1].texture.type() == CV_8UC3);
    const cv::Vec3b pixel = a.mesh.materials[1].texture.at<cv::Vec3b>(0, 0);  // RGB: blue last
    CHECK(pixel[0] < 8);
    CHECK(pixel[2] > 247);
    CHECK(a.mesh.normals.empty());        // the hat has none
    REQUIRE(a.mesh.colors.size() == 33);  // COLOR_0 on the first primitive, white elsewhere
    CHECK(a.mesh.colors[0] == Eigen::Vector4f(0.5f, 0.25f, 1, 1));
    CHECK(a.mesh.colors[20] == Eigen::Vector4f::Ones());
    CHECK(near(a.mesh.vertices[32], {0, 2.6f, 0}));
    // The hat follows the foot: at t = 1 the foot is at (0, 1, 0), turned 90 deg about z.
    const Motion m = sample_clip(a, 0, 24);
    const auto v = skin_vertices(a.mesh, global_transforms(a.skeleton, m, 24));
    CHECK(near(v[32], {-0.6f, 1, 0}));
  }
}

TEST_CASE("cubic-spline and step channels sample per the spec after import", "[asset]") {
  auto b = make_rig({{"hip", -1}, {"knee", 0, {0, 1, 0}}});
  // Knee translation, CUBICSPLINE over [0, 2]: x from 0 to 1 with out-tangent 1 (see the formula
  // test: 0.75 at t = 1). Hip translation STEP: 0 until t = 2, then 3.
  b.add_animation("Spline", {{1,
                              "translation",
                              {0, 2},
                              {0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0},
                              "CUBICSPLINE"},
                             {0, "translation", {0, 2}, {0, 0, 0, 0, 0, 3}, "STEP"}});
  TempDir dir;
  const Asset a = import_gltf(b.write(dir.path("spline.glb")), unnormalized());
  JointPositions exact;
  const Motion m = sample_clip(a, 0, 2, &exact);  // frames at t = 0, 0.5, 1, 1.5, 2
  REQUIRE(m.frames == 5);
  CHECK(exact.at(2, 1).x() == Approx(0.75f));
  CHECK(exact.at(2, 1).y() == Approx(1.0f));
  CHECK(exact.at(3, 0).z() == 0);
  CHECK(exact.at(4, 0).z() == Approx(3));
  // A Motion keeps only root translation: the knee's animated translation is the one thing FK
  // of the motion cannot reproduce; the exact positions carry it.
  CHECK(joint_positions(a.skeleton, m).at(2, 1).x() == Approx(0).margin(1e-6));
}

TEST_CASE("import -> export -> import reproduces motion and mesh; the validator accepts it",
          "[asset]") {
  TempDir dir;
  struct Case {
    std::string name;
    GltfBuilder builder;
  };
  std::vector<Case> cases = {
      {"chain.glb", chain_rig()},
      {"mid.glb", make_rig({{"hip", -1},
                            {"offset", 0, {0, 0.5f, 0}, axis_angle(90, Vector3f::UnitY()), false},
                            {"knee", 1, {0, 0.5f, 0}},
                            {"foot", 2, {1, 0, 0}}})},
      {"armature.glb",
       make_rig({{"Armature", -1, {0, 1, 0}, axis_angle(30, Vector3f::UnitX()), false},
                 {"left", 0, {-1, 0, 0}},
                 {"right", 0, {1, 0, 0}}})},
      {"forest.glb", make_rig({{"left", -1, {-1, 0, 0}}, {"right", -1, {1, 0, 0}}})},
      {"tex.glb", textured_rig(dir.path(), false)},
      {"tex.gltf", textured_rig(dir.path(), true)},
  };
  // A joint given by a matrix, and an unused joint index with zero weight (both in real files).
  cases.push_back({"matrix.glb", chain_rig()});
  auto& mb = cases.back().builder;
  mb.doc["nodes"][1].erase("translation");
  mb.doc["nodes"][1]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 1, 0, 1};
  const int joints_view = mb.doc["accessors"][3]["bufferView"];
  mb.bin[size_t(mb.doc["bufferViews"][joints_view]["byteOffset"]) + 2] = 2;
  // A skinned mesh under another node (as in many real files) is moved to the root on export.
  cases[1].builder.doc["scenes"][0]["nodes"].erase(
      cases[1].builder.doc["scenes"][0]["nodes"].size() - 1);
  cases[1].builder.doc["nodes"][0]["children"].push_back(cases[1].builder.doc["nodes"].size() - 1);
  for (auto& c : cases) {
    INFO(c.name);
    const auto file = c.builder.write(dir.path(c.name), c.name == "tex.gltf");
    const Asset a = import_gltf(file);
    // A motion that exercises every joint: rotations about varying axes, a moving root.
    Motion m = Motion::rest(a.skeleton, 6, 24);
    for (int f = 0; f < m.frames; ++f) {
      for (int j = 0; j < m.joints; ++j)
        m.rotation(f, j) = a.skeleton.rest_local[j].rotation *
                           axis_angle(10.0f * f * (j + 1), Vector3f(1, j, 2 - j));
      m.root_translations[f] += Vector3f(0.01f * f, 0.02f * f, -0.01f * f);
    }
    const auto out = dir.path("out-" + c.name.substr(0, c.name.find('.')) + ".glb");
    export_glb(a, m, out);
    check_valid(out);
    const Asset b = import_gltf(out);
    CHECK(b.skeleton.names == a.skeleton.names);
    CHECK(b.skeleton.parents == a.skeleton.parents);
    CHECK(b.normalization.scale == Approx(a.normalization.scale).epsilon(1e-5));
    REQUIRE(b.mesh.num_vertices() == a.mesh.num_vertices());
    for (int v = 0; v < a.mesh.num_vertices(); ++v)
      CHECK(near(b.mesh.vertices[v], a.mesh.vertices[v]));
    CHECK(b.mesh.faces == a.mesh.faces);
    CHECK(b.mesh.face_materials == a.mesh.face_materials);
    CHECK(b.mesh.materials.size() == a.mesh.materials.size());
    REQUIRE(b.clips.size() == 1);
    CHECK(b.clips[0].name == "skelmo");
    const Motion back = sample_clip(b, find_clip(b, "skelmo"), 24);
    REQUIRE(back.frames == m.frames);
    const auto p0 = joint_positions(a.skeleton, m), p1 = joint_positions(b.skeleton, back);
    for (size_t i = 0; i < p0.xyz.size(); ++i) CHECK(p1.xyz[i] == Approx(p0.xyz[i]).margin(1e-5));
    for (int f = 0; f < m.frames; ++f) {
      const auto v0 = skin_vertices(a.mesh, global_transforms(a.skeleton, m, f));
      const auto v1 = skin_vertices(b.mesh, global_transforms(b.skeleton, back, f));
      for (size_t v = 0; v < v0.size(); ++v) CHECK(near(v0[v], v1[v]));
    }
  }
}

TEST_CASE("the sampled clip of a file exports, validates and samples back", "[asset]") {
  TempDir dir;
  const Asset a = import_gltf(chain_rig().write(dir.path("chain.glb")));
  const Motion m = sample_clip(a, 0, 24);
  GlbExportOptions keep;
  keep.clip_name = "again";
  keep.keep_clips = true;
  export_glb(a, m, dir.path("again.glb"), keep);
  check_valid(dir.path("again.glb"));
  const Asset b = import_gltf(dir.path("again.glb"));
  REQUIRE(b.clips.size() == 2);
  CHECK(b.clips[0].name == "again");
  CHECK(b.clips[1].name == "Bend");
  const auto p0 = joint_positions(a.skeleton, m);
  const auto p1 = joint_positions(b.skeleton, sample_clip(b, 0, 24));
  for (size_t i = 0; i < p0.xyz.size(); ++i) CHECK(p1.xyz[i] == Approx(p0.xyz[i]).margin(1e-5));
}

TEST_CASE("BVH export reproduces the FK positions", "[asset]") {
  TempDir dir;
  const Asset a = import_gltf(make_rig({{"hip", -1},
                                        {"spine", 0, {0, 1, 0}, axis_angle(30, Vector3f::UnitZ())},
                                        {"head", 1, {0, 1, 0}},
                                        {"arm", 1, {1, 0, 0}, axis_angle(-50, Vector3f::UnitY())},
                                        {"hand", 3, {0.5f, 0, 0}}})
                                  .write(dir.path("tree.glb")));
  Motion m = Motion::rest(a.skeleton, 4, 30);
  for (int f = 0; f < m.frames; ++f) {
    for (int j = 0; j < m.joints; ++j)
      m.rotation(f, j) =
          a.skeleton.rest_local[j].rotation * axis_angle(20.0f * f, Vector3f(j, 1, 1));
    m.root_translations[f] += Vector3f(0.1f * f, 0, 0);
  }
  write_bvh(dir.path("m.bvh"), a.skeleton, m, {100});
  const BvhClip clip = read_bvh_text(read_file(dir.path("m.bvh")), "m.bvh");
  REQUIRE(clip.names == a.skeleton.names);  // depth-first order: the importer's order
  CHECK(clip.parents == a.skeleton.parents);
  CHECK(clip.fps == Approx(30));
  const auto p = joint_positions(a.skeleton, m);
  for (int f = 0; f < m.frames; ++f)
    for (int j = 0; j < m.joints; ++j)
      CHECK(near(clip.positions.at(f, j) / 100, p.at(f, j), 1e-4f));
  CHECK_THROWS_AS(read_bvh_text("HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 9", "x.bvh"),
                  InputError);
}

TEST_CASE("joint positions JSON has the documented schema", "[asset]") {
  TempDir dir;
  const Asset a = import_gltf(chain_rig().write(dir.path("chain.glb")));
  JointPositions p;
  sample_clip(a, 0, 12, &p);
  write_joints_json(dir.path("j.json"), a.skeleton, p, 12, a.normalization);
  const json j = json::parse(read_file(dir.path("j.json")));
  CHECK(j["fps"] == 12);
  CHECK(j["joint_names"] == json({"hip", "knee", "foot"}));
  CHECK(j["parents"] == json({-1, 0, 1}));
  REQUIRE(j["frames"].size() == 13);
  CHECK(j["frames"][0].size() == 3);
  CHECK(j["frames"][12][2][1].get<float>() == Approx(p.at(12, 2).y()));
  CHECK(j["normalization"]["scale"].get<float>() == Approx(a.normalization.scale));
  CHECK(j["normalization"]["rotation"].size() == 3);
}

// ---- Bad input: one clear InputError naming the file and the element, never a crash. ----

TEST_CASE("bad input: a missing, empty, truncated or corrupt file", "[asset]") {
  TempDir dir;
  CHECK_THAT(import_error(dir.path("none.glb")), Contains("none.glb: cannot open file"));
  CHECK_THAT(import_error(dir.write("empty.glb", "")), Contains("empty.glb: empty file"));
  const auto bytes = chain_rig().glb();
  for (size_t cut : {size_t(10), size_t(30), bytes.size() / 2, bytes.size() - 8}) {
    INFO("cut at " << cut);
    std::ofstream(dir.path("cut.glb"), std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(cut));
    CHECK_THAT(import_error(dir.path("cut.glb")), Contains("cut.glb: "));
  }
  auto corrupt = bytes;
  for (size_t i = 20; i < 60; ++i) corrupt[i] = 'x';
  std::ofstream(dir.path("corrupt.glb"), std::ios::binary)
      .write(reinterpret_cast<const char*>(corrupt.data()), std::streamsize(corrupt.size()));
  CHECK_THAT(import_error(dir.path("corrupt.glb")), Contains("corrupt.glb: cannot read GLB"));
}

TEST_CASE("bad input: random byte damage gives an InputError or a valid asset, never a crash",
          "[asset]") {
  TempDir dir;
  const auto bytes = chain_rig().glb();
  std::mt19937 rng(7);
  int rejected = 0;
  for (int trial = 0; trial < 300; ++trial) {
    auto damaged = bytes;
    for (int k = 0; k < 1 + trial % 4; ++k)
      damaged[rng() % damaged.size()] = static_cast<unsigned char>(rng());
    std::ofstream(dir.path("d.glb"), std::ios::binary)
        .write(reinterpret_cast<const char*>(damaged.data()), std::streamsize(damaged.size()));
    try {
      const Asset a = import_gltf(dir.path("d.glb"));
      for (const auto& c : a.clips)
        if (c.duration > 0) sample_clip(a, c.index, 24);
    } catch (const InputError& e) {
      ++rejected;
      CHECK_THAT(e.what(), Contains("d.glb: "));
    }
  }
  CHECK(rejected > 0);
  auto b = textured_rig(dir.path(), false);
  b.doc["images"][0]["bufferView"] = 99;
  CHECK_THAT(import_error(b.write(dir.path("image.glb"))), Contains("image.glb: "));
  b = textured_rig(dir.path(), false);
  const int view = b.doc["images"][0]["bufferView"];
  b.bin[size_t(b.doc["bufferViews"][view]["byteOffset"]) + 1] = 'X';  // not a PNG any more
  CHECK_THAT(
      import_error(b.write(dir.path("png.glb"))),
      Contains("png.glb: material 1: image 0: cannot decode the image (PNG or JPEG expected)"));
}

TEST_CASE("bad input: a required extension SkelMo cannot decode", "[asset]") {
  TempDir dir;
  auto b = chain_rig();
  b.doc["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  b.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  CHECK_THAT(import_error(b.write(dir.path("draco.glb"))),
             Contains("draco.glb: requires extension KHR_draco_mesh_compression"));
}

TEST_CASE("bad input: JSON syntax errors", "[asset]") {
  TempDir dir;
  CHECK_THAT(import_error(dir.write("bad.gltf", "{\"asset\": {\"version\": \"2.0\"},")),
             Contains("bad.gltf: cannot read glTF JSON"));
  CHECK_THAT(import_error(dir.write("text.gltf", "hello")),
             Contains("text.gltf: cannot read glTF JSON"));
}

TEST_CASE("bad input: a missing external buffer", "[asset]") {
  TempDir dir;
  const auto file = chain_rig().write(dir.path("ext.gltf"), true);
  REQUIRE(import_gltf(file).skeleton.num_joints() == 3);
  std::filesystem::remove(dir.path("ext.bin"));
  CHECK_THAT(import_error(file), Contains("ext.gltf: cannot read glTF JSON"));
  CHECK_THAT(import_error(file), Contains("ext.bin"));
}

TEST_CASE("bad input: a .gltf reads files from its own folder only, never runs its uris",
          "[asset]") {
  TempDir dir;
  const auto rig = chain_rig();
  std::filesystem::create_directories(dir.path("asset/sub"));
  rig.write(dir.path("asset/ext.gltf"), true);
  std::filesystem::copy_file(dir.path("asset/ext.bin"), dir.path("asset/sub/ext.bin"));
  std::filesystem::rename(dir.path("asset/ext.bin"), dir.path("secret.bin"));
  const auto with_uri = [&](const std::string& name, const std::string& uri) {
    return dir.write("asset/" + name, rig.gltf_text(uri));
  };
  // A file below the asset's folder is its own.
  CHECK(import_gltf(with_uri("below.gltf", "sub/ext.bin")).skeleton.num_joints() == 3);
  // Outside it: a parent folder, percent-encoded or not, a link out.
  std::filesystem::create_symlink(dir.path("secret.bin"), dir.path("asset/link.bin"));
  for (const std::string uri : {"../secret.bin", "%2E%2E/secret.bin", "link.bin"}) {
    INFO(uri);
    CHECK_THAT(import_error(with_uri("out.gltf", uri)),
               Contains("out.gltf: cannot read glTF JSON") &&
                   Contains("outside the asset's folder") && Contains("refused"));
  }
  // An absolute path is looked up below the asset's folder, where it is not.
  CHECK_THAT(import_error(with_uri("abs.gltf", dir.path("secret.bin"))),
             Contains("abs.gltf: cannot read glTF JSON") && Contains("not found"));
  // Not a regular file: a folder, a FIFO (reading it would block).
  REQUIRE(mkfifo(dir.path("asset/fifo.bin").c_str(), 0600) == 0);
  for (const std::string uri : {"sub", "fifo.bin"}) {
    INFO(uri);
    CHECK_THAT(import_error(with_uri("special.gltf", uri)), Contains("not a regular file"));
  }
  // The uri is a name, not a shell word: nothing in it is expanded or run.
  const std::string ran = dir.path("ran");
  CHECK_FALSE(import_error(with_uri("shell.gltf", "$(touch " + ran + ")")).empty());
  CHECK_FALSE(std::filesystem::exists(ran));
  CHECK_THAT(import_error(with_uri("home.gltf", "~/secret.bin")), Contains("home.gltf"));
}

TEST_CASE("bad input: deeply nested JSON, an asset that is not a regular file", "[asset]") {
  TempDir dir;
  // 100,000 nested arrays in a node's extras overflowed tinygltf's recursion (SIGSEGV).
  auto deep = chain_rig();
  deep.doc["nodes"][0]["extras"] = nlohmann::json::array();
  std::string text = deep.gltf_text();
  const std::string nest = std::string(100000, '[') + std::string(100000, ']');
  text.replace(text.find("\"extras\":[]"), 11, "\"extras\":" + nest);
  CHECK_THAT(import_error(dir.write("deep.gltf", text)),
             Contains("deep.gltf: JSON nested deeper than the run.limits.json_depth limit of 64"));
  std::string glb = "glTF";  // the same JSON as a GLB's JSON chunk
  auto u32 = [&](uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
  while (text.size() % 4) text += ' ';
  u32(2);
  u32(uint32_t(20 + text.size()));
  u32(uint32_t(text.size()));
  u32(0x4E4F534A);  // JSON
  CHECK_THAT(import_error(dir.write("deep.glb", glb + text)),
             Contains("deep.glb: JSON nested deeper than the run.limits.json_depth limit of 64"));
  // Brackets inside strings do not count.
  auto quoted = chain_rig();
  quoted.doc["nodes"][0]["name"] = std::string(200, '[');
  CHECK(import_gltf(quoted.write(dir.path("quoted.glb"))).skeleton.num_joints() == 3);
  std::filesystem::create_directories(dir.path("folder.glb"));
  CHECK_THAT(import_error(dir.path("folder.glb")), Contains("folder.glb: not a regular file"));
}

TEST_CASE(
    "bad input: a glTF of another major version, node fields of the wrong length, "
    "attributes of a component type the spec does not allow",
    "[asset]") {
  TempDir dir;
  for (const char* version : {"1.0", "3.0"}) {
    auto b = chain_rig();
    b.doc["asset"]["version"] = version;
    CHECK_THAT(import_error(b.write(dir.path("v.glb"))),
               Contains("v.glb: asset.version is '" + std::string(version) + "'"));
  }
  auto minor = chain_rig();
  minor.doc["asset"]["version"] = "2.1";
  CHECK(import_gltf(minor.write(dir.path("minor.glb"))).skeleton.num_joints() == 3);
  // Vertex positions stored as unsigned bytes (glTF 2.0 allows only floats without
  // KHR_mesh_quantization) were read as numbers 0-255.
  auto bytes = chain_rig();
  const int position = bytes.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
  bytes.doc["accessors"][position]["componentType"] = 5121;
  CHECK_THAT(import_error(bytes.write(dir.path("u8.glb"))),
             Contains("POSITION (accessor " + std::to_string(position) +
                      "): componentType 5121 is not allowed (glTF 2.0: float)"));
  auto matrix = chain_rig();
  matrix.doc["nodes"][1]["matrix"] = std::vector<double>(15, 0.0);
  CHECK_THAT(import_error(matrix.write(dir.path("m.glb"))),
             Contains("matrix has 15 numbers; it must have 16"));
  auto translation = chain_rig();
  translation.doc["nodes"][1]["translation"] = {0.0, 1.0};
  CHECK_THAT(import_error(translation.write(dir.path("t.glb"))),
             Contains("translation has 2 numbers; it must have 3"));
}

TEST_CASE("bad input: accessor indices and counts out of range", "[asset]") {
  TempDir dir;
  auto b = chain_rig();
  b.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 99;
  CHECK_THAT(import_error(b.write(dir.path("index.glb"))),
             Contains("index.glb: mesh 0 primitive 0 POSITION: accessor 99 out of range"));
  b = chain_rig();
  b.doc["accessors"][0]["count"] = 1000;
  CHECK_THAT(import_error(b.write(dir.path("count.glb"))),
             Contains("count.glb: mesh 0 primitive 0 POSITION (accessor 0): 1000 elements from "
                      "byte 0 exceed bufferView 0"));
  b = chain_rig();
  b.doc["bufferViews"][0]["byteLength"] = 100000;
  CHECK_THAT(import_error(b.write(dir.path("view.glb"))), Contains("view.glb: "));
  b = chain_rig();
  b.doc["meshes"][0]["primitives"][0]["indices"] = 4;  // WEIGHTS_0's accessor: floats
  CHECK_THAT(import_error(b.write(dir.path("type.glb"))),
             Contains("indices (accessor 4): float components, expected integers"));
  b = chain_rig();
  const int idx = b.doc["meshes"][0]["primitives"][0]["indices"];
  const int view = b.doc["accessors"][idx]["bufferView"];
  const size_t at = b.doc["bufferViews"][view]["byteOffset"];
  b.bin[at] = 200;  // vertex index 200 of 15
  CHECK_THAT(
      import_error(b.write(dir.path("vertex.glb"))),
      Contains(
          "vertex.glb: mesh 0 primitive 0 indices: element 0 = 200 out of range (15 vertices)"));
  b = chain_rig();
  b.doc["skins"][0]["joints"].push_back(77);
  CHECK_THAT(import_error(b.write(dir.path("joint.glb"))),
             Contains("joint.glb: skin 0 joint 3: node 77 out of range"));
}

TEST_CASE("bad input: NaN and Inf values", "[asset]") {
  TempDir dir;
  auto b = chain_rig();
  const float nan = std::nanf("");
  std::memcpy(&b.bin[4 * 7], &nan, 4);  // POSITION element 2, y
  CHECK_THAT(
      import_error(b.write(dir.path("nan.glb"))),
      Contains(
          "nan.glb: mesh 0 primitive 0 POSITION (accessor 0): element 2 is not a finite number"));
  b = chain_rig();
  const int input = b.doc["animations"][0]["samplers"][0]["input"];
  const int view = b.doc["accessors"][input]["bufferView"];
  const float inf = INFINITY;
  std::memcpy(&b.bin[size_t(b.doc["bufferViews"][view]["byteOffset"]) + 4], &inf, 4);
  CHECK_THAT(import_error(b.write(dir.path("inf.glb"))),
             Contains("inf.glb: animation 'Bend' channel 0 input (accessor"));
}

TEST_CASE("bad input: a skin with no joints", "[asset]") {
  TempDir dir;
  auto b = chain_rig();
  b.doc["skins"][0]["joints"] = json::array();
  b.doc["skins"][0].erase("inverseBindMatrices");
  CHECK_THAT(import_error(b.write(dir.path("nojoints.glb"))),
             Contains("nojoints.glb: skin 0: no joints"));
}

TEST_CASE("bad input: joint cycles and nodes used twice", "[asset]") {
  TempDir dir;
  auto b = chain_rig();
  b.doc["nodes"][2]["children"] = {0};  // foot -> hip: hip -> knee -> foot -> hip
  b.doc["scenes"][0]["nodes"] = {3};
  CHECK_THAT(import_error(b.write(dir.path("cycle.glb"))),
             Contains("cycle.glb: skin 0 joint 0: parent cycle through node"));
  b = chain_rig();
  b.doc["nodes"][0]["children"].push_back(2);  // foot under knee and under hip
  CHECK_THAT(import_error(b.write(dir.path("twice.glb"))),
             Contains("twice.glb: node 2 is used twice (child of node 0 and node 1)"));
}

TEST_CASE("bad input: animation input and output counts disagree", "[asset]") {
  TempDir dir;
  auto b = chain_rig();
  const int output = b.doc["animations"][0]["samplers"][0]["output"];
  b.doc["accessors"][output]["count"] = 1;
  CHECK_THAT(import_error(b.write(dir.path("counts.glb"))),
             Contains("counts.glb: animation 'Bend' channel 0: 2 keyframe times but 1 rotation "
                      "values (LINEAR needs 2)"));
  b = chain_rig();
  b.doc["animations"][0]["samplers"][1]["interpolation"] = "CUBICSPLINE";
  CHECK_THAT(
      import_error(b.write(dir.path("cubic.glb"))),
      Contains("channel 1: 2 keyframe times but 2 translation values (CUBICSPLINE needs 6)"));
  b = chain_rig();
  b.doc["animations"][0]["channels"][1]["sampler"] = 5;
  CHECK_THAT(import_error(b.write(dir.path("sampler.glb"))),
             Contains("animation 'Bend' channel 1: sampler 5 out of range (2 samplers)"));
}

TEST_CASE("bad input: an asset with no skin is not a rig", "[asset]") {
  TempDir dir;
  auto b = chain_rig();
  b.doc.erase("skins");
  b.doc["nodes"][3].erase("skin");
  CHECK_THAT(import_error(b.write(dir.path("box.glb"))),
             Contains("box.glb: no skin (a plain node animation is not a rig)"));
}

TEST_CASE("bad input: more joints or vertices than the configured limits", "[asset]") {
  TempDir dir;
  const auto file = chain_rig().write(dir.path("chain.glb"));
  ImportOptions few;
  few.max_joints = 2;
  CHECK_THAT(import_error(file, few),
             Contains("chain.glb: skin 0: 3 joints, more than data.max_joints = 2"));
  ImportOptions small;
  small.max_vertices = 10;
  CHECK_THAT(import_error(file, small),
             Contains("chain.glb: mesh 0 primitive 0: 15 vertices so far, more than "
                      "data.max_vertices = 10"));
  Config config;
  config.data.max_joints = 7;
  CHECK(import_options(config.data).max_joints == 7);
}

TEST_CASE("bad input: a zero-length clip", "[asset]") {
  TempDir dir;
  auto b = make_rig({{"hip", -1}, {"knee", 0, {0, 1, 0}}});
  b.add_animation("Still", {{1, "translation", {0}, {0, 1, 0}}});
  const Asset a = import_gltf(b.write(dir.path("still.glb")));
  REQUIRE(a.clips.size() == 1);
  CHECK(a.clips[0].duration == 0);
  CHECK_THROWS_WITH(sample_clip(a, 0, 24),
                    Contains("still.glb: animation 'Still': zero-length clip"));
}

// ---- skelmo info ----

using skelmo::test::Run;
using skelmo::test::run_skelmo;

TEST_CASE("skelmo info describes an asset and writes a clip's joint positions", "[asset]") {
  TempDir dir;
  const auto file = chain_rig().write(dir.path("chain.glb"));
  const Run text = run_skelmo("info " + file);
  REQUIRE(text.code == 0);
  CHECK_THAT(text.out, Contains("joints: 3 (tree depth 2)"));
  CHECK_THAT(text.out, Contains("0 'Bend': 1 s, 2 keys, 25 frames at 24 fps"));
  CHECK_THAT(text.out, Contains("mesh: 15 vertices, 5 faces, up to 2 influences per vertex"));
  const Run j = run_skelmo("info " + file + " --json --set data.fps=10");
  REQUIRE(j.code == 0);
  const json info = json::parse(j.out);
  CHECK(info["joints"]["count"] == 3);
  CHECK(info["clips"][0]["frames"] == 11);
  CHECK(info["mesh"]["texture"] == false);
  const auto out = dir.path("joints.json");
  const Run w = run_skelmo("info " + file + " --anim Bend --fps 24 --joints-out " + out);
  REQUIRE(w.code == 0);
  const json positions = json::parse(read_file(out));
  CHECK(positions["frames"].size() == 25);
  CHECK(positions["joint_names"][2] == "foot");
  CHECK_THAT(w.out, Contains("reproduce the file's joint positions to "));
  const Run g = run_skelmo("info " + file + " --anim 0 --glb-out " + dir.path("re.glb") +
                           " --bvh-out " + dir.path("re.bvh"));
  REQUIRE(g.code == 0);
  check_valid(dir.path("re.glb"));
  CHECK(read_bvh_text(read_file(dir.path("re.bvh")), "re.bvh").positions.frames == 25);
}

TEST_CASE("skelmo info exits 2 with one line on bad assets and arguments", "[asset]") {
  TempDir dir;
  auto b = chain_rig();
  b.doc.erase("skins");
  b.doc["nodes"][3].erase("skin");
  for (const auto& args :
       {"info " + b.write(dir.path("box.glb")), "info " + dir.write("junk.glb", "glTF\x02junk"),
        "info " + chain_rig().write(dir.path("c.glb")) + " --anim Run",
        "info " + dir.path("c.glb") + " --set data.max_joints=2",
        "info " + dir.path("c.glb") + " --joints-out x.json"}) {
    INFO(args);
    const Run r = run_skelmo(args);
    CHECK(r.code == 2);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
}
