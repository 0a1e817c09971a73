// The sampler: driving-video normalization, windows and their blend, the config layered over a
// checkpoint's, generation (deterministic, K samples), and `skelmo sample` end to end with its
// outputs (GLB checked by the Khronos validator, BVH, joints JSON, preview) and bad-input exits.
// The checkpoint is a randomly initialized model of configs/ci.yaml: the tests check plumbing
// and contracts, not motion quality.
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <chrono>
#include <filesystem>
#include <map>

#include "fixtures.h"
#include "gltf_builder.h"
#include "helpers.h"
#include "skelmo/asset/bvh.h"
#include "skelmo/asset/gltf_build.h"
#include "skelmo/asset/gltf_clip.h"
#include "skelmo/asset/gltf_import.h"
#include "skelmo/core/config_io.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/data/batch.h"
#include "skelmo/data/build.h"
#include "skelmo/data/dataset_tracks.h"
#include "skelmo/diffusion/gaussian.h"
#include "skelmo/eval/metrics.h"
#include "skelmo/fit/foreground.h"
#include "skelmo/fit/video_search.h"
#include "skelmo/model/representation.h"
#include "skelmo/render/framing.h"
#include "skelmo/render/video.h"
#include "skelmo/sample/animate.h"
#include "skelmo/sample/generate.h"
#include "skelmo/sample/pipeline.h"
#include "skelmo/sample/settings.h"
#include "skelmo/sample/subject_framing.h"
#include "skelmo/sample/video_input.h"
#include "skelmo/sample/windows.h"
#include "skelmo/train/checkpoint.h"
#include "skelmo/zoo/character.h"
#include "skelmo/zoo/motion.h"

using Catch::Matchers::Contains;
using nlohmann::json;
using skelmo::test::framed_video;
using skelmo::test::read_file;
using skelmo::test::Run;
using skelmo::test::run_skelmo;
using skelmo::test::TempDir;
namespace fs = std::filesystem;
namespace sample = skelmo::sample;

namespace {

// What every test here shares, made once per process: a random ci model saved as a checkpoint
// (with video dropout, so that guidance is allowed; x0 prediction, so that a random model's
// joints stay near the character; data.max_joints = 20; one thread, which is fastest for tiny
// models on a busy machine; the model's motions alone, sample.choose_by_silhouette off, unless a
// test turns it on), a zoo fish of at most 20 joints and a humanoid of more as GLB, and a 12-frame
// driving video of it (longer than the window L = 8).
struct Fixture {
  TempDir dir;
  skelmo::Config config;
  std::string checkpoint, asset, video, humanoid;
  skelmo::Skeleton skeleton;
  skelmo::render::Video driving;
  Fixture() {
    config = skelmo::load_config(
                 {"configs/ci.yaml"},
                 {"diffusion.cond_dropout=0.1", "diffusion.prediction=x0", "data.max_joints=20",
                  "run.threads=1", "sample.choose_by_silhouette=false"})
                 .config;
    torch::manual_seed(0);
    skelmo::model::SkelMoModel model(config.model);
    const skelmo::train::TrainState state;
    checkpoint = dir.path("ci.pt");
    skelmo::train::save_checkpoint(checkpoint, {&config, &state, model.get()});

    const auto fish = skelmo::zoo::make_character(skelmo::zoo::Family::fish, 1);
    REQUIRE(fish.skeleton.num_joints() <= 20);
    skeleton = fish.skeleton;
    asset = write_glb(fish, "fish.glb");
    humanoid =
        write_glb(skelmo::zoo::make_character(skelmo::zoo::Family::humanoid, 0), "humanoid.glb");
    const auto motion = skelmo::zoo::make_motion(fish, skelmo::zoo::MotionKind::swim, 3, 12, 24);
    skelmo::render::VideoOptions options;
    options.frames = 12;
    options.size = 48;
    driving = skelmo::render::render_video(fish.mesh, fish.skeleton, motion, options);
    video = dir.path("swim.mp4");
    skelmo::render::write_mp4(video, driving.frames, 24);
  }
  std::string write_glb(const skelmo::zoo::Character& c, const std::string& name) const {
    const auto bytes = skelmo::build_glb(c.name, c.skeleton, c.mesh);
    skelmo::write_file_atomic(dir.path(name), std::string(bytes.begin(), bytes.end()));
    return dir.path(name);
  }
  std::string args(const std::string& out, const std::string& video_path = "") const {
    return "sample --checkpoint " + checkpoint + " --asset " + asset + " --video " +
           (video_path.empty() ? video : video_path) + " --out " + out;
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

json read_json(const std::string& path) {
  return json::parse(read_file(path));
}

// joints.json frames as one flat array [F * J * 3].
std::vector<float> joint_values(const json& j) {
  std::vector<float> out;
  for (const auto& frame : j["frames"])
    for (const auto& joint : frame)
      for (const auto& x : joint) out.push_back(x.get<float>());
  return out;
}

float max_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
  REQUIRE(a.size() == b.size());
  float d = 0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, std::fabs(a[i] - b[i]));
  return d;
}

// The largest |length of bone j at frame l - its rest length| over frames and bones.
float bone_length_error(const skelmo::Skeleton& skeleton, const skelmo::JointPositions& p) {
  const auto rest = skeleton.rest_positions();
  float error = 0;
  for (int l = 0; l < p.frames; ++l)
    for (int j = 1; j < p.joints; ++j) {
      const int q = skeleton.parents[size_t(j)];
      const float rest_length = (rest[size_t(j)] - rest[size_t(q)]).norm();
      error = std::max(error, std::fabs((p.at(l, j) - p.at(l, q)).norm() - rest_length));
    }
  return error;
}

json validate_gltf(const std::string& file) {
  REQUIRE(fs::exists("tests/tools/node_modules/gltf-validator"));  // scripts/setup.sh
  TempDir dir;
  const std::string cmd = "node tests/tools/validate.js '" + file + "' > " + dir.path("report");
  REQUIRE(std::system(cmd.c_str()) == 0);
  return json::parse(read_file(dir.path("report")));
}

// The fixture's fish (zoo fish 1) turning side-on for 12 frames (a zoo turn, seed 3): the
// protocol's framed front video at the model's 32 px, and the fish as an asset.
struct FishTurn {
  skelmo::render::Video video;
  skelmo::Asset asset;
};
FishTurn fish_turn() {
  const auto fish = skelmo::zoo::make_character(skelmo::zoo::Family::fish, 1);
  FishTurn f;
  f.video = framed_video(
      fish, skelmo::zoo::make_motion(fish, skelmo::zoo::MotionKind::turn, 3, 12, 24), 32);
  f.asset.path = "fish";
  f.asset.skeleton = fish.skeleton;
  f.asset.mesh = fish.mesh;
  return f;
}

// Uniform noise frames of the frames' sizes: no plain backdrop, so nothing to search against.
std::vector<cv::Mat> noise_like(const std::vector<cv::Mat>& frames) {
  std::vector<cv::Mat> noise;
  for (const cv::Mat& frame : frames) {
    cv::Mat n(frame.size(), frame.type());
    cv::randu(n, 0, 255);
    noise.push_back(n);
  }
  return noise;
}

int count_lines(const std::string& text) {
  return int(std::count(text.begin(), text.end(), '\n'));
}

}  // namespace

TEST_CASE("the subject is framed as the protocol frames the asset, whatever the framing",
          "[sample]") {
  // A zoo quadruped walking, rendered framed (extent 1) and showing 2 and 4 times that extent
  // at as many times the pixels: the crop found is the protocol's square each time.
  const skelmo::zoo::Character dog = skelmo::zoo::make_character(skelmo::zoo::Family::quadruped, 2);
  const skelmo::Motion walk = skelmo::zoo::make_motion(dog, skelmo::zoo::MotionKind::walk, 5, 12);
  const sample::RestFrame rest = sample::rest_frame(dog.mesh, dog.skeleton);
  for (const float extent : {1.0f, 2.0f, 4.0f}) {
    const int size = int(64 * extent);
    const skelmo::render::Video video = framed_video(dog, walk, size, extent);
    sample::SubjectFraming framing;
    const std::vector<cv::Mat> cut = sample::cut_to_subject(video.frames, rest, 32, &framing);
    REQUIRE(cut.size() == video.frames.size());
    CHECK(cut[0].size() == cv::Size(32, 32));
    const double truth = size / extent;  // the framed square's side
    const cv::Rect2d& crop = framing.crop;
    INFO("extent " << extent << ": crop " << crop.x << ", " << crop.y << ", side " << crop.width
                   << " (the framed square: " << (size - truth) / 2 << ", side " << truth << ")");
    CHECK(framing.found);
    CHECK(framing.backdrop == "borders");
    CHECK(std::abs(crop.width / truth - 1) < 0.2);
    CHECK(std::abs(crop.x + crop.width / 2 - size / 2.0) < 0.1 * truth);
    CHECK(std::abs(crop.y + crop.height / 2 - size / 2.0) < 0.1 * truth);
    // With sample.frame_margin 1.5: the same square widened 1.5 times about its centre.
    sample::SubjectFraming wide;
    sample::cut_to_subject(video.frames, sample::rest_frame(dog.mesh, dog.skeleton, 1.5), 32,
                           &wide);
    CHECK(wide.crop.width == Approx(1.5 * crop.width));
    CHECK(wide.crop.x + wide.crop.width / 2 == Approx(crop.x + crop.width / 2));
    CHECK(wide.crop.y + wide.crop.height / 2 == Approx(crop.y + crop.height / 2));
  }

  // A textured backdrop that stays still (a camera on a tripod): read as the temporal median.
  const skelmo::render::Video video = framed_video(dog, walk, 128, 2);
  cv::Mat texture(128, 128, CV_8UC3);
  cv::randu(texture, 0, 255);
  std::vector<cv::Mat> textured;
  for (const cv::Mat& frame : video.frames) {
    cv::Mat out = texture.clone();
    frame.copyTo(out, skelmo::fit::foreground_mask(frame, 24));
    textured.push_back(out);
  }
  sample::SubjectFraming framing;
  sample::cut_to_subject(textured, rest, 32, &framing);
  CHECK(framing.backdrop == "temporal median");
  CHECK(framing.found);
  CHECK(std::abs(framing.crop.width / 64 - 1) < 0.25);

  // Nothing to separate: the centred square, and the record says so.
  const std::vector<cv::Mat> blank(8, cv::Mat(40, 60, CV_8UC3, cv::Scalar(90, 90, 90)));
  sample::cut_to_subject(blank, rest, 16, &framing);
  CHECK_FALSE(framing.found);
  CHECK(framing.crop == cv::Rect2d(10, 0, 40, 40));
  CHECK(framing.record()["subject_found"] == false);

  // A crop past the frame's edge repeats the edge.
  cv::Mat corner(10, 10, CV_8UC3, cv::Scalar(0, 0, 0));
  corner.at<cv::Vec3b>(0, 0) = cv::Vec3b(200, 100, 50);
  const cv::Mat padded = sample::crop_square(corner, cv::Rect2d(-10, -10, 20, 20), 20);
  REQUIRE(padded.size() == cv::Size(20, 20));
  CHECK(padded.at<cv::Vec3b>(0, 0) == cv::Vec3b(200, 100, 50));
  CHECK(padded.at<cv::Vec3b>(19, 19) == cv::Vec3b(0, 0, 0));
}

TEST_CASE("zoomed brings a widely framed subject to the protocol's scale, wherever it stands",
          "[sample]") {
  // A zoo quadruped walking, framed as the protocol frames it and showing twice that extent, at
  // 128 px both; the wide one also moved 12 px right and down (a subject off the frame's centre).
  const skelmo::zoo::Character dog = skelmo::zoo::make_character(skelmo::zoo::Family::quadruped, 2);
  const skelmo::Motion walk = skelmo::zoo::make_motion(dog, skelmo::zoo::MotionKind::walk, 5, 8);
  const skelmo::render::Video near = framed_video(dog, walk, 128),
                              wide = framed_video(dog, walk, 128, 2);
  std::vector<cv::Mat> off;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 12, 0, 1, 12);
  for (const cv::Mat& frame : wide.frames) {
    cv::Mat moved;
    cv::warpAffine(frame, moved, shift, frame.size(), cv::INTER_NEAREST, cv::BORDER_REPLICATE);
    off.push_back(moved);
  }
  const auto box = [](const cv::Mat& frame) {  // the foreground's
    return cv::Rect2d(cv::boundingRect(skelmo::fit::foreground_mask(frame, 24)));
  };
  for (const auto* frames : std::vector<const std::vector<cv::Mat>*>{&wide.frames, &off}) {
    const std::vector<cv::Mat> zoomed =
        sample::zoomed(*frames, 2, sample::rest_frame(dog.mesh, dog.skeleton));
    REQUIRE(zoomed.size() == near.frames.size());
    CHECK(zoomed[0].size() == near.frames[0].size());
    for (size_t l = 0; l < zoomed.size(); ++l) {
      const cv::Rect2d truth = box(near.frames[l]), got = box(zoomed[l]), was = box((*frames)[l]);
      INFO("frame " << l << ": the subject's box " << got << " zoomed, " << was << " as it was, "
                    << truth << " framed as the protocol frames it");
      CHECK(got.height / truth.height == Approx(1).margin(0.15));  // the scale, less edge blur
      CHECK(got.width / truth.width == Approx(1).margin(0.15));
      CHECK(was.height / truth.height < 0.6);
      const cv::Point2d centre(got.x + got.width / 2, got.y + got.height / 2),
          true_centre(truth.x + truth.width / 2, truth.y + truth.height / 2);
      CHECK(cv::norm(centre - true_centre) < 0.1 * truth.height);
    }
  }
}

TEST_CASE("driving video: centre crop, resize, RGB, resampling, frames folders", "[sample]") {
  // A 60x40 BGR frame: blue left third, green middle, red right third.
  cv::Mat frame(40, 60, CV_8UC3, cv::Scalar(0, 255, 0));
  frame(cv::Rect(0, 0, 20, 40)).setTo(cv::Scalar(255, 0, 0));
  frame(cv::Rect(40, 0, 20, 40)).setTo(cv::Scalar(0, 0, 255));
  const cv::Mat rgb = sample::normalize_frame(frame, 16);
  REQUIRE(rgb.size() == cv::Size(16, 16));
  REQUIRE(rgb.type() == CV_8UC3);
  // The centred 40x40 square keeps 10 px of blue and of red at its sides; green (RGB) between.
  CHECK(rgb.at<cv::Vec3b>(8, 8) == cv::Vec3b(0, 255, 0));
  CHECK(rgb.at<cv::Vec3b>(8, 0) == cv::Vec3b(0, 0, 255));   // blue, as RGB
  CHECK(rgb.at<cv::Vec3b>(8, 15) == cv::Vec3b(255, 0, 0));  // red, as RGB

  CHECK(sample::resample_indices(6, 24, 24) == std::vector<int>{0, 1, 2, 3, 4, 5});
  CHECK(sample::resample_indices(10, 48, 24) == std::vector<int>{0, 2, 4, 6, 8});
  CHECK(sample::resample_indices(3, 12, 24) == std::vector<int>{0, 1, 1, 2, 2});
  CHECK(sample::resample_indices(31, 30, 24).size() == 25);  // one second either way

  TempDir dir;
  // Frames named out of order are read sorted by name; other files are ignored.
  fs::create_directories(dir.path("frames"));
  const cv::Scalar colours[3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}};
  for (int i = 0; i < 3; ++i)
    cv::imwrite(dir.path("frames/" + std::to_string(2 - i) + (i == 1 ? ".jpg" : ".png")),
                cv::Mat(20, 30, CV_8UC3, colours[i]));
  dir.write("frames/notes.txt", "not a frame");
  sample::VideoInputOptions options;
  options.size = 8;
  options.fps = 24;
  options.source_fps = 12;
  const auto folder = sample::read_driving_video(dir.path("frames"), options);
  REQUIRE(folder.frames.size() == 5);                    // 3 frames at 12 fps -> 5 at 24
  CHECK(folder.frames[0].at<cv::Vec3b>(4, 4)[0] > 200);  // 0.png: red (written as BGR red)
  CHECK(folder.frames[4].at<cv::Vec3b>(4, 4)[2] > 200);  // 2.png: blue
  CHECK(folder.record["kind"] == "frames");
  CHECK(folder.record["crop"]["side"] == 20);
  CHECK(folder.record["source_fps_from"] == "--fps");

  const auto& f = fixture();
  options.source_fps = 0;
  options.max_frames = 5;
  const auto file = sample::read_driving_video(f.video, options);
  CHECK(file.frames.size() == 5);
  CHECK(file.record["source_fps"].get<double>() == Approx(24));
  CHECK(file.record["source_fps_from"] == "file");
  CHECK(file.record["width"] == 48);

  fs::create_directories(dir.path("empty"));
  CHECK_THROWS_WITH(sample::read_driving_video(dir.path("empty"), options),
                    Contains(dir.path("empty") + ": no PNG or JPEG frames"));
  CHECK_THROWS_WITH(sample::read_driving_video(dir.write("junk.mp4", "not a video"), options),
                    Contains("junk.mp4: cannot read as a video"));
  CHECK_THROWS_WITH(sample::read_driving_video(dir.path("none.mp4"), options),
                    Contains("none.mp4: no such video file or frames folder"));
  dir.write("bad/0.png", "not a png");
  CHECK_THROWS_WITH(sample::read_driving_video(dir.path("bad"), options),
                    Contains("0.png: cannot decode the image"));
  // A tiny frame rate stretches 3 frames over minutes: refused before the frames pile up, unless
  // --max-frames takes the first ones.
  options.max_frames = 0;
  options.source_fps = 0.001f;
  options.frame_limit = 100;
  CHECK_THROWS_WITH(sample::read_driving_video(dir.path("frames"), options),
                    Contains("frames: more than 100 frames at 24 fps after resampling"));
  options.max_frames = 50;
  CHECK(sample::read_driving_video(dir.path("frames"), options).frames.size() == 50);
}

TEST_CASE("windows cover the video, overlap as asked, and blend without seams", "[sample]") {
  CHECK(sample::overlap_frames(8, 0.5) == 4);
  CHECK(sample::overlap_frames(8, 0.9) == 7);
  CHECK(sample::overlap_frames(1, 0.5) == 0);
  const auto one = sample::plan_windows(5, 8, 4);
  REQUIRE(one.size() == 1);
  CHECK((one[0].start == 0 && one[0].frames == 5));
  const auto even = sample::plan_windows(20, 8, 4);
  REQUIRE(even.size() == 4);
  for (int k = 0; k < 4; ++k)
    CHECK((even[size_t(k)].start == 4 * k && even[size_t(k)].frames == 8));
  for (int F = 9; F < 60; ++F)
    for (int overlap : {0, 2, 4, 7}) {
      const auto w = sample::plan_windows(F, 8, overlap);
      CHECK(w.front().start == 0);
      CHECK(w.back().start + w.back().frames == F);
      for (size_t k = 1; k < w.size(); ++k) {
        CHECK(w[k].frames == 8);
        CHECK(w[k - 1].start + 8 - w[k].start >= overlap);  // they share at least `overlap`
        CHECK(w[k].start > w[k - 1].start);
      }
    }
  CHECK_THROWS(sample::plan_windows(10, 8, 8));

  // Each window sees the same smooth motion plus its own offset (what independent windows of a
  // diffusion model look like at worst): the blend is the motion where one window covers a frame
  // and never jumps more than the motion's step plus the offsets' difference / (overlap + 1).
  const int F = 30, L = 8, J = 2, O = 4;
  const auto windows = sample::plan_windows(F, L, O);
  const auto truth = [](int f, int j, int k) { return 0.01f * f + 0.1f * j + 0.001f * k; };
  std::vector<skelmo::JointPositions> parts;
  for (size_t w = 0; w < windows.size(); ++w) {
    skelmo::JointPositions p;
    p.frames = L, p.joints = J;
    for (int l = 0; l < L; ++l)
      for (int j = 0; j < J; ++j)
        for (int k = 0; k < 3; ++k)
          p.xyz.push_back(truth(windows[w].start + l, j, k) + (w % 2 ? 0.5f : 0.0f));
    parts.push_back(p);
  }
  const auto blended = sample::blend_windows(windows, parts, F);
  REQUIRE(blended.frames == F);
  float jump = 0;
  for (int f = 1; f < F; ++f)
    for (int j = 0; j < J; ++j)
      jump = std::max(jump, (blended.at(f, j) - blended.at(f - 1, j)).norm());
  const float step = 0.01f * std::sqrt(3.0f), seam = 0.5f * std::sqrt(3.0f) / (O + 1);
  CHECK(jump <= step + seam + 1e-5f);
  CHECK(jump > step + 0.5f * seam);  // the offsets are felt: the check can fail
  CHECK(blended.at(0, 1).x() == Approx(truth(0, 1, 0)));                     // window 0 alone
  CHECK(blended.at(F - 1, 0).x() == Approx(parts.back().at(L - 1, 0).x()));  // the last alone
}

TEST_CASE("the sampling config is the checkpoint's, with layers, flags and model keys fixed",
          "[sample]") {
  const auto& f = fixture();
  const auto same = sample::resolve_sample_config(f.config, "ci.pt", {}, {}, {});
  CHECK(same.config == f.config);
  sample::SampleFlags flags;
  flags.steps = 3;
  flags.seed = 7;
  flags.samples = 2;
  flags.guidance = 2.5;
  const auto layered =
      sample::resolve_sample_config(f.config, "ci.pt", {}, {"sample.eta=0.5"}, flags);
  CHECK(layered.config.sample.steps == 3);
  CHECK(layered.config.run.seed == 7);
  CHECK(layered.config.sample.samples == 2);
  CHECK(layered.config.sample.guidance == 2.5);
  CHECK(layered.config.sample.eta == 0.5);
  CHECK(layered.config.model.dim == f.config.model.dim);
  CHECK(layered.files.front() == "ci.pt (its config)");
  CHECK_THROWS_WITH(sample::resolve_sample_config(f.config, "ci.pt", {}, {"model.dim=64"}, {}),
                    Contains("model.dim: the checkpoint has 32, the config has 64"));
  TempDir dir;
  const std::string overlay = dir.write("window.yaml", "data:\n  frames: 12\n");
  CHECK_THROWS_WITH(sample::resolve_sample_config(f.config, "ci.pt", {overlay}, {}, {}),
                    Contains("data.frames: the checkpoint has 8, the config has 12"));
  CHECK_THROWS_AS(sample::resolve_sample_config(f.config, "ci.pt", {}, {"sample.stepz=1"}, {}),
                  skelmo::ConfigError);
  skelmo::Config no_dropout = f.config;
  no_dropout.diffusion.cond_dropout = 0;
  CHECK_THROWS_WITH(sample::resolve_sample_config(no_dropout, "ci.pt", {}, {}, flags),
                    Contains("sample.guidance: needs a model trained with diffusion.cond_dropout"));
}

TEST_CASE("sample.tracks_alone drops the driving video's patches, with guidance too", "[sample]") {
  const auto& f = fixture();
  skelmo::Config config = f.config;
  config.model.tracks = true;
  torch::manual_seed(1);
  skelmo::model::SkelMoModel model(config.model);
  model->eval();
  const skelmo::Asset asset = skelmo::import_gltf(f.asset, skelmo::import_options(config.data));
  const auto rest = sample::rest_sample(asset, config);
  std::vector<cv::Mat> frames;
  for (const auto& frame : f.driving.frames) frames.push_back(sample::normalize_frame(frame, 32));
  const skelmo::diffusion::GaussianDiffusion diffusion(config.diffusion);
  auto options = sample::GenerateOptions::from(config);
  options.diffusion.steps = 2;
  const auto run = [&] {
    const auto out = sample::generate(*model, diffusion, rest, frames, options, torch::kCPU);
    for (float x : out.positions[0].xyz) REQUIRE(std::isfinite(x));
    return out.positions[0].xyz;
  };
  const auto full = run();
  options.tracks_alone = true;
  const auto tracks = run();
  CHECK(max_abs_diff(full, tracks) > 1e-5f);
  // Under guidance the conditional branch loses its patches too.
  options.diffusion.guidance = 2.0;
  const auto guided = run();
  options.tracks_alone = false;
  CHECK(max_abs_diff(guided, run()) > 1e-5f);
}

TEST_CASE("sample.searched_tracks reads a fish turning side-on where the spots do not",
          "[sample]") {
  // A zoo fish's turn (character and motion seed 3), the protocol's front video at 64 px.
  const skelmo::zoo::Character fish = skelmo::zoo::make_character(skelmo::zoo::Family::fish, 3);
  constexpr int F = 40, S = 64;
  const skelmo::Motion motion =
      skelmo::zoo::make_motion(fish, skelmo::zoo::MotionKind::turn, 3, F, 24);
  const skelmo::render::Video video = framed_video(fish, motion, S);
  skelmo::Config config =
      skelmo::load_config({"configs/ci.yaml"},
                          {"data.image_size=64", "model.tracks=true", "data.clip_tracks=true",
                           "sample.searched_tracks=true"})
          .config;
  skelmo::Asset asset;
  asset.path = "fish";
  asset.skeleton = fish.skeleton;
  asset.mesh = fish.mesh;
  const skelmo::data::Sample rest = sample::rest_sample(asset, config);
  const auto truth = skelmo::fit::projected_tracks(video.cameras, video.joints, rest.rest, S);
  const auto search = skelmo::fit::search_video(asset, rest.rest, video.frames, config);
  REQUIRE(search.has_value());
  const auto fitted = skelmo::fit::searched_tracks(*search, asset, rest.rest, config);
  skelmo::data::Sample clip = rest;
  skelmo::data::add_video(clip, video.frames, 95);
  const auto spots = skelmo::data::video_tracks(clip, S);  // skelmo::fit::point_tracks
  REQUIRE(fitted.sizes() == truth.sizes());
  // Mean miss in px of each joint's move since frame 0, over every frame.
  const auto miss = [&](const torch::Tensor& t) {
    const auto moved = t.slice(-1, 0, 2) - t.slice(-1, 0, 2)[0];
    const auto true_moved = truth.slice(-1, 0, 2) - truth.slice(-1, 0, 2)[0];
    return (moved - true_moved).norm(2, -1).mean().item<double>();
  };
  const double moved =
      (truth.slice(-1, 0, 2) - truth.slice(-1, 0, 2)[0]).norm(2, -1).mean().item<double>();
  INFO("joints moved " << moved << " px; fitted tracks miss " << miss(fitted) << ", spots "
                       << miss(spots));
  // Measured: joints moved 6.8 px, the spots miss by 8.1 (more than standing still would), the
  // root search by 0.76 (session 18's gradient fit alone: 3.2 or 4.0 px depending on the
  // machine's rounding).
  CHECK(moved > 4);
  CHECK(miss(spots) > moved);
  CHECK(miss(fitted) < 0.25 * miss(spots));
  CHECK(miss(fitted) < moved);
  // Without a plain backdrop there is no silhouette to fit to.
  const std::vector<cv::Mat> noise = noise_like(video.frames);
  CHECK_FALSE(skelmo::fit::search_video(asset, rest.rest, noise, config).has_value());
}

TEST_CASE("sample.choose_by_silhouette keeps the candidate that explains the video best",
          "[sample]") {
  const auto& f = fixture();
  auto loaded = skelmo::train::load_model(f.checkpoint);
  // The fixture's fish turning side-on: the random model cannot follow it, the search can.
  const FishTurn turn = fish_turn();
  const skelmo::render::Video& video = turn.video;
  const skelmo::Asset& asset = turn.asset;
  skelmo::Config config = f.config;
  const auto rest = sample::rest_sample(asset, config);
  const skelmo::diffusion::GaussianDiffusion diffusion(config.diffusion);
  auto options = sample::GenerateOptions::from(config);
  options.diffusion.steps = 2;
  const auto animate = [&](const std::vector<cv::Mat>& frames, bool candidate) {
    config.sample.choose_by_silhouette = candidate;
    return sample::animate(*loaded.model, diffusion, asset, rest, frames, options, config,
                           torch::kCPU);
  };
  const sample::Animation model_only = animate(video.frames, false);
  const sample::Animation chosen = animate(video.frames, true);
  CHECK_FALSE(model_only.searched);
  CHECK(model_only.sources == std::vector<std::string>{"model"});
  CHECK(model_only.costs.empty());
  REQUIRE(chosen.searched);
  REQUIRE(chosen.costs.size() == 1);
  CHECK(chosen.search_seconds > 0);
  const double model_error = skelmo::eval::mpjpe(model_only.solved[0].positions, video.joints);
  const double chosen_error = skelmo::eval::mpjpe(chosen.solved[0].positions, video.joints);
  const sample::CandidateCosts& c = chosen.costs[0];
  INFO("framing " << chosen.framing << "; video costs: model " << c.model << ", searched "
                  << c.searched << ", search " << c.search << "; MPJPE model " << model_error
                  << ", output " << chosen_error);
  // The random model's pose is no fish's: the rest pose turned explains the turn far better.
  CHECK(c.search < config.sample.rigid_advantage * std::min(c.model, c.searched));
  CHECK(chosen.sources[0] == "root search");
  CHECK(chosen_error < 0.5 * model_error);
  // The output's joints are its motion's, before IK too (the search has exact bones).
  CHECK(chosen.generated.positions[0].xyz == chosen.solved[0].positions.xyz);
  CHECK(chosen.generated.windows.size() == model_only.generated.windows.size());

  // The rest pose's search never taken: the model's motion with its root searched, which
  // explains the turn better than the model's alone.
  config.sample.rigid_advantage = 0;
  const sample::Animation articulated = animate(video.frames, true);
  REQUIRE(articulated.costs.size() == 1);
  const sample::CandidateCosts& a = articulated.costs[0];
  const double articulated_error =
      skelmo::eval::mpjpe(articulated.solved[0].positions, video.joints);
  INFO("without the rest pose's search: searched " << a.searched << ", MPJPE "
                                                   << articulated_error);
  CHECK(a.model == Approx(c.model));
  CHECK(a.searched < a.model);
  CHECK(articulated.sources[0] == "model searched");
  CHECK(articulated_error < 0.95 * model_error);  // 0.89 measured: the random pose stays
  // The model's articulation is kept: the root alone turns and moves.
  const skelmo::Motion& kept = model_only.solved[0].motion;
  const skelmo::Motion& moved = articulated.solved[0].motion;
  for (int l = 0; l < kept.frames; ++l)
    for (int j = 1; j < kept.joints; ++j)
      REQUIRE(moved.rotation(l, j).isApprox(kept.rotation(l, j)));
  // The joints before IK moved rigidly with the root: every distance to the root kept.
  const skelmo::JointPositions &before = model_only.generated.positions[0],
                               &after = articulated.generated.positions[0];
  for (int l = 0; l < before.frames; ++l)
    for (int j = 1; j < before.joints; ++j)
      REQUIRE(std::abs((after.at(l, j) - after.at(l, 0)).norm() -
                       (before.at(l, j) - before.at(l, 0)).norm()) < 1e-4f);

  // Without a plain backdrop nothing is searched: the model's motion, as without the option.
  const std::vector<cv::Mat> noise = noise_like(video.frames);
  const sample::Animation unsearched = animate(noise, true);
  CHECK_FALSE(unsearched.searched);
  CHECK(unsearched.sources == std::vector<std::string>{"model"});
  CHECK(unsearched.costs.empty());
}

TEST_CASE("model.representation=search_offset: a model that adds nothing gives the search's motion",
          "[sample]") {
  // The fixture's fish turning side-on, longer than one window; a model whose output layer is
  // zero predicts x0 = 0, which decodes to its origin.
  const FishTurn turn = fish_turn();
  const skelmo::render::Video& video = turn.video;
  const skelmo::Asset& asset = turn.asset;
  const auto animate = [&](skelmo::Representation representation,
                           const std::vector<cv::Mat>& frames) {
    skelmo::Config config = fixture().config;
    config.model.representation = representation;
    skelmo::model::SkelMoModel model(config.model);
    torch::NoGradGuard no_grad;
    model->out->weight.zero_();
    model->out->bias.zero_();
    model->eval();
    const skelmo::diffusion::GaussianDiffusion diffusion(config.diffusion);
    auto options = sample::GenerateOptions::from(config);
    options.diffusion.steps = 2;
    return sample::animate(*model, diffusion, asset, sample::rest_sample(asset, config), frames,
                           options, config, torch::kCPU);
  };
  const sample::Animation searched = animate(skelmo::Representation::search_offset, video.frames);
  const sample::Animation at_rest = animate(skelmo::Representation::rest_offset, video.frames);
  REQUIRE(searched.searched);
  CHECK_FALSE(at_rest.searched);  // nothing asks for the search
  REQUIRE(searched.generated.windows.size() > 1);
  const auto search = skelmo::fit::search_video(
      asset, sample::rest_sample(asset, fixture().config).rest, video.frames, fixture().config);
  REQUIRE(search.has_value());
  const skelmo::JointPositions expected = skelmo::joint_positions(asset.skeleton, search->motion);
  const skelmo::JointPositions& got = searched.generated.positions[0];
  REQUIRE(got.xyz.size() == expected.xyz.size());
  double worst = 0;
  for (size_t i = 0; i < got.xyz.size(); ++i)
    worst = std::max(worst, double(std::abs(got.xyz[i] - expected.xyz[i])));
  CHECK(worst < 1e-4);
  const double from_search = skelmo::eval::mpjpe(searched.generated.positions[0], video.joints);
  const double from_rest = skelmo::eval::mpjpe(at_rest.generated.positions[0], video.joints);
  INFO("MPJPE from the searched root " << from_search << ", from the rest pose " << from_rest);
  CHECK(from_search < 0.5 * from_rest);

  // Without a plain backdrop there is no search: the rest pose is the origin.
  const std::vector<cv::Mat> noise = noise_like(video.frames);
  const sample::Animation unsearched = animate(skelmo::Representation::search_offset, noise);
  CHECK_FALSE(unsearched.searched);
  CHECK(unsearched.generated.positions[0].xyz ==
        animate(skelmo::Representation::rest_offset, noise).generated.positions[0].xyz);
}

TEST_CASE("skelmo dataset tracks: samples with the clip tracks the sampler reads, resumable",
          "[sample][slow]") {
  TempDir dir;
  skelmo::Config config = fixture().config;
  config.data.shard_size = 4;
  config.data.val_fraction = 0.2;
  skelmo::data::BuildOptions build;
  build.out = dir.path("zoo");
  build.count = 24;
  skelmo::data::build_dataset(config, build);
  const auto source = skelmo::data::Dataset::open(dir.path("zoo"));
  skelmo::data::TrackedDatasetOptions options;
  options.out = dir.path("tracked");
  options.train = -1;
  options.val = 2;
  const skelmo::data::TrackedDatasetReport report =
      skelmo::data::write_tracked_dataset(*source, config, options);
  const auto train = source->indices(skelmo::Split::train);
  const auto val = source->indices(skelmo::Split::val);
  REQUIRE(val.size() >= 2);
  CHECK(report.complete);
  CHECK(report.samples == int64_t(train.size()) + 2);
  CHECK(report.searched + report.untracked == report.samples);
  CHECK(report.searched > 0);
  CHECK(report.untracked > 0);  // the zoo renders a noise backdrop to about 1 in 4

  const auto tracked = skelmo::data::Dataset::open(dir.path("tracked"));
  REQUIRE(int64_t(tracked->samples().size()) == report.samples);
  CHECK(tracked->indices(skelmo::Split::val).size() == 2);
  std::vector<int64_t> chosen = train;
  chosen.insert(chosen.end(), val.begin(), val.begin() + 2);
  for (size_t n = 0; n < chosen.size(); ++n) {
    const skelmo::data::Sample was = source->read(chosen[n]);
    const skelmo::data::Sample s = tracked->read(int64_t(n));
    INFO(s.info.id);
    CHECK(s.info.id == was.info.id);
    CHECK(s.video == was.video);
    CHECK(s.positions == was.positions);
    // The tracks are the sampler's: its root search on the stored frames, where it has a
    // silhouette to search.
    const auto draw = skelmo::data::draw_zoo(was.info, was.num_frames(), was.fps);
    skelmo::Asset asset;
    asset.skeleton = draw.character.skeleton;
    asset.mesh = draw.character.mesh;
    std::vector<cv::Mat> frames;
    for (const auto& jpeg : was.video) frames.push_back(skelmo::data::decode_image(jpeg, "frame"));
    // Through the camera the sample was rendered with.
    const auto camera = skelmo::render::Camera::from_json(was.camera.dump(), was.info.id);
    const auto search = skelmo::fit::search_video(asset, was.rest, frames, config, &camera);
    REQUIRE(s.tracks.empty() == !search.has_value());
    REQUIRE(s.roots.empty() == !search.has_value());
    if (!search) continue;
    const auto expected = skelmo::fit::searched_tracks(*search, asset, was.rest, config);
    const auto stored = torch::tensor(s.tracks).view({s.num_frames(), s.num_joints(), 3});
    CHECK(torch::allclose(stored, expected));
    // And the searched root: the rest pose it moves is the search's motion.
    REQUIRE(s.roots.size() == size_t(s.num_frames() * 12));
    const auto moved =
        skelmo::model::moved_rest(torch::tensor(s.roots).view({1, s.num_frames(), 3, 4}),
                                  torch::tensor(s.rest).view({1, s.num_joints(), 3}),
                                  torch::ones({1, s.num_joints()}, torch::kBool))[0];
    const skelmo::JointPositions searched = skelmo::joint_positions(asset.skeleton, search->motion);
    CHECK(torch::allclose(moved, torch::tensor(searched.xyz).view_as(moved), 0.0, 1e-5));
  }

  // A second run finds every shard finished; other counts are another dataset.
  const auto again = skelmo::data::write_tracked_dataset(*source, config, options);
  CHECK(again.shards_built == 0);
  CHECK(again.shards_skipped == (report.samples + 3) / 4);
  options.val = 1;
  CHECK_THROWS_WITH(skelmo::data::write_tracked_dataset(*source, config, options),
                    Contains("another dataset"));
  options.out = dir.path("more");
  options.val = int64_t(val.size()) + 1;
  CHECK_THROWS_WITH(skelmo::data::write_tracked_dataset(*source, config, options),
                    Contains("--val") && Contains("samples"));
  const Run same = run_skelmo("dataset tracks " + dir.path("zoo") + " -c configs/ci.yaml --out " +
                              dir.path("zoo") + " --train 1");
  CHECK(same.code == 2);
  CHECK_THAT(same.err, Contains("--out is the source dataset"));
  CHECK(count_lines(same.err) == 1);
  skelmo::write_file_atomic(dir.path("file"), "not a folder");
  const Run file = run_skelmo("dataset tracks " + dir.path("zoo") + " -c configs/ci.yaml --out " +
                              dir.path("file") + " --train 1");
  CHECK(file.code == 2);
  CHECK_THAT(file.err, Contains("--out") && Contains("cannot create folder"));
  CHECK(count_lines(file.err) == 1);
}

TEST_CASE("generation is deterministic, one motion per sample, the same whatever K or workers",
          "[sample]") {
  const auto& f = fixture();
  auto loaded = skelmo::train::load_model(f.checkpoint);
  const skelmo::Asset asset = skelmo::import_gltf(f.asset, skelmo::import_options(f.config.data));
  const auto rest = sample::rest_sample(asset, f.config);
  CHECK(rest.num_views() == f.config.data.views);
  CHECK(rest.num_vertices() == f.config.data.vertex_samples);
  std::vector<cv::Mat> frames;
  for (const auto& frame : f.driving.frames) frames.push_back(sample::normalize_frame(frame, 32));
  auto options = sample::GenerateOptions::from(f.config);
  const skelmo::diffusion::GaussianDiffusion diffusion(f.config.diffusion);
  options.diffusion.steps = 3;
  const auto a = sample::generate(*loaded.model, diffusion, rest, frames, options, torch::kCPU);
  const auto b = sample::generate(*loaded.model, diffusion, rest, frames, options, torch::kCPU);
  REQUIRE(a.positions.size() == 1);
  CHECK(a.windows.size() == 2);  // 12 frames, L = 8, overlap 4
  CHECK(a.positions[0].frames == 12);
  CHECK(a.positions[0].joints == asset.skeleton.num_joints());
  CHECK(a.positions[0].xyz == b.positions[0].xyz);
  for (float x : a.positions[0].xyz) REQUIRE(std::isfinite(x));
  {  // windows on two worker threads (one per thread: the CPU's way) give the same motions
    const int threads = at::get_num_threads();
    auto noisy = options;
    noisy.diffusion.eta = 0.5;  // stochastic steps: each window draws from its own generator
    at::set_num_threads(1);
    const auto noisy_one =
        sample::generate(*loaded.model, diffusion, rest, frames, noisy, torch::kCPU);
    at::set_num_threads(2);
    const auto two = sample::generate(*loaded.model, diffusion, rest, frames, options, torch::kCPU);
    const auto noisy_two =
        sample::generate(*loaded.model, diffusion, rest, frames, noisy, torch::kCPU);
    at::set_num_threads(threads);
    CHECK(max_abs_diff(two.positions[0].xyz, a.positions[0].xyz) < 1e-5f);
    CHECK(max_abs_diff(noisy_two.positions[0].xyz, noisy_one.positions[0].xyz) < 1e-5f);
    CHECK(max_abs_diff(noisy_one.positions[0].xyz, a.positions[0].xyz) > 1e-4f);  // eta acts
    CHECK(at::get_num_threads() == threads);
  }

  options.samples = 2;
  options.diffusion.guidance = 2.0;
  const auto two = sample::generate(*loaded.model, diffusion, rest, frames, options, torch::kCPU);
  options.samples = 1;
  const auto guided =
      sample::generate(*loaded.model, diffusion, rest, frames, options, torch::kCPU);
  REQUIRE(two.positions.size() == 2);
  CHECK(max_abs_diff(two.positions[0].xyz, guided.positions[0].xyz) < 1e-5f);
  CHECK(max_abs_diff(two.positions[0].xyz, two.positions[1].xyz) > 1e-3f);
  CHECK(max_abs_diff(guided.positions[0].xyz, a.positions[0].xyz) > 1e-4f);  // guidance acts
  options.seed = 1;
  const auto reseeded =
      sample::generate(*loaded.model, diffusion, rest, frames, options, torch::kCPU);
  CHECK(max_abs_diff(reseeded.positions[0].xyz, guided.positions[0].xyz) > 1e-3f);
}

TEST_CASE("skelmo sample writes an animated GLB, BVH, joints JSON and preview", "[sample]") {
  const auto& f = fixture();
  TempDir dir;
  const std::string out = dir.path("out");
  const Run r = run_skelmo(f.args(out) +
                           " --set sample.steps=3 --set sample.choose_by_silhouette=true"
                           " --set sample.frame_subject=true");
  INFO(r.err);
  REQUIRE(r.code == 0);
  for (const char* file :
       {"animated.glb", "motion.bvh", "joints.json", "preview.mp4", "sample.json"})
    CHECK(fs::exists(out + "/" + file));
  const json record = read_json(out + "/sample.json");
  CHECK(record["frames"] == 12);
  CHECK(record["windows"].size() == 2);
  CHECK(record["steps"] == 3);
  // The fish found in the 48 px video (sample.frame_subject): the crop is the framing's.
  const json& framing = record["video"]["framing"];
  CHECK(framing["subject_found"] == true);
  CHECK(framing["backdrop"] == "borders");
  CHECK(record["video"]["crop"]["side"] == std::lround(framing["crop"]["side"].get<double>()));
  CHECK(record["video"]["size"] == 32);
  for (const char* stage : {"load", "views_features", "search", "sampling", "ik", "export"})
    CHECK(record["seconds"][stage].get<double>() > 0.0);
  // The candidate that explains the video best (sample/animate.h), its costs recorded.
  const json& outputs = record["outputs"];
  CHECK(outputs["searched"] == true);
  REQUIRE(outputs["sources"].size() == 1);
  REQUIRE(outputs["video_costs"].size() == 1);
  const json& costs = outputs["video_costs"][0];
  const double model = costs["model"], searched = costs["model_searched"],
               search = costs["root_search"];
  CHECK(outputs["sources"][0] ==
        (search < f.config.sample.rigid_advantage * std::min(model, searched) ? "root search"
         : searched < model                                                   ? "model searched"
                                                                              : "model"));

  // The GLB re-imports with one clip "skelmo" of the video's 12 frames, with the rest bone
  // lengths (IK), and passes the Khronos validator.
  const skelmo::Asset animated =
      skelmo::import_gltf(out + "/animated.glb", skelmo::import_options(f.config.data));
  REQUIRE(animated.clips.size() == 1);
  CHECK(animated.clips[0].name == "skelmo");
  CHECK(animated.clips[0].frames(24) == 12);
  skelmo::JointPositions played;
  skelmo::sample_clip(animated, 0, 24, &played);
  CHECK(played.frames == 12);
  CHECK(bone_length_error(animated.skeleton, played) < 1e-4f);
  const json report = validate_gltf(out + "/animated.glb");
  INFO(report.dump());
  CHECK(report["numErrors"] == 0);
  CHECK(report["numWarnings"] == 0);

  // joints.json: normalized space, the same frames, the IK joints (the GLB's).
  const json joints = read_json(out + "/joints.json");
  REQUIRE(joints["frames"].size() == 12);
  CHECK(int(joints["frames"][0].size()) == f.skeleton.num_joints());
  CHECK(joints.contains("normalization"));
  CHECK(max_abs_diff(joint_values(joints), played.xyz) < 1e-3f);
  const auto bvh = skelmo::read_bvh_text(read_file(out + "/motion.bvh"), "motion.bvh");
  CHECK(bvh.positions.frames == 12);
  CHECK(max_abs_diff(bvh.positions.xyz, played.xyz) < 1e-3f);

  cv::VideoCapture preview(out + "/preview.mp4");
  REQUIRE(preview.isOpened());
  CHECK(preview.get(cv::CAP_PROP_FRAME_WIDTH) == 3 * 256);
  CHECK(preview.get(cv::CAP_PROP_FRAME_COUNT) == 12);
}

TEST_CASE("skelmo sample animates the FBX and COLLADA rigs of assimp-testmodels",
          "[sample][assimp]") {
  const auto& f = fixture();
  for (const char* file : {"FBX/animation_with_skeleton.fbx", "FBX/huesitos.fbx",
                           "Collada/box_nested_animation.dae", "Collada/lights.dae"}) {
    const std::string path = std::string("/usr/share/assimp/models/") + file;
    if (!fs::exists(path)) {
      WARN(path + ": not installed (apt-get install assimp-testmodels): skipped");
      continue;
    }
    TempDir dir;
    const std::string out = dir.path("out");
    const Run r = run_skelmo("sample --checkpoint " + f.checkpoint + " --asset " + path +
                             " --video " + f.video + " --out " + out + " --set sample.steps=2");
    INFO(path << ": " << r.err);
    REQUIRE(r.code == 0);
    const json record = read_json(out + "/sample.json");
    CHECK(record["frames"] == 12);
    const skelmo::Asset animated = skelmo::import_gltf(out + "/animated.glb");
    CHECK(animated.skeleton.num_joints() == record["asset"]["joints"].get<int>());
    CHECK(animated.clips.size() >= 1);
  }
}

TEST_CASE("skelmo sample: frames folders, --fps, seeds, K samples, raw joints", "[sample]") {
  const auto& f = fixture();
  TempDir dir;
  for (size_t i = 0; i < f.driving.frames.size(); ++i) {
    cv::Mat bgr;
    cv::cvtColor(f.driving.frames[i], bgr, cv::COLOR_RGB2BGR);
    char name[32];
    std::snprintf(name, sizeof name, "frames/%04d.png", int(i));
    fs::create_directories(dir.path("frames"));
    cv::imwrite(dir.path(name), bgr);
  }
  // 12 frames at 12 fps: 23 frames at data.fps = 24, in 5 windows, sampled twice, the first of
  // which is the run with the same seed and one sample.
  const std::string common =
      f.args(dir.path("a"), dir.path("frames")) + " --fps 12 --steps 2 --seed 5 --guidance 1.5";
  const Run one = run_skelmo(common);
  INFO(one.err);
  REQUIRE(one.code == 0);
  const Run two = run_skelmo(f.args(dir.path("b"), dir.path("frames")) +
                             " --fps 12 --steps 2 --seed 5 --guidance 1.5 --samples 2 "
                             "--set sample.ik=false");
  INFO(two.err);
  REQUIRE(two.code == 0);
  const json a = read_json(dir.path("a/sample.json")), b = read_json(dir.path("b/sample.json"));
  CHECK(a["frames"] == 23);
  CHECK(a["windows"].size() == 5);
  CHECK(a["video"]["source_fps_from"] == "--fps");
  CHECK(a["seed"] == 5);
  CHECK(a["guidance"] == 1.5);
  CHECK(b["samples"] == 2);
  CHECK(fs::exists(dir.path("b/samples/1/animated.glb")));
  CHECK(fs::exists(dir.path("b/samples/1/joints.json")));
  CHECK(skelmo::import_gltf(dir.path("a/animated.glb"), skelmo::import_options(f.config.data))
            .clips[0]
            .frames(24) == 23);

  // sample.ik = false: joints.json holds the model's joints (bones stretched by a random model);
  // the IK motion of the same sample (in a) has the rest lengths.
  skelmo::JointPositions raw, solved;
  raw.frames = solved.frames = 23;
  raw.joints = solved.joints = f.skeleton.num_joints();
  raw.xyz = joint_values(read_json(dir.path("b/joints.json")));
  solved.xyz = joint_values(read_json(dir.path("a/joints.json")));
  CHECK(bone_length_error(f.skeleton, solved) < 1e-4f);
  CHECK(bone_length_error(f.skeleton, raw) > 1e-2f);
  CHECK_THAT(b["joints_json"].get<std::string>(), Contains("before IK"));
  // Sample 1 is another draw.
  CHECK(max_abs_diff(joint_values(read_json(dir.path("b/samples/1/joints.json"))), raw.xyz) >
        1e-3f);
}

namespace {

// A folder with sample.json is complete: every file it lists is there and whole. One without is
// incomplete, as its README says. No temporary is counted.
void check_sample_folder(const std::string& out, const skelmo::Config& config) {
  if (!fs::exists(out + "/sample.json")) return;
  const json record = read_json(out + "/sample.json");
  for (const auto& file : record["files"]) {
    const std::string path = out + "/" + file.get<std::string>();
    INFO(path);
    REQUIRE(fs::exists(path));
    if (path.size() > 4 && path.compare(path.size() - 4, 4, ".glb") == 0)
      CHECK_NOTHROW(skelmo::import_gltf(path, skelmo::import_options(config.data)));
    if (path.size() > 5 && path.compare(path.size() - 5, 5, ".json") == 0)
      CHECK_NOTHROW(read_json(path));
    if (path.size() > 4 && path.compare(path.size() - 4, 4, ".mp4") == 0)
      CHECK(cv::VideoCapture(path).get(cv::CAP_PROP_FRAME_COUNT) == record["frames"]);
  }
}

size_t temporaries(const std::string& dir) {
  size_t n = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    n += entry.path().filename().string().find(".tmp") != std::string::npos;
  return n;
}

}  // namespace

TEST_CASE("skelmo sample killed (SIGKILL) at random moments: sample.json only on a whole folder",
          "[sample][faults]") {
  const auto& f = fixture();
  TempDir dir;
  const std::string out = dir.path("out"), args = f.args(out) + " --set sample.steps=3";
  const auto start = std::chrono::steady_clock::now();
  REQUIRE(run_skelmo(args).code == 0);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (const double moment : skelmo::test::random_moments(3, 0.1, seconds)) {
    INFO("killed after " << moment << " of " << seconds << " s");
    skelmo::test::run_skelmo_killed_after(args, moment);
    check_sample_folder(out, f.config);
  }
  REQUIRE(run_skelmo(args).code == 0);
  check_sample_folder(out, f.config);
  CHECK(temporaries(out) == 0);  // a killed run's temporaries go with the next run
}

TEST_CASE("skelmo sample on a full disk: exit 2 naming the file, no sample.json, no temporary",
          "[sample][faults]") {
  const auto& f = fixture();
  TempDir dir;
  const std::string out = dir.path("out");
  const Run r = skelmo::test::run_skelmo_file_limit(f.args(out) + " --set sample.steps=3", 12);
  INFO(r.err);
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Contains("write failed"));
  CHECK(count_lines(r.err) == 1);
  CHECK_FALSE(fs::exists(out + "/sample.json"));
  if (fs::exists(out)) CHECK(temporaries(out) == 0);
}

TEST_CASE("skelmo sample refuses bad input with exit 2, one line, and no output", "[sample]") {
  const auto& f = fixture();
  TempDir dir;
  const std::string out = dir.path("out");

  skelmo::test::GltfBuilder box;  // a mesh without a skin
  const int position = box.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", true, 34962);
  const int indices = box.add_u16({0, 1, 2}, "SCALAR", 34963);
  box.doc["meshes"].push_back(
      {{"primitives", {{{"attributes", {{"POSITION", position}}}, {"indices", indices}}}}});
  box.add_node({{"mesh", 0}, {"name", "box"}});
  const std::string unskinned = box.write(dir.path("box.glb"));
  fs::create_directories(dir.path("empty"));
  const std::string junk = dir.write("junk.mp4", "not a video");
  const std::string args = " --video " + f.video + " --out " + out;

  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {"sample --checkpoint " + f.checkpoint + " --asset " + unskinned + args, "box.glb: no skin"},
      {f.args(out, dir.path("empty")), dir.path("empty") + ": no PNG or JPEG frames"},
      {f.args(out, junk), "junk.mp4: cannot read as a video"},
      {f.args(out) + " --set model.dim=64", "model.dim: the checkpoint has 32, the config has 64"},
      {"sample --checkpoint " + f.checkpoint + " --asset " + f.humanoid + args,
       "more than data.max_joints = 20"},
      {"sample --asset " + f.asset + args, "exactly one of --run DIR and --checkpoint FILE"},
      {f.args(out) + " --yaw nan", "'nan' is not an angle in [-3600, 3600] degrees"},
      {f.args(out) + " --yaw 1e9", "'1e9' is not an angle"},
  };
  for (const Case& c : cases) {
    const Run r = run_skelmo(c.args);
    INFO(c.args << "\n" << r.err);
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Contains(c.message));
    CHECK(count_lines(r.err) == 1);
    CHECK_FALSE(fs::exists(out));
  }

  // The same checks in the library, without a process each.
  sample::SampleRequest request;
  request.checkpoint = f.checkpoint;
  request.asset = f.asset;
  request.video = f.video;
  request.out = out;
  auto bad = request;
  bad.checkpoint = dir.path("none.pt");
  CHECK_THROWS_WITH(sample::load_job(bad), Contains("none.pt"));
  bad.checkpoint = dir.path("empty");
  CHECK_THROWS_WITH(sample::load_job(bad), Contains("has no checkpoint"));
  bad = request;
  bad.out = dir.write("file", "x") + "/sub";
  CHECK_THROWS_WITH(sample::load_job(bad), Contains("cannot create folder"));
  bad = request;
  bad.asset = dir.path("none.glb");
  CHECK_THROWS_WITH(sample::load_job(bad), Contains("none.glb: cannot open file"));
  bad = request;
  bad.flags.guidance = -1;
  CHECK_THROWS_WITH(sample::load_job(bad), Contains("sample.guidance"));
  CHECK_FALSE(fs::exists(out));
  CHECK_NOTHROW(sample::load_job(request));  // the good request, for contrast
  CHECK_FALSE(fs::exists(out));              // loading writes nothing
}
