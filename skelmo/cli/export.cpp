// skelmo export --run DIR | --checkpoint FILE --out model.pt [--no-ema] [-c FILE] [--set KEY=VALUE]
// Writes a checkpoint for sampling and evaluation only (the EMA weights, the config and the step;
// no optimizer state): what a run hands to users, e.g. the demo's bundled model. -c and --set
// layer sampling settings over the checkpoint's config, under the sampler's rules (what the model
// depends on stays), so that the exported model samples as chosen on val by default.
#include <filesystem>
#include <memory>

#include "skelmo/cli/commands.h"
#include "skelmo/core/error.h"
#include "skelmo/core/log.h"
#include "skelmo/sample/settings.h"
#include "skelmo/train/checkpoint.h"

namespace skelmo::cli {
namespace {

struct ExportArgs {
  std::string run, checkpoint, out;
  bool no_ema = false;
  ConfigOptions sampling;  // layered over the checkpoint's config
};

void run_export(const ExportArgs& args) {
  if (args.run.empty() == args.checkpoint.empty())
    throw InputError("export: give exactly one of --run DIR and --checkpoint FILE");
  if (!args.run.empty() && !std::filesystem::is_directory(args.run))
    throw InputError("--run " + args.run + ": not a run directory");
  const std::filesystem::path folder = std::filesystem::path(args.out).parent_path();
  if (!folder.empty() && !std::filesystem::is_directory(folder))  // before reading the checkpoint
    throw InputError("--out " + args.out + ": no folder '" + folder.string() + "'");
  train::LoadedModel loaded =
      train::load_model(args.run.empty() ? args.checkpoint : args.run, !args.no_ema);
  loaded.config = sample::resolve_sample_config(loaded.config, loaded.path, args.sampling.files,
                                                args.sampling.overrides, {})
                      .config;  // the checkpoint's as it is without -c and --set
  train::export_model(loaded, args.out);
  log::get("export")->info("{} (step {}, {} weights) -> {} ({:.1f} MB)", loaded.path, loaded.step,
                           args.no_ema ? "raw" : "EMA", args.out,
                           double(std::filesystem::file_size(args.out)) / 1e6);
}

}  // namespace

void add_export_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "export", "write a checkpoint's weights and config for sampling and evaluation only");
  auto args = std::make_shared<ExportArgs>();
  command->add_option("--run", args->run, "run directory (its best.pt, else its latest checkpoint)")
      ->type_name("DIR");
  command->add_option("--checkpoint", args->checkpoint, "checkpoint file")->type_name("FILE");
  command->add_option("--out", args->out, "the file to write (.pt)")->required();
  command->add_flag("--no-ema", args->no_ema, "export the raw weights, not their EMA");
  args->sampling.add_to(command);
  command->callback([args] { run_export(*args); });
}

}  // namespace skelmo::cli
