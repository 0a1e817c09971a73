// Fitting a character to a video without learning (skelmo/fit): the foreground, point tracks and
// their heading, the per-case optimization, the root search and the video costs.
#include <torch/torch.h>  // before Catch: glog, which torch includes, defines CHECK too
#include <catch2/catch.hpp>

#include <cmath>

#include "fixtures.h"
#include "skelmo/asset/gltf_build.h"
#include "skelmo/core/error.h"
#include "skelmo/eval/metrics.h"
#include "skelmo/fit/foreground.h"
#include "skelmo/fit/optimize.h"
#include "skelmo/fit/rig.h"
#include "skelmo/fit/root_search.h"
#include "skelmo/fit/tracks.h"
#include "skelmo/fit/video_search.h"
#include "skelmo/render/framing.h"
#include "skelmo/render/rasterizer.h"
#include "skelmo/render/skinned.h"
#include "skelmo/render/video.h"
#include "skelmo/render/views.h"
#include "skelmo/zoo/character.h"
#include "skelmo/zoo/motion.h"

using namespace skelmo;
using namespace skelmo::fit;
using namespace skelmo::render;
using namespace skelmo::test;
using Catch::Matchers::Contains;
using skelmo::eval::mpjpe;

TEST_CASE("the optimization baseline recovers a bending chain from its video", "[fit]") {
  const zoo::Character worm = zoo::worm(3, 800);
  const Motion truth = bend(worm.skeleton, 8);
  render::VideoOptions vo;
  vo.size = 192;  // at 96 px a pixel is 2 cm of the 1 m chain: depth is then barely seen
  const render::Video video = render::render_video(worm.mesh, worm.skeleton, truth, vo);
  OptimizeOptions o;
  o.iterations = 200;
  const OptimizeResult r =
      optimize_motion(worm.skeleton, worm.mesh, video.cameras, video.frames, video.fps, o);
  const double fitted = mpjpe(r.positions, video.joints);
  const double still =
      mpjpe(joint_positions(worm.skeleton, Motion::rest(worm.skeleton, 8, 24)), video.joints);
  INFO("MPJPE fitted " << fitted << ", rest " << still << ", " << r.seconds << " s, silhouette "
                       << r.silhouette << " coverage " << r.coverage << " flow " << r.flow);
  CHECK(fitted < 0.05);
  CHECK(fitted < 0.3 * still);
  CHECK(r.motion.frames == 8);
  CHECK(r.seconds > 0);
}

TEST_CASE("the root search finds a fish turning side-on and travelling, whatever the seed",
          "[fit]") {
  // The rest fish (end-on to the front camera) turned about the vertical by 0 -> 80 degrees and
  // moved sideways by 0.2 over 12 frames: the turn a gradient fit from the rest pose may take to
  // either side.
  const zoo::Character fish = zoo::make_character(zoo::Family::fish, 3);
  constexpr int L = 12;
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  for (const Eigen::Vector3f& p : fish.skeleton.rest_positions()) centre += p;
  centre /= float(fish.skeleton.num_joints());
  Motion truth = Motion::rest(fish.skeleton, L, 24);
  for (int l = 0; l < L; ++l) {
    const float s = float(l) / float(L - 1);
    const Eigen::Quaternionf turn(Eigen::AngleAxisf(1.4f * s, Eigen::Vector3f::UnitY()));
    truth.rotation(l, 0) = turn * truth.rotation(l, 0);
    Eigen::Vector3f& root = truth.root_translations[size_t(l)];
    root = turn * (root - centre) + centre + Eigen::Vector3f(0.2f * s, 0, 0);
  }
  const render::Video video = framed_video(fish, truth, 64);
  const Motion rest = Motion::rest(fish.skeleton, L, 24);
  const double still = mpjpe(joint_positions(fish.skeleton, rest), video.joints);
  for (const uint64_t seed : {0, 1, 2}) {
    OptimizeOptions terms;
    terms.seed = seed;
    const Motion found = search_root(fish.skeleton, fish.mesh, rest, video.cameras, video.frames,
                                     {}, terms, std::vector<float>(L, 0.0f));
    const double error = mpjpe(joint_positions(fish.skeleton, found), video.joints);
    INFO("seed " << seed << ": MPJPE searched " << error << ", rest " << still);
    CHECK(error < 0.25 * still);
  }
  CHECK_THROWS_WITH(
      search_root(fish.skeleton, fish.mesh, rest, video.cameras, video.frames, {}, {}, {0.0f}),
      Contains("1 prior headings for 12 frames"));

  // The video's own motion explains it best; the rest pose held still, end-on, worst.
  const Motion found = search_root(fish.skeleton, fish.mesh, rest, video.cameras, video.frames, {},
                                   {}, std::vector<float>(L, 0.0f));
  const std::vector<double> costs =
      video_costs(fish.skeleton, fish.mesh, video.cameras, video.frames, {truth, found, rest});
  INFO("video costs: truth " << costs[0] << ", searched " << costs[1] << ", rest " << costs[2]);
  REQUIRE(costs.size() == 3);
  CHECK(costs[0] < costs[1]);
  CHECK(costs[1] < 0.5 * costs[2]);
  CHECK_THROWS_WITH(video_costs(fish.skeleton, fish.mesh, video.cameras, video.frames,
                                {Motion::rest(fish.skeleton, L - 1, 24)}),
                    Contains("a motion of 11 frames"));
}

TEST_CASE("the root search from an articulated start turns its root and keeps its pose", "[fit]") {
  // A fish bent along its body (every joint below the root turned 0.25 rad about the vertical),
  // then turned 0 -> 80 degrees: searched from the bent fish unturned, the search finds the
  // turn; the bend stays as the start has it. Searched from the truth itself, with root motion
  // costing, it keeps the truth's root.
  const zoo::Character fish = zoo::make_character(zoo::Family::fish, 3);
  constexpr int L = 12;
  Motion bent = Motion::rest(fish.skeleton, L, 24);
  const Eigen::Quaternionf bend(Eigen::AngleAxisf(0.25f, Eigen::Vector3f::UnitY()));
  for (int l = 0; l < L; ++l)
    for (int j = 1; j < fish.skeleton.num_joints(); ++j)
      bent.rotation(l, j) = bend * bent.rotation(l, j);
  const JointPositions bent_joints = joint_positions(fish.skeleton, bent);
  Motion truth = bent;
  for (int l = 0; l < L; ++l) {
    Eigen::Vector3f centre = Eigen::Vector3f::Zero();
    for (int j = 0; j < fish.skeleton.num_joints(); ++j) centre += bent_joints.at(l, j);
    centre /= float(fish.skeleton.num_joints());
    const Eigen::Quaternionf turn(
        Eigen::AngleAxisf(1.4f * float(l) / (L - 1), Eigen::Vector3f::UnitY()));
    truth.rotation(l, 0) = turn * truth.rotation(l, 0);
    Eigen::Vector3f& root = truth.root_translations[size_t(l)];
    root = turn * (root - centre) + centre;
  }
  const render::Video video = framed_video(fish, truth, 64);
  const Motion found = search_root(fish.skeleton, fish.mesh, bent, video.cameras, video.frames);
  const double before = mpjpe(bent_joints, video.joints);
  const double after = mpjpe(joint_positions(fish.skeleton, found), video.joints);
  INFO("MPJPE of the start " << before << ", searched " << after);
  CHECK(after < 0.35 * before);  // 0.28 measured: the headings are 10 degrees apart
  for (int l = 0; l < L; ++l)
    for (int j = 1; j < fish.skeleton.num_joints(); ++j)
      REQUIRE(found.rotation(l, j).isApprox(bent.rotation(l, j)));
  RootSearchOptions held;
  held.hold_heading = 0.05f;
  held.hold_depth = 0.5f;
  const Motion kept =
      search_root(fish.skeleton, fish.mesh, truth, video.cameras, video.frames, held);
  const double drift = mpjpe(joint_positions(fish.skeleton, kept), video.joints);
  INFO("MPJPE searched from the truth " << drift);
  CHECK(drift < 0.15 * before);  // 0.11 measured, the same grid
  CHECK_THROWS_WITH(search_root(fish.skeleton, fish.mesh, Motion::rest(fish.skeleton, L - 1, 24),
                                video.cameras, video.frames),
                    Contains("a start motion of 11 frames"));
}

TEST_CASE("nearest_points finds brute force's first nearest point and its distance", "[fit]") {
  torch::manual_seed(3);
  // P = 37 queries: two full blocks of 16 and a short one; points on a coarse grid give ties.
  const auto queries = torch::rand({3, 37, 2}) * 10;
  const auto points = torch::randint(0, 5, {3, 50, 2}).to(torch::kFloat) * 2;
  const Nearest found = nearest_points(queries, points);
  const auto squared = (queries.unsqueeze(2) - points.unsqueeze(1)).pow(2).sum(-1);  // [L, P, S]
  const auto [least, first] = squared.min(-1);
  CHECK(torch::allclose(found.squared_distance, least));
  // min() may return any index of a tie; the first is the smallest index with the least value.
  const auto tied = squared <= least.unsqueeze(-1);
  const auto first_tied =
      (tied.to(torch::kLong) * (torch::arange(50, torch::kLong) - 1000))  // negative where tied
          .argmin(-1);
  CHECK(torch::equal(found.index, first_tied));
  const Nearest none = nearest_points(queries, torch::zeros({3, 0, 2}));
  CHECK(torch::isinf(none.squared_distance).all().item<bool>());
}

TEST_CASE("the optimization baseline refuses inputs that do not fit together", "[fit]") {
  const zoo::Character worm = zoo::worm(3, 200);
  const render::Camera camera = render::front_camera(32);
  const std::vector<cv::Mat> frames(3, cv::Mat(32, 32, CV_8UC3, cv::Scalar(255, 255, 255)));
  CHECK_THROWS_WITH(optimize_motion(worm.skeleton, worm.mesh, {camera, camera}, frames, 24),
                    Contains("2 cameras for 3 frames"));
  CHECK_THROWS_WITH(
      optimize_motion(worm.skeleton, worm.mesh, {render::front_camera(40)}, frames, 24),
      Contains("frame 0 is 32x32 with 3 channels; the camera expects 40x40"));
  CHECK_THROWS_WITH(optimize_motion(worm.skeleton, worm.mesh, {camera}, {}, 24),
                    Contains("the video has no frames"));
  CHECK_THROWS_WITH(
      optimize_motion(worm.skeleton, worm.mesh, {camera}, frames, 24, {}, {cv::Mat(32, 32, CV_8U)}),
      Contains("1 masks for 3 frames"));
  SkinnedMesh unskinned = worm.mesh;
  unskinned.inverse_bind.clear();
  CHECK_THROWS_WITH(optimize_motion(worm.skeleton, unskinned, {camera}, frames, 24),
                    Contains("0 inverse binds for 3 joints"));
}

TEST_CASE("point tracks follow what moves under a joint and let go of what leaves the frame",
          "[fit]") {
  torch::manual_seed(5);
  // A textured 24 px square moves 2 px right and 1 px down per frame over a flat background.
  const int64_t L = 6, S = 64;
  auto video = torch::full({1, L, 3, S, S}, 0.3f);
  const auto texture = torch::rand({3, 24, 24});
  for (int64_t l = 0; l < L; ++l)
    video[0][l].slice(1, 10 + l, 34 + l).slice(2, 8 + 2 * l, 32 + 2 * l).copy_(texture);
  // Joint 0 on the square, joint 1 on the still background, joints 2 and 3 padding.
  auto start = torch::tensor({{{20.0f, 20.0f}, {50.0f, 50.0f}, {20.0f, 63.0f}, {0.0f, 0.0f}}});
  auto joints = torch::tensor({{true, true, false, false}});
  const auto tracks = point_tracks(video, torch::ones({1, L}, torch::kBool), start, joints);
  REQUIRE(tracks.sizes() == torch::IntArrayRef({1, L, 4, 3}));
  for (int64_t l = 0; l < L; ++l) {
    CHECK(tracks[0][l][0][0].item<float>() == Approx(20.0f + l).margin(0.3));
    CHECK(tracks[0][l][0][1].item<float>() == Approx(20.0f + 2 * l).margin(0.3));
    CHECK(tracks[0][l][0][2].item<float>() == 1.0f);
    CHECK(tracks[0][l][1][0].item<float>() == Approx(50.0f).margin(0.3));
    CHECK(tracks[0][l][1][1].item<float>() == Approx(50.0f).margin(0.3));
  }
  CHECK(tracks[0].slice(1, 2).abs().sum().item<float>() == 0.0f);  // padded joints
  // A point carried past the border is let go where it was last seen; padded frames are zero.
  // The square now moves 3 px right per frame from columns 30..53: the point at column 50 would
  // be at 65 in frame 5.
  const int64_t L2 = 7;
  auto leaving = torch::full({1, L2, 3, S, S}, 0.3f);
  for (int64_t l = 0; l < L2; ++l) {
    const int64_t left = 30 + 3 * l, width = std::min<int64_t>(24, S - left);
    leaving[0][l].slice(1, 10, 34).slice(2, left, left + width).copy_(texture.slice(2, 0, width));
  }
  auto mask = torch::ones({1, L2}, torch::kBool);
  mask[0][L2 - 1] = false;
  const auto gone = point_tracks(leaving, mask, torch::tensor({{{20.0f, 50.0f}}}),
                                 torch::ones({1, 1}, torch::kBool));
  CHECK(gone[0][3][0][1].item<float>() == Approx(59.0f).margin(0.5));
  CHECK(gone[0][3][0][2].item<float>() == 1.0f);
  CHECK(gone[0][5][0][2].item<float>() == 0.0f);
  CHECK(gone[0][5][0][1].item<float>() <= float(S - 1));
  CHECK(gone[0][L2 - 1].abs().sum().item<float>() == 0.0f);
}

TEST_CASE("model.heading: the heading fitted to the tracks of a turned body is its turn", "[fit]") {
  torch::manual_seed(9);
  const int64_t J = 9, S = 128;
  const auto rest = (torch::rand({1, J, 3}) - 0.5) * torch::tensor({0.8f, 1.2f, 0.6f});
  auto joint_mask = torch::ones({1, J}, torch::kBool);
  joint_mask[0][J - 1] = false;  // padding
  const auto start = joint_grid_place(rest, joint_mask, S);
  const auto turns = torch::tensor({{0.0f, 0.3f, -0.7f, 1.4f, 2.5f, 0.5f}});
  const int64_t L = turns.size(1);
  // The turned bodies seen from the front, 1.2 times larger (nearer) from frame 2 on.
  const auto turned = rest.unsqueeze(1) + turned_rest_offsets(rest, turns, joint_mask);
  const auto a0 = (start[0][1][1] - start[0][0][1]) / (rest[0][1][0] - rest[0][0][0]);
  const auto scale = torch::tensor({1.0f, 1.0f, 1.2f, 1.2f, 1.2f, 1.2f}).view({1, L, 1});
  const auto x = turned.select(-1, 0) - rest.select(-1, 0).mean(1, true).unsqueeze(1);
  auto tracks = torch::zeros({1, L, J, 3});
  tracks.select(-1, 0).copy_(start.select(-1, 0).unsqueeze(1).expand({1, L, J}));
  tracks.select(-1, 1).copy_(a0 * scale * x + 40.0f);
  tracks.select(-1, 2).fill_(1.0f);
  tracks[0][L - 1].slice(0, 2).select(-1, 2).zero_();  // frame 5: 2 tracks hold, too few
  const auto heading = track_heading(tracks, start, rest, joint_mask);
  REQUIRE(heading.sizes() == torch::IntArrayRef({1, L}));
  for (int64_t l = 0; l + 1 < L; ++l)
    CHECK(heading[0][l].item<float>() == Approx(turns[0][l].item<float>()).margin(0.01));
  CHECK(heading[0][L - 1].item<float>() == 0.0f);
  // The offsets turn the rest pose about its centroid: lengths in the ground plane kept, y kept.
  const auto real = joint_mask[0].nonzero().squeeze(1);
  const auto centre = rest.index_select(1, real).mean(1, true);
  const auto d = turned - centre.unsqueeze(1);
  const auto r = (rest - centre).unsqueeze(1);
  const auto flat = [](const torch::Tensor& v) {
    return (v.select(-1, 0).pow(2) + v.select(-1, 2).pow(2)).sqrt();
  };
  CHECK(torch::allclose(flat(d).index_select(2, real),
                        flat(r).expand_as(flat(d)).index_select(2, real), 1e-4, 1e-5));
  CHECK(torch::equal(turned.select(-1, 1), rest.select(-1, 1).unsqueeze(1).expand({1, L, J})));
  CHECK(
      turned_rest_offsets(rest, turns, joint_mask)[0].select(1, J - 1).abs().max().item<float>() ==
      0.0f);
}

TEST_CASE("foreground mask of a rendered frame matches the rasterizer's coverage", "[fit]") {
  const skelmo::zoo::Character worm = skelmo::zoo::worm(3, 600);
  RenderMesh mesh = to_render_mesh(worm.mesh);
  // A flat backdrop, and a vertical gradient from dark to light that a single backdrop colour
  // would call foreground at the top and bottom.
  RenderOptions flat, graded;
  flat.background = {0.3f, 0.5f, 0.9f};
  cv::Mat ramp(96, 1, CV_8UC3);
  for (int y = 0; y < 96; ++y) ramp.at<cv::Vec3b>(y, 0) = cv::Vec3b(20 + 2 * y, 200 - y, 90);
  graded.background_image = cv::repeat(ramp, 1, 96);
  for (const auto& options : {flat, graded}) {
    const Frame f = render::render(mesh, front_camera(96), options);
    const cv::Mat mask = foreground_mask(f.rgb, 24);
    const int both = cv::countNonZero(mask & f.mask), either = cv::countNonZero(mask | f.mask);
    REQUIRE(either > 200);
    CHECK(double(both) / either > 0.95);
  }
  CHECK_THROWS_WITH(foreground_mask(cv::Mat(8, 8, CV_8U), 24), Contains("8-bit RGB"));
}

TEST_CASE("search_framing finds how widely the video is framed, and the search then keeps depth",
          "[fit]") {
  // A zoo quadruped walking, framed as the protocol frames it and at 2 and 4 times that extent;
  // the search is started from the true motion, as from a model that read the video right.
  const zoo::Character dog = zoo::make_character(zoo::Family::quadruped, 2);
  const Motion walk = zoo::make_motion(dog, zoo::MotionKind::walk, 5, 16);
  const Asset asset = make_asset("dog", dog.skeleton, dog.mesh);
  const JointPositions truth = joint_positions(dog.skeleton, walk);
  const Config config;
  for (const float extent : {1.0f, 2.0f, 4.0f}) {
    const render::Video video = framed_video(dog, walk, 128, extent);
    const auto cameras = search_cameras(asset, video.frames, config);
    REQUIRE(cameras);
    const FramedCameras framed = search_framing(*cameras, asset, video.frames, walk, config);
    const auto error = [&](const std::vector<render::Camera>& through) {
      const Motion found = search_start_root(through, asset, video.frames, walk, config);
      return eval::mpjpe(joint_positions(dog.skeleton, found), truth);
    };
    const double protocol = error(*cameras), chosen = error(framed.cameras);
    INFO("extent " << extent << ": framing found " << framed.framing << "; the search's MPJPE "
                   << protocol << " through the protocol's camera, " << chosen << " through it");
    CHECK(std::abs(std::log2(framed.framing / extent)) < 0.3);  // the nearest step of sqrt(2)
    CHECK(framed.cameras[0].fx == Approx((*cameras)[0].fx / framed.framing));
    CHECK(chosen < 0.05);
    if (extent > 1) CHECK(chosen < 0.5 * protocol);
  }
}

TEST_CASE("sample.start_heading = search: the rest pose's search finds which way frame 0 faces",
          "[fit]") {
  // A quadruped seen from its side (turned 90 degrees) and from three-quarter (-45), still.
  const zoo::Character dog = zoo::make_character(zoo::Family::quadruped, 2);
  const Asset asset = make_asset("dog", dog.skeleton, dog.mesh);
  std::vector<float> rest;
  for (const Eigen::Vector3f& p : dog.skeleton.rest_positions())
    rest.insert(rest.end(), {p.x(), p.y(), p.z()});
  Config config;
  for (const float degrees : {90.0f, -45.0f}) {
    const float truth = degrees * float(M_PI) / 180;
    const Motion turned =
        turned_about_vertical(dog.skeleton, Motion::rest(dog.skeleton, 6, 24), truth);
    CHECK(root_heading(dog.skeleton, turned, 3) == Approx(truth).margin(1e-5));
    const render::Video video = framed_video(dog, turned, 96);
    config.sample.start_heading = StartHeading::front;  // frame 0 held facing the camera
    const auto held = search_video(asset, rest, video.frames, config);
    config.sample.start_heading = StartHeading::search;  // frame 0 free
    const auto free = search_video(asset, rest, video.frames, config);
    REQUIRE((held && free));
    const float found = root_heading(dog.skeleton, free->motion, 0);
    INFO(degrees << " degrees: found " << found * 180 / M_PI << ", held "
                 << root_heading(dog.skeleton, held->motion, 0) * 180 / M_PI);
    CHECK(std::abs(found - truth) < 0.35f);  // the 10-degree grid, and the silhouette's doubt
    CHECK(std::abs(root_heading(dog.skeleton, held->motion, 0)) < std::abs(found));
  }
}
