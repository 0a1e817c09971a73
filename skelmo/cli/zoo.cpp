// skelmo zoo: the procedural zoo's characters and motions, for looking at and for using as
// built-in assets.
//   skelmo zoo sample [--family F] [--motion M] [--seed S] [--frames N] [--size P] --out DIR
//     DIR/character.glb  the rigged, textured character with the motion as its clip
//     DIR/video.mp4, frames/, camera.json, joints.json  its front-view driving video
//     DIR/preview.mp4  the video beside the skeleton
//   skelmo zoo sheet [--seed S] [--per-family K] [--size P] --out FILE.png
//     a contact sheet of K characters of every family
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <memory>

#include "skelmo/asset/gltf_build.h"
#include "skelmo/asset/gltf_export.h"
#include "skelmo/cli/commands.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/log.h"
#include "skelmo/render/framing.h"
#include "skelmo/render/preview.h"
#include "skelmo/render/skinned.h"
#include "skelmo/render/video.h"
#include "skelmo/render/views.h"
#include "skelmo/zoo/motion.h"

namespace skelmo::cli {
namespace {

struct SampleArgs {
  ConfigOptions config;
  std::string family = "quadruped", motion, out;
  uint64_t seed = 0;
  int frames = 40, size = 256;
};

void run_sample(const SampleArgs& args) {
  const ResolvedConfig resolved = args.config.resolve();
  start_program(resolved.config);
  auto logger = log::get("zoo");
  const auto family = enum_option<zoo::Family>(args.family, "--family");
  const zoo::Character character = zoo::make_character(family, args.seed);
  const auto& library = zoo::motions_for(family);
  const zoo::MotionKind kind =
      args.motion.empty() ? library.front() : enum_option<zoo::MotionKind>(args.motion, "--motion");
  const Motion motion =
      zoo::make_motion(character, kind, args.seed, args.frames, float(resolved.config.data.fps));

  render::VideoOptions video_options;
  video_options.frames = args.frames;
  video_options.size = args.size;
  video_options.render.supersample = 2;
  video_options.fov_y_degrees =
      render::framed_fov_degrees(character.skeleton.rest_positions(), video_options.distance);
  const render::Video video =
      render::render_video(character.mesh, character.skeleton, motion, video_options,
                           int(resolved.config.data.max_render_size));
  // Written once the video is rendered: a refused one leaves no folder.
  create_directories_or_throw(args.out, "--out");
  const Asset asset = make_asset(character.name, character.skeleton, character.mesh);
  GlbExportOptions glb;
  glb.clip_name = to_string(kind);
  export_glb(asset, motion, args.out + "/character.glb", glb);
  render::write_video(args.out, video, character.skeleton, asset.normalization);
  logger->info(
      "{} ({}, seed {}): {} joints, {} triangles, motion {} of {} frames -> {}/character.glb, "
      "video.mp4, frames/, camera.json, joints.json, preview.mp4",
      character.name, args.family, args.seed, character.skeleton.num_joints(),
      character.mesh.faces.size(), to_string(kind), motion.frames, args.out);
}

struct SheetArgs {
  ConfigOptions config;
  std::string out;
  uint64_t seed = 0;
  int per_family = 3, size = 192;
};

void run_sheet(const SheetArgs& args) {
  const ResolvedConfig resolved = args.config.resolve();
  start_program(resolved.config);
  std::vector<cv::Mat> images;
  std::vector<std::string> labels;
  // A three-quarter view from the front left and a little above, so limbs do not hide each other.
  const render::Camera camera =
      render::Camera::look_at({1.2f, 0.6f, 1.5f}, Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitY(),
                              45.0f, args.size, args.size);
  render::RenderOptions options;
  options.supersample = 2;
  for (const auto& name : enum_names(zoo::Family{}))
    for (int k = 0; k < args.per_family; ++k) {
      const zoo::Character c =
          zoo::make_character(enum_option<zoo::Family>(name, "family"), args.seed + k);
      images.push_back(render::render(render::to_render_mesh(c.mesh), camera, options).rgb.clone());
      labels.push_back(name + " " + std::to_string(c.skeleton.num_joints()) + "j");
    }
  cv::Mat bgr;
  cv::cvtColor(render::contact_sheet(images, args.per_family * 2, args.size, labels), bgr,
               cv::COLOR_RGB2BGR);
  std::vector<uchar> png;
  cv::imencode(".png", bgr, png);
  write_file_atomic(args.out, std::string(png.begin(), png.end()));
  log::get("zoo")->info("{} characters of {} families -> {}", images.size(),
                        enum_names(zoo::Family{}).size(), args.out);
}

}  // namespace

void add_zoo_command(CLI::App& app) {
  auto* zoo = app.add_subcommand("zoo", "procedural characters and motions");
  zoo->require_subcommand(1);

  auto* sample =
      zoo->add_subcommand("sample", "one character with one motion: GLB, driving video, preview");
  auto s = std::make_shared<SampleArgs>();
  s->config.add_to(sample);
  sample->add_option("--family", s->family, "morphology family")
      ->check(CLI::IsMember(enum_names(zoo::Family{})));
  sample->add_option("--motion", s->motion, "motion kind (default: the family's first)");
  sample->add_option("--seed", s->seed, "seed of every random choice")
      ->check(CLI::NonNegativeNumber);  // "-1" would wrap to 2^64 - 1
  sample->add_option("--frames", s->frames, "frames")->check(CLI::Range(1, 10000));
  sample->add_option("--size", s->size, "video frame side in pixels")->check(CLI::Range(16, 4096));
  sample->add_option("--out", s->out, "output folder")->required();
  sample->callback([s] { run_sample(*s); });

  auto* sheet = zoo->add_subcommand("sheet", "a contact sheet of every family");
  auto h = std::make_shared<SheetArgs>();
  h->config.add_to(sheet);
  sheet->add_option("--seed", h->seed, "seed of the first character of each family")
      ->check(CLI::NonNegativeNumber);
  sheet->add_option("--per-family", h->per_family, "characters per family")
      ->check(CLI::Range(1, 20));
  sheet->add_option("--size", h->size, "cell side in pixels")->check(CLI::Range(32, 1024));
  sheet->add_option("--out", h->out, "PNG file")->required();
  sheet->callback([h] { run_sheet(*h); });
}

}  // namespace skelmo::cli
