// skelmo eval (--run DIR | --checkpoint FILE) [--methods model,static,optimize,search]
//   [--split test] [--limit 100] [--samples K] [--steps N] [--frames 40] [--video-size 192]
//   [-c F] [--set k=v] [--truth-tracks joints|rigid|turn|travel] --out DIR
// skelmo eval --methods static,optimize -c CONFIG --out DIR        (the baselines alone)
// The benchmark protocol of skelmo/eval/evaluate.h: DIR/results.json, results.md, config.yaml.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "skelmo/cli/commands.h"
#include "skelmo/core/config_io.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/log.h"
#include "skelmo/eval/evaluate.h"
#include "skelmo/sample/settings.h"
#include "skelmo/train/checkpoint.h"

namespace skelmo::cli {
namespace {

struct EvalArgs {
  ConfigOptions config;
  std::string run, checkpoint, out, split, source, truth_tracks, renderer = "skelmo";
  int64_t limit = 0, samples = 0, steps = 0;
  eval::EvalOptions options;
};

void run_eval(EvalArgs& args) {
  if (!args.run.empty() && !args.checkpoint.empty())
    throw InputError("eval: give one of --run DIR and --checkpoint FILE, not both");
  if (!args.run.empty() && !std::filesystem::is_directory(args.run))
    throw InputError("--run " + args.run + ": not a run directory");
  std::vector<std::string> overrides = args.config.overrides;
  if (!args.split.empty()) overrides.push_back("eval.split=" + args.split);
  if (!args.source.empty()) overrides.push_back("eval.source=" + args.source);
  if (args.limit > 0) overrides.push_back("eval.limit=" + std::to_string(args.limit));
  if (args.samples > 0) overrides.push_back("eval.samples=" + std::to_string(args.samples));
  if (args.steps > 0) overrides.push_back("eval.steps=" + std::to_string(args.steps));
  args.options.checkpoint = args.run.empty() ? args.checkpoint : args.run;
  for (auto mode : {eval::TruthTracks::joints, eval::TruthTracks::rigid, eval::TruthTracks::turn,
                    eval::TruthTracks::travel})
    if (args.truth_tracks == eval::to_string(mode)) args.options.truth_tracks = mode;
  enum_from_string(args.renderer, args.options.renderer);  // checked by CLI11
  ResolvedConfig resolved;
  if (args.options.checkpoint.empty()) {
    ConfigOptions layers = args.config;
    layers.overrides = overrides;
    resolved = layers.resolve();
  } else {  // the checkpoint's config is the base, as for skelmo sample
    const train::LoadedModel loaded = train::load_model(args.options.checkpoint);
    resolved =
        sample::resolve_sample_config(loaded.config, loaded.path, args.config.files, overrides, {});
  }
  start_program(resolved.config);
  const nlohmann::json results = eval::evaluate(resolved.config, args.options, args.out);
  std::string line = "skelmo eval:";
  for (const std::string& arg : command_line()) line += " " + arg;
  write_file_atomic(args.out + "/config.yaml", dump_config(resolved.config, {line}));
  std::printf("%s", eval::results_table(results).c_str());
  log::get("eval")->info("{} cases -> {}/results.json, results.md", results["cases"].size(),
                         args.out);
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "eval",
      "the benchmark protocol: MPJPE, Chamfer and vertex metrics of the model and the "
      "baselines on a fixed list of test cases");
  auto args = std::make_shared<EvalArgs>();
  args->config.add_to(command);
  command->add_option("--run", args->run, "run directory (its best.pt, else its latest checkpoint)")
      ->type_name("DIR");
  command->add_option("--checkpoint", args->checkpoint, "checkpoint file")->type_name("FILE");
  command->add_option("--out", args->out, "output folder (results.json, results.md)")->required();
  command->add_option("--methods", args->options.methods, "model, static, optimize, search")
      ->delimiter(',');
  command->add_option("--split", args->split, "test or val (eval.split)");
  command->add_option("--source", args->source,
                      "zoo, or real: the imported characters of eval.real_root (eval.source)");
  command->add_option("--limit", args->limit, "cases (eval.limit)")->check(CLI::Range(1, 1000000));
  command->add_option("--samples", args->samples, "samples per case (eval.samples)")
      ->check(CLI::Range(1, 1000));
  command->add_option("--steps", args->steps, "DDIM steps (eval.steps)")
      ->check(CLI::Range(1, 100000));
  command->add_option("--frames", args->options.frames, "video frames per case")
      ->check(CLI::Range(2, 40));
  command->add_option("--video-size", args->options.video_size, "rendered video side in pixels")
      ->check(CLI::Range(32, 1024));
  command
      ->add_option("--framing", args->options.framing,
                   "the video frames this many times the protocol's extent (2: the subject half "
                   "as tall), rendered at as many times --video-size")
      ->check(finite_range(1.0, 8.0));
  command
      ->add_option("--heading", args->options.heading,
                   "degrees the whole motion is turned about the vertical before rendering, as "
                   "a camera that far around sees it (90: its right side); the truth is turned")
      ->check(CLI::Range(-180.0, 180.0));
  command
      ->add_option("--renderer", args->renderer,
                   "who renders the videos: skelmo (the protocol's camera), or blender (a camera "
                   "per case 1.5-4 away, 35-85 mm, not framed on the character; needs "
                   "scripts/setup.sh --bench)")
      ->check(CLI::IsMember(enum_names(eval::Renderer{})));
  command
      ->add_option("--optimize-iterations", args->options.optimize_iterations,
                   "the optimization baseline's steps")
      ->check(CLI::Range(1, 100000));
  command->add_flag("--rerig", args->options.rerig,
                    "also animate each mesh re-rigged with sparser chains (Table 3)");
  command
      ->add_option("--truth-tracks", args->truth_tracks,
                   "diagnostic, not a method: the model's clip tracks made from the true motion "
                   "(joints: each joint's projection; rigid: the rest turned and moved as the "
                   "truth; turn: turned only; travel: moved only)")
      ->check(CLI::IsMember({"joints", "rigid", "turn", "travel"}));
  command->callback([args] { run_eval(*args); });
}

}  // namespace skelmo::cli
