#include <torch/torch.h>  // before Catch: glog, which torch includes, defines CHECK too

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "fixtures.h"
#include "helpers.h"
#include "skelmo/core/config_io.h"
#include "skelmo/core/error.h"
#include "skelmo/data/build.h"
#include "skelmo/eval/aggregate.h"
#include "skelmo/eval/evaluate.h"
#include "skelmo/eval/metrics.h"
#include "skelmo/eval/rerig.h"
#include "skelmo/eval/truth_tracks.h"
#include "skelmo/fit/tracks.h"
#include "skelmo/fit/video_search.h"
#include "skelmo/render/blender.h"
#include "skelmo/render/framing.h"
#include "skelmo/render/rasterizer.h"
#include "skelmo/render/skinned.h"
#include "skelmo/render/video.h"
#include "skelmo/render/views.h"
#include "skelmo/zoo/character.h"

using namespace skelmo;
using namespace skelmo::eval;
using Catch::Matchers::Contains;
using skelmo::test::bend;
namespace fs = std::filesystem;

namespace {

JointPositions random_positions(int L, int J, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  JointPositions p;
  p.frames = L;
  p.joints = J;
  for (int i = 0; i < L * J * 3; ++i) p.xyz.push_back(u(rng));
  return p;
}

JointPositions shifted(JointPositions p, const Eigen::Vector3f& by) {
  for (int l = 0; l < p.frames; ++l)
    for (int j = 0; j < p.joints; ++j) p.at(l, j) += by;
  return p;
}

// A chain root -> a -> b with bones of length 0.2 and 0.3 along +Y.
Skeleton two_bones() {
  Skeleton s;
  s.names = {"root", "a", "b"};
  s.parents = {-1, 0, 1};
  s.rest_local.resize(3);
  s.rest_local[1].translation = {0, 0.2f, 0};
  s.rest_local[2].translation = {0, 0.3f, 0};
  return s;
}

// One joint's track [L, 1, 3] from a function of time in seconds.
template <class Fn>
JointPositions track(int L, float fps, Fn position) {
  JointPositions p;
  p.frames = L;
  p.joints = 1;
  p.xyz.resize(size_t(L) * 3);
  for (int l = 0; l < L; ++l) p.at(l, 0) = position(float(l) / fps);
  return p;
}

}  // namespace

TEST_CASE("MPJPE of positions shifted by a vector is its length", "[eval]") {
  const JointPositions truth = random_positions(5, 7, 1);
  CHECK(mpjpe(truth, truth) == 0.0);
  CHECK(mpjpe(shifted(truth, {0.3f, 0.4f, 0.0f}), truth) == Approx(0.5).epsilon(1e-5));
  // Padded joints do not count: only joint 2 is off, by 1, and it is masked out.
  JointPositions one_off = truth;
  for (int l = 0; l < truth.frames; ++l) one_off.at(l, 2) += Eigen::Vector3f(1, 0, 0);
  CHECK(mpjpe(one_off, truth) == Approx(1.0 / 7).epsilon(1e-5));
  CHECK(mpjpe(one_off, truth, {1, 1, 0, 1, 1, 1, 1}) == Approx(0.0).margin(1e-7));
  // Root-aligned: a shift of the whole body is no error, a joint off its place still is.
  CHECK(root_aligned_mpjpe(shifted(truth, {0.3f, 0.4f, 0.0f}), truth) == Approx(0).margin(1e-6));
  CHECK(root_aligned_mpjpe(one_off, truth) == Approx(1.0 / 7).epsilon(1e-5));
  CHECK_THROWS_WITH(root_aligned_mpjpe(truth, truth, 7), Contains("root 7 of 7 joints"));
  CHECK_THROWS_WITH(mpjpe(random_positions(5, 6, 2), truth),
                    Contains("predicted positions are [5, 6], true ones [5, 7]"));
  CHECK_THROWS_WITH(mpjpe(truth, truth, {1, 1}), Contains("joint mask has 2 entries"));
}

TEST_CASE("the heading error is the turn about the vertical between prediction and truth",
          "[eval]") {
  const JointPositions truth = random_positions(4, 9, 3);
  CHECK(heading_error_degrees(truth, truth) == Approx(0).margin(1e-4));
  // Turned about a vertical axis through another point, and moved.
  for (const double degrees : {30.0, -75.0, 150.0}) {
    const float a = float(degrees * M_PI / 180);
    JointPositions turned = truth;
    for (int l = 0; l < truth.frames; ++l)
      for (int j = 0; j < truth.joints; ++j) {
        const Eigen::Vector3f p = truth.at(l, j) - Eigen::Vector3f(0.5f, 0, -0.2f);
        turned.at(l, j) = Eigen::Vector3f(p.x() * std::cos(a) + p.z() * std::sin(a), p.y(),
                                          p.z() * std::cos(a) - p.x() * std::sin(a)) +
                          Eigen::Vector3f(1, 0.1f, 2);
      }
    CHECK(heading_error_degrees(turned, truth) == Approx(std::abs(degrees)).margin(1e-3));
    CHECK(heading_error_degrees(truth, turned) == Approx(std::abs(degrees)).margin(1e-3));
  }
  CHECK_THROWS_WITH(heading_error_degrees(random_positions(4, 8, 2), truth),
                    Contains("heading_error_degrees"));
}

TEST_CASE("Chamfer distance of translated point sets is the translation", "[eval]") {
  CHECK(chamfer({{0, 0, 0}}, {{0, 0.25f, 0}}) == Approx(0.25));
  // A regular grid (spacing 0.1) and a copy shifted by 0.03 < 0.05 along x: every nearest
  // neighbour is the shifted copy of the point itself.
  Points grid, moved;
  for (int x = 0; x < 6; ++x)
    for (int y = 0; y < 5; ++y)
      for (int z = 0; z < 4; ++z) {
        grid.emplace_back(0.1f * x, 0.1f * y, 0.1f * z);
        moved.push_back(grid.back() + Eigen::Vector3f(0.03f, 0, 0));
      }
  CHECK(chamfer(grid, grid) == 0.0);
  CHECK(chamfer(grid, moved) == Approx(0.03).epsilon(1e-4));
  // Both directions are averaged: B = A plus one far point adds only to B's direction.
  Points extra = grid;
  extra.emplace_back(10.0f, 0, 0);
  const double far = (Eigen::Vector3f(10.0f, 0, 0) - Eigen::Vector3f(0.5f, 0, 0)).norm();
  CHECK(chamfer(grid, extra) == Approx(0.5 * far / double(extra.size())).epsilon(1e-5));
  CHECK_THROWS_WITH(chamfer({}, grid), Contains("both must be non-empty"));
}

TEST_CASE("the k-d tree finds the same nearest neighbours as brute force", "[eval]") {
  std::mt19937_64 rng(5);
  std::normal_distribution<float> n(0.0f, 1.0f);
  Points a, b;
  for (int i = 0; i < 700; ++i) a.emplace_back(n(rng), n(rng), 0.1f * n(rng));
  for (int i = 0; i < 500; ++i) b.emplace_back(n(rng) + 0.2f, n(rng), n(rng));
  auto one_way = [](const Points& from, const Points& to) {
    double sum = 0;
    for (const auto& p : from) {
      float best = 1e30f;
      for (const auto& q : to) best = std::min(best, (p - q).squaredNorm());
      sum += std::sqrt(double(best));
    }
    return sum / double(from.size());
  };
  CHECK(chamfer(a, b) == Approx(0.5 * (one_way(a, b) + one_way(b, a))).epsilon(1e-6));
}

TEST_CASE("surface samples are area-weighted, seeded, and give CD 0 for identical motions",
          "[eval]") {
  // Two triangles, the second with three times the area of the first.
  const Points vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {3, 0, 1}, {0, 1, 1}, {0, 0, 1}};
  const std::vector<Eigen::Vector3i> faces = {{0, 1, 2}, {5, 3, 4}};
  const SurfaceSamples s = sample_surface(vertices, faces, 4000, 3);
  const double second = double(std::count(s.faces.begin(), s.faces.end(), 1)) / 4000;
  CHECK(second == Approx(0.75).margin(0.03));
  for (const Eigen::Vector2f& b : s.barycentrics) {
    REQUIRE(b.minCoeff() >= 0.0f);
    REQUIRE(b.sum() <= 1.0f);
  }
  CHECK(sample_surface(vertices, faces, 50, 3).barycentrics ==
        sample_surface(vertices, faces, 50, 3).barycentrics);
  CHECK_THROWS_WITH(sample_surface(vertices, {{0, 1, 9}}, 10), Contains("indexes vertex 9 of 6"));
  CHECK_THROWS_WITH(sample_surface(vertices, {{0, 0, 1}}, 10), Contains("no area"));

  const zoo::Character worm = zoo::worm(3, 600);
  const Motion m = bend(worm.skeleton, 4);
  CHECK(surface_chamfer(worm.mesh, worm.skeleton, m, m, 256) == 0.0);
  // The whole motion moved by 0.02: no point is farther than that from its moved copy.
  Motion moved = m;
  for (auto& t : moved.root_translations) t += Eigen::Vector3f(0, 0, 0.02f);
  const double cd = surface_chamfer(worm.mesh, worm.skeleton, moved, m, 256);
  CHECK(cd > 0.002);
  CHECK(cd <= 0.02 + 1e-6);
}

TEST_CASE("vertex MSE is the mean squared offset; vertex CD ignores correspondence", "[eval]") {
  const zoo::Character worm = zoo::worm(3, 300);
  const PointSequence truth = skinned_vertices(worm.mesh, worm.skeleton, bend(worm.skeleton, 3));
  REQUIRE(truth.size() == 3);
  REQUIRE(truth[0].size() == worm.mesh.bind_vertices.size());
  PointSequence moved = truth, reversed = truth;
  for (auto& frame : moved)
    for (auto& v : frame) v += Eigen::Vector3f(0.1f, 0.2f, 0.2f);
  for (auto& frame : reversed) std::reverse(frame.begin(), frame.end());
  CHECK(vertex_mse(truth, truth) == 0.0);
  CHECK(vertex_mse(moved, truth) == Approx(0.09).epsilon(1e-4));  // squared: 0.3^2
  CHECK(vertex_mse(reversed, truth) > 0.01);
  CHECK(vertex_chamfer(reversed, truth) == 0.0);
  CHECK(vertex_chamfer(moved, truth) > 0.0);
  CHECK_THROWS_WITH(vertex_mse({truth[0]}, truth), Contains("1 frames, true one 3"));
}

TEST_CASE("bone-length error of a scaled skeleton is the scale's share of its bones", "[eval]") {
  const Skeleton s = two_bones();
  const Points rest = s.rest_positions();
  JointPositions p;
  p.frames = 2;
  p.joints = 3;
  for (int l = 0; l < 2; ++l)
    for (const auto& r : rest)
      for (int c = 0; c < 3; ++c) p.xyz.push_back(1.5f * r[c] + 0.1f * l);
  CHECK(bone_length_error(p, s) == Approx(0.5 * (0.2 + 0.3) / 2).epsilon(1e-5));
  CHECK(bone_length_error(shifted(p, {1, 2, 3}), s) == Approx(0.125).epsilon(1e-5));
  p.joints = 2;
  CHECK_THROWS_WITH(bone_length_error(p, s), Contains("positions have 2 joints, the skeleton 3"));
}

TEST_CASE("acceleration jitter is 0 at constant velocity and |x''| on a parabola", "[eval]") {
  const float fps = 24;
  const JointPositions line =
      track(20, fps, [](float t) { return Eigen::Vector3f(0.5f * t, -0.2f * t, 0.1f); });
  CHECK(acceleration_jitter(line, fps) == Approx(0.0).margin(1e-3));
  // x(t) = c t^2 with |c| = 0.5: x'' = 2c, |x''| = 1 unit/s^2 on every frame.
  const JointPositions parabola =
      track(20, fps, [](float t) { return Eigen::Vector3f(0.3f * t * t, 0.0f, 0.4f * t * t); });
  CHECK(acceleration_jitter(parabola, fps) == Approx(1.0).epsilon(1e-2));
  CHECK(acceleration_jitter(track(2, fps, [](float t) { return Eigen::Vector3f(t, 0, 0); }), fps) ==
        0.0);
}

TEST_CASE("foot sliding is 0 for a planted foot and the horizontal speed of a sliding one",
          "[eval]") {
  const float fps = 24;
  const int L = 10;
  // Joint 0 is planted, joint 1 slides at 0.5 units/s in x-z and bobs vertically (not counted).
  JointPositions p;
  p.frames = L;
  p.joints = 2;
  for (int l = 0; l < L; ++l) {
    const float t = float(l) / fps;
    for (float x : {0.2f, 0.0f, 0.0f}) p.xyz.push_back(x);
    for (float x : {0.3f * t, 0.05f * std::sin(9.0f * t), 0.4f * t}) p.xyz.push_back(x);
  }
  const std::vector<uint8_t> planted(L * 2, 1);
  CHECK(foot_sliding(p, {0}, std::vector<uint8_t>(L, 1), fps) == Approx(0.0).margin(1e-6));
  CHECK(foot_sliding(p, {1}, std::vector<uint8_t>(L, 1), fps) == Approx(0.5).epsilon(1e-4));
  CHECK(foot_sliding(p, {0, 1}, planted, fps) == Approx(0.25).epsilon(1e-4));
  // Off-ground frames do not count: the foot flies fast on frames 3-6 where it is not in contact.
  JointPositions flying = p;
  std::vector<uint8_t> contact(L, 1);
  for (int l = 3; l <= 6; ++l) {
    flying.at(l, 1) += Eigen::Vector3f(float(l), 0, 0);
    contact[l] = 0;
  }
  CHECK(foot_sliding(flying, {1}, contact, fps) == Approx(0.5).epsilon(1e-4));
  CHECK(foot_sliding(p, {1}, std::vector<uint8_t>(L, 0), fps) == 0.0);
  CHECK_THROWS_WITH(foot_sliding(p, {1}, planted, fps), Contains("20 contact flags for 10 frames"));
  CHECK_THROWS_WITH(foot_sliding(p, {4}, std::vector<uint8_t>(L, 1), fps),
                    Contains("foot joint 4 is not one of the 2 joints"));
}

TEST_CASE("reprojection error is 0 for identical joints and f d / z for a sideways offset",
          "[eval]") {
  const render::Camera camera = render::front_camera(128);  // at (0, 0, 2) looking at the origin
  JointPositions at_origin;
  at_origin.frames = 3;
  at_origin.joints = 2;
  at_origin.xyz.assign(3 * 2 * 3, 0.0f);
  CHECK(reprojection_error(at_origin, at_origin, {camera}) == 0.0);
  const JointPositions side = shifted(at_origin, {0.1f, 0, 0});
  CHECK(reprojection_error(side, at_origin, {camera}) == Approx(camera.fx * 0.1 / 2).epsilon(1e-4));
  CHECK(reprojection_error(side, at_origin, {camera, camera, camera}) ==
        Approx(camera.fx * 0.05).epsilon(1e-4));
  CHECK_THROWS_WITH(reprojection_error(side, at_origin, {camera, camera}),
                    Contains("2 cameras for 3 frames"));
}

TEST_CASE("aggregate reports mean, std and count per category and overall, best and mean of k",
          "[eval]") {
  const Summary s = summarize({1, 2, 3, 4});
  CHECK(s.mean == 2.5);
  CHECK(s.std == Approx(std::sqrt(1.25)));
  CHECK(s.count == 4);
  Aggregate a;
  a.add("quadruped", "mpjpe", {0.2, 0.4});  // best 0.2, mean 0.3
  a.add("quadruped", "mpjpe", {0.1, 0.1});  // best 0.1, mean 0.1
  a.add("bird", "mpjpe", {0.6});
  const nlohmann::json j = a.to_json();
  const auto& q = j["categories"]["quadruped"]["mpjpe"];
  CHECK(q["best_of_k"]["mean"].get<double>() == Approx(0.15));
  CHECK(q["mean_of_k"]["mean"].get<double>() == Approx(0.2));
  CHECK(q["mean_of_k"]["std"].get<double>() == Approx(0.1));
  CHECK(q["best_of_k"]["count"].get<int>() == 2);
  CHECK(j["overall"]["mpjpe"]["best_of_k"]["mean"].get<double>() == Approx(0.3));
  CHECK(j["overall"]["mpjpe"]["mean_of_k"]["count"].get<int>() == 3);
  CHECK_THROWS_WITH(a.add("bird", "cd", {}), Contains("bird cd: a case needs at least one sample"));
  CHECK_THROWS_WITH(a.add("bird", "cd", {std::nan("")}), Contains("is not finite"));
}

TEST_CASE("evaluate on imported characters: the test species' windows, the rest pose scored",
          "[eval]") {
  test::TempDir dir;
  test::write_import(dir, {{"adder", "adder"}, {"boa", "boa"}});
  Config config = load_config({"configs/ci.yaml"}, {"eval.chamfer_points=256"}).config;
  config.data.max_joints = 64;
  config.eval.source = EvalSource::real;
  config.eval.real_root = dir.path("import");
  config.data.real_test_species = {"boa"};
  config.data.real_test_fraction = 0;
  const auto cases = eval_cases(config, Split::test, 100);
  REQUIRE(!cases.empty());
  for (const auto& info : cases) CHECK(info.species == "boa");
  EvalOptions options;
  options.methods = {"static"};
  options.frames = 8;
  options.video_size = 64;
  const auto results = evaluate(config, options, dir.path("eval"));
  REQUIRE(results["cases"].size() == cases.size());
  CHECK(results["cases"][0]["species"] == "boa");
  CHECK(results["cases"][0]["family"] == "0ad-snakelike");
  CHECK(results["methods"]["static"]["by_split"]["overall"]["mpjpe"]["mean_of_k"]["mean"]
            .get<double>() > 0);
  config.eval.real_root = dir.path("none");
  CHECK_THROWS_WITH(evaluate(config, options, dir.path("eval2")), Contains("no index.json"));
}

TEST_CASE("evaluate: a fixed seeded list of test cases, the baselines scored, results files",
          "[eval]") {
  const Config config =
      load_config({"configs/ci.yaml"}, {"eval.limit=2", "eval.chamfer_points=256"}).config;
  const auto cases = eval_cases(config, Split::test, 2);
  REQUIRE(cases.size() == 2);
  CHECK(eval_cases(config, Split::test, 2)[1].id == cases[1].id);
  for (const auto& info : cases) CHECK(info.split == Split::test);
  int64_t tests = 0;  // the list is the test split of the dataset's zoo plan
  for (const auto& info : data::zoo_plan(config, config.data.zoo_count))
    tests += info.split == Split::test;
  CHECK(int64_t(eval_cases(config, Split::test, 1000000).size()) == tests);

  EvalOptions options;
  options.methods = {"static", "optimize", "search"};
  options.frames = 8;
  options.video_size = 64;
  options.optimize_iterations = 5;
  test::TempDir dir;
  const nlohmann::json r = evaluate(config, options, dir.path("out"));
  REQUIRE(r["cases"].size() == 2);
  // The static baseline's MPJPE, by hand: the rest pose against the case's true motion.
  const auto draw = data::draw_zoo(cases[0], 8, float(config.data.fps));
  const Skeleton& skeleton = draw.character.skeleton;
  const JointPositions rest = joint_positions(skeleton, Motion::rest(skeleton, 8, 24)),
                       truth = joint_positions(skeleton, draw.motion);
  const double by_hand = mpjpe(rest, truth);
  CHECK(r["cases"][0]["id"] == cases[0].id);
  CHECK(r["cases"][0]["metrics"]["static"]["mpjpe"][0].get<double>() ==
        Approx(by_hand).epsilon(1e-5));
  CHECK(r["cases"][0]["metrics"]["static"]["jitter"][0].get<double>() == Approx(0.0).margin(1e-6));
  CHECK(r["methods"]["optimize"]["by_split"]["overall"]["mpjpe"]["mean_of_k"]["count"] == 2);
  CHECK(r["methods"]["search"]["by_split"]["overall"]["mpjpe"]["mean_of_k"]["count"] == 2);
  CHECK(fs::exists(dir.path("out/results.json")));
  CHECK(fs::exists(dir.path("out/contact.png")));
  CHECK(r["protocol"]["renderer"] == "skelmo");
  CHECK_THAT(test::read_file(dir.path("out/results.md")), Contains("| static |"));

  // The first model window (data.frames frames): what the trainer's validation sees of a clip.
  Config short_window = config;
  short_window.data.frames = 3;
  options.methods = {"static"};
  const nlohmann::json w = evaluate(short_window, options, dir.path("window"));
  const auto first3 = [](JointPositions p) {
    p.frames = 3;
    p.xyz.resize(size_t(3 * p.joints * 3));
    return p;
  };
  const double first_window = w["cases"][0]["metrics"]["static"]["mpjpe_first_window"][0];
  CHECK(first_window == Approx(mpjpe(first3(rest), first3(truth))).epsilon(1e-5));
  CHECK(first_window != Approx(by_hand).epsilon(1e-3));

  options.methods = {"bogus"};
  CHECK_THROWS_WITH(evaluate(config, options, dir.path("x")), Contains("'bogus' is not a method"));
  options.methods = {"model"};
  CHECK_THROWS_WITH(evaluate(config, options, dir.path("x")), Contains("needs --run"));
  options.methods = {"static"};
  options.truth_tracks = TruthTracks::joints;  // replaces the model's tracks: needs the model
  CHECK_THROWS_WITH(evaluate(config, options, dir.path("x")),
                    Contains("needs the model method and data.clip_tracks=true"));
  CHECK_FALSE(fs::exists(dir.path("x")));
}

TEST_CASE("evaluate --renderer blender: Blender's frames, the same truth, the camera recorded",
          "[eval][blender]") {
  if (!render::blender_installed()) {
    WARN("blender or xvfb-run not installed (scripts/setup.sh --bench): skipped");
    return;
  }
  const Config config =
      load_config({"configs/ci.yaml"}, {"eval.limit=1", "eval.chamfer_points=256"}).config;
  EvalOptions options;
  options.methods = {"static", "search"};
  options.frames = 4;
  options.video_size = 64;
  test::TempDir dir;
  const nlohmann::json ours = evaluate(config, options, dir.path("ours"));
  options.renderer = Renderer::blender;
  const nlohmann::json r = evaluate(config, options, dir.path("blender"));
  CHECK(r["protocol"]["renderer"] == "blender");
  const auto& camera = r["cases"][0]["camera"];
  CHECK(camera["renderer"] == "blender");
  const double distance = camera["eye"][2], fov = camera["fov_y_degrees"];
  CHECK((distance >= 1.5 && distance <= 4));
  CHECK((fov >= 2 * std::atan(18.0 / 85) * 180 / M_PI - 1e-3 &&
         fov <= 2 * std::atan(18.0 / 35) * 180 / M_PI + 1e-3));
  // The truth does not depend on the renderer; what the search sees of the video does.
  CHECK(r["cases"][0]["metrics"]["static"]["mpjpe"][0].get<double>() ==
        Approx(ours["cases"][0]["metrics"]["static"]["mpjpe"][0].get<double>()).epsilon(1e-9));
  CHECK(r["cases"][0]["metrics"]["search"]["mpjpe"][0].get<double>() !=
        Approx(ours["cases"][0]["metrics"]["search"]["mpjpe"][0].get<double>()).epsilon(1e-6));
  CHECK(fs::exists(dir.path("blender/contact.png")));
  // Blender's working files are gone.
  for (const auto& entry : fs::directory_iterator(dir.path("blender")))
    CHECK(entry.path().filename().string().rfind("blender-", 0) != 0);
}

TEST_CASE("truth tracks start at the framed rest places and move with the chosen positions",
          "[eval]") {
  // Three joints seen from 2 m (z up to the camera: +Z) in a 64 px frame, tracks at 32 px.
  const std::vector<float> rest = {0, 0, 0, 0.2f, 0, 0, 0, 0.3f, 0.1f};
  const std::vector<Eigen::Vector3f> joints = {{0, 0, 0}, {0.2f, 0, 0}, {0, 0.3f, 0.1f}};
  const Eigen::Vector3f centre = (joints[0] + joints[1] + joints[2]) / 3;
  const float h = 0.5f;  // radians, the yaw of frame 2
  const auto turned = [&](const Eigen::Vector3f& p) -> Eigen::Vector3f {
    const Eigen::Vector3f d = p - centre;
    return centre + Eigen::Vector3f(std::cos(h) * d.x() + std::sin(h) * d.z(), d.y(),
                                    -std::sin(h) * d.x() + std::cos(h) * d.z());
  };
  render::Video video;
  const auto camera = render::Camera::look_at({0, 0, 2}, {0, 0, 0}, {0, 1, 0}, 50, 64, 64);
  video.cameras.assign(4, camera);
  video.joints.frames = 4;
  video.joints.joints = 3;
  const Eigen::Vector3f step(0.1f, 0.05f, 0);
  for (int l = 0; l < 4; ++l)
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector3f p = joints[size_t(j)];
      if (l == 1) p += step;                      // moved
      if (l == 2) p = turned(p) + step;           // turned and moved
      if (l == 3) p += Eigen::Vector3f(5, 0, 0);  // out of the frame
      for (int k = 0; k < 3; ++k) video.joints.xyz.push_back(p[k]);
    }
  constexpr int S = 32;
  const auto start = fit::joint_grid_place(torch::tensor(rest).view({1, 3, 3}),
                                           torch::ones({1, 3}, torch::kBool), S)[0];
  // The expected track of joint j at frame l for positions p(l, j): start + projected move.
  const auto expected = [&](const auto& p, int l, int j) {
    const Eigen::Vector2f moved = (camera.project(p(l, j)) - camera.project(p(0, j))) * (S / 64.0f);
    return Eigen::Vector2f(start[j][0].item<float>() + moved.y(),
                           start[j][1].item<float>() + moved.x());
  };
  const auto check = [&](TruthTracks mode, const auto& p, int frames) {
    const auto tracks =
        fit::projected_tracks(video.cameras, truth_positions(video.joints, rest, mode), rest, S);
    REQUIRE(tracks.sizes() == torch::IntArrayRef({4, 3, 3}));
    const std::vector<float> t(tracks.data_ptr<float>(), tracks.data_ptr<float>() + 36);
    for (int l = 0; l < frames; ++l)
      for (int j = 0; j < 3; ++j) {
        const Eigen::Vector2f e = expected(p, l, j);
        const float* v = &t[size_t((l * 3 + j) * 3)];
        CHECK(v[0] == Approx(e.x()).margin(1e-4));
        CHECK(v[1] == Approx(e.y()).margin(1e-4));
        CHECK(v[2] == 1.0f);
      }
    return t;
  };
  const auto truth = [&](int l, int j) -> Eigen::Vector3f { return video.joints.at(l, j); };
  const auto t = check(TruthTracks::joints, truth, 3);
  for (int j = 0; j < 3; ++j) CHECK(t[size_t((9 + j) * 3 + 2)] == 0.0f);  // frame 3: not held
  CHECK(t[size_t(1 * 9 + 1)] > t[1] + 1);  // frame 1 moved right, columns grew
  // The truth is rigid in frames 0-2, so the rigid fit follows it exactly.
  check(TruthTracks::rigid, truth, 3);
  // Moved only: frame 2 is the rest moved with the truth's centroid, not turned.
  check(
      TruthTracks::travel,
      [&](int l, int j) -> Eigen::Vector3f {
        return l == 0 ? joints[size_t(j)] : Eigen::Vector3f(joints[size_t(j)] + step);
      },
      3);
  // Turned only: frame 1 (no turn) stays at the start, frame 2 turned about frame 0's centroid.
  check(
      TruthTracks::turn,
      [&](int l, int j) -> Eigen::Vector3f {
        return l == 2 ? turned(joints[size_t(j)]) : joints[size_t(j)];
      },
      3);
  CHECK(std::string(to_string(TruthTracks::rigid)) == "rigid");
}

TEST_CASE("a sparser rig of a mesh skins its rest pose to the same vertices", "[eval]") {
  const zoo::Character c = zoo::make_character(zoo::Family::humanoid, 0);
  const Rig rig = sparser_rig(c.skeleton, c.mesh);
  const int J = c.skeleton.num_joints(), K = rig.skeleton.num_joints();
  CHECK(K < J);
  CHECK(K > J / 3);
  REQUIRE(rig.mesh.inverse_bind.size() == size_t(K));
  for (int joint : rig.mesh.influence_joints) CHECK((joint >= 0 && joint < K));
  const auto rest = [](const Skeleton& s, const SkinnedMesh& m) {
    return skinned_vertices(m, s, Motion::rest(s, 1, 24))[0];
  };
  const Points a = rest(c.skeleton, c.mesh), b = rest(rig.skeleton, rig.mesh);
  REQUIRE(a.size() == b.size());
  double worst = 0;
  for (size_t v = 0; v < a.size(); ++v) worst = std::max(worst, double((a[v] - b[v]).norm()));
  CHECK(worst < 1e-4);
  // The kept joints are where they were: every name of the sparser rig is an original joint's.
  const JointPositions p = joint_positions(c.skeleton, Motion::rest(c.skeleton, 1, 24));
  const JointPositions q = joint_positions(rig.skeleton, Motion::rest(rig.skeleton, 1, 24));
  for (int k = 0; k < K; ++k) {
    const auto it =
        std::find(c.skeleton.names.begin(), c.skeleton.names.end(), rig.skeleton.names[k]);
    REQUIRE(it != c.skeleton.names.end());
    CHECK((q.at(0, k) - p.at(0, int(it - c.skeleton.names.begin()))).norm() < 1e-5f);
  }
  // A chain of two bones keeps its root and its end: nothing to remove but the middle joint.
  const zoo::Character worm = zoo::worm(3, 200);
  CHECK(sparser_rig(worm.skeleton, worm.mesh).skeleton.num_joints() == 2);
}
