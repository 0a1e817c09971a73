// skelmo sample (--run DIR | --checkpoint FILE) --asset X.glb --video V.mp4|FRAMES_DIR --out DIR
//   [--steps N] [--seed S] [--samples K] [--guidance G] [--fps F] [--max-frames N] [--yaw DEG]
//   [-c FILE] [--set KEY=VALUE]
// Animates the rigged asset like the thing in the video (paper Sec. 4.4, 5.1, 5.4):
// DIR/animated.glb, motion.bvh, joints.json, preview.mp4, sample.json (skelmo/sample/request.h).
#include <filesystem>
#include <memory>

#include "skelmo/cli/commands.h"
#include "skelmo/core/error.h"
#include "skelmo/sample/request.h"

namespace skelmo::cli {
namespace {

struct SampleArgs {
  ConfigOptions config;
  sample::SampleRequest request;
  std::string run, checkpoint;
  int64_t steps = 0, seed = 0, samples = 0;
  double guidance = 1.0;
  bool no_ema = false;
  CLI::Option *steps_opt = nullptr, *seed_opt = nullptr, *samples_opt = nullptr,
              *guidance_opt = nullptr;
};

void run(SampleArgs& args) {
  if (args.run.empty() == args.checkpoint.empty())
    throw InputError("sample: give exactly one of --run DIR and --checkpoint FILE");
  if (!args.run.empty() && !std::filesystem::is_directory(args.run))
    throw InputError("--run " + args.run + ": not a run directory");
  sample::SampleRequest request = args.request;
  request.checkpoint = args.run.empty() ? args.checkpoint : args.run;
  request.ema = !args.no_ema;
  request.config_files = args.config.files;
  request.overrides = args.config.overrides;
  if (*args.steps_opt) request.flags.steps = args.steps;
  if (*args.seed_opt) request.flags.seed = args.seed;
  if (*args.samples_opt) request.flags.samples = args.samples;
  if (*args.guidance_opt) request.flags.guidance = args.guidance;
  sample::run_sample(request, [](const Config& config) { start_program(config); });
}

}  // namespace

void add_sample_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "sample", "animate a rigged asset like the thing in a driving video (GLB, BVH, JSON, MP4)");
  auto args = std::make_shared<SampleArgs>();
  auto& r = args->request;
  args->config.add_to(command);
  command->add_option("--run", args->run, "run directory (its best.pt, else its latest checkpoint)")
      ->type_name("DIR");
  command->add_option("--checkpoint", args->checkpoint, "checkpoint file")->type_name("FILE");
  command->add_option("--asset", r.asset, "rigged asset with a skin (.glb or .gltf)")->required();
  command
      ->add_option("--video", r.video, "driving video (.mp4, ...) or a folder of PNG/JPEG frames")
      ->required();
  command->add_option("--out", r.out, "output folder (made only when every input is good)")
      ->required();
  args->steps_opt = command->add_option("--steps", args->steps, "denoising steps (sample.steps)");
  args->seed_opt = command->add_option("--seed", args->seed, "seed of the noise (run.seed)");
  args->samples_opt =
      command->add_option("--samples", args->samples, "motions to sample (sample.samples)");
  args->guidance_opt = command->add_option("--guidance", args->guidance,
                                           "classifier-free guidance scale (sample.guidance)");
  command
      ->add_option("--fps", r.video_fps,
                   "input frame rate: of a frames folder (default: data.fps), or instead of a "
                   "video file's own")
      ->check(finite_range(0.0, 1000.0));
  command->add_option("--max-frames", r.max_frames, "use at most this many frames (0 = all)")
      ->check(CLI::Range(0, 1000000));
  command
      ->add_option("--yaw", r.yaw_degrees,
                   "degrees about +Y applied before normalization (asset front not +Z)")
      ->check(angle_degrees());
  command->add_flag("--no-ema", args->no_ema, "use the raw weights, not their EMA");
  command->callback([args] { run(*args); });
}

}  // namespace skelmo::cli
