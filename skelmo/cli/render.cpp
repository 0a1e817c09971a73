// skelmo render ASSET --anim CLIP --out DIR [--frames 40 --size 256 --view front|side|orbit]:
// a clip of a rigged asset as a driving video (MP4, PNG frames, camera.json, joints.json) and a
// preview (video | skeleton side by side).
#include <memory>

#include "skelmo/asset/gltf_clip.h"
#include "skelmo/asset/import.h"
#include "skelmo/cli/commands.h"
#include "skelmo/core/error.h"
#include "skelmo/core/log.h"
#include "skelmo/render/framing.h"
#include "skelmo/render/preview.h"
#include "skelmo/render/video.h"

namespace skelmo::cli {
namespace {

struct RenderArgs {
  ConfigOptions config;
  std::string asset, anim = "0", out, view = "front";
  int frames = 40, size = 256, supersample = 2;
  bool png = true;
};

void run_render(const RenderArgs& args) {
  const ResolvedConfig resolved = args.config.resolve();
  start_program(resolved.config);
  auto logger = log::get("render");
  const int64_t limit = resolved.config.data.max_render_size;
  if (args.size < 1 || args.size > limit)
    throw InputError("--size: " + std::to_string(args.size) + " must be in [1, " +
                     std::to_string(limit) + "] (data.max_render_size)");
  const Asset asset = import_asset(args.asset, import_options(resolved.config.data));
  const int clip = find_clip(asset, args.anim);
  const Motion motion = sample_clip(asset, clip, float(resolved.config.data.fps));

  render::VideoOptions options;
  options.frames = args.frames;
  options.size = args.size;
  options.view = enum_option<render::View>(args.view, "--view");
  options.render.supersample = args.supersample;
  if (options.view == render::View::front)  // as the protocol's driving videos
    options.fov_y_degrees =
        render::framed_fov_degrees(asset.skeleton.rest_positions(), options.distance);
  const render::Video video = render::render_video(asset.mesh, asset.skeleton, motion, options,
                                                   int(resolved.config.data.max_render_size));
  render::VideoFiles files;
  files.png_frames = args.png;
  render::write_video(args.out, video, asset.skeleton, asset.normalization, files);
  logger->info(
      "{}: clip {} '{}', {} of {} frames at {} fps, {}x{} {} view -> {}/video.mp4{}, "
      "camera.json, joints.json, preview.mp4",
      args.asset, clip, asset.clips[clip].name, video.frames.size(), motion.frames, motion.fps,
      args.size, args.size, args.view, args.out, args.png ? ", frames/" : "");
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto* command =
      app.add_subcommand("render", "render a clip of a rigged asset as a driving video");
  auto args = std::make_shared<RenderArgs>();
  args->config.add_to(command);
  command
      ->add_option("asset", args->asset,
                   "rigged .glb, .gltf, or what Assimp reads (.fbx, .dae, ...)")
      ->required();
  command->add_option("--anim", args->anim, "clip name or index");
  command->add_option("--out", args->out, "output folder")->required();
  command->add_option("--frames", args->frames, "at most this many frames")
      ->check(CLI::Range(1, 100000));
  command->add_option("--size", args->size, "frame side in pixels (1 to data.max_render_size)");
  command->add_option("--view", args->view, "camera")
      ->check(CLI::IsMember(enum_names(render::View{})));
  command->add_option("--supersample", args->supersample, "k x k samples per pixel")
      ->check(CLI::Range(1, 4));
  command->add_flag("!--no-png", args->png, "skip the PNG frames");
  command->callback([args] { run_render(*args); });
}

}  // namespace skelmo::cli
