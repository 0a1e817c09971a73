// skelmo train -c CONFIG [-c OVERLAY ...] [--set k=v ...] --run-dir DIR
//              [--resume | --from CKPT | --weights CKPT]
// Trains the denoiser on data.root; under scripts/train_distributed.sh (or torchrun) as
// data-parallel processes.
#include <memory>

#include "skelmo/cli/commands.h"
#include "skelmo/train/run.h"

namespace skelmo::cli {

void add_train_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "train",
      "train the denoiser on data.root into a run directory (metrics.jsonl, curves.png, "
      "checkpoints/); Ctrl-C saves and exits; data-parallel under scripts/train_distributed.sh");
  auto config = std::make_shared<ConfigOptions>();
  auto options = std::make_shared<train::TrainCommand>();
  config->add_to(command);
  command->add_option("--run-dir", options->run_dir, "the run directory (new, or empty)")
      ->type_name("DIR")
      ->required();
  command->add_flag("--resume", options->resume,
                    "continue the run in --run-dir from its latest checkpoint (its config.yaml "
                    "unless -c is given; train.steps may be raised)");
  command
      ->add_option("--from", options->from,
                   "start the new run from this checkpoint's training state (weights, EMA, "
                   "optimizer, step, data position): a branch that may change all but model.*, "
                   "diffusion.* (but the dropouts) and the data sizes")
      ->type_name("CKPT");
  command
      ->add_option("--weights", options->weights,
                   "start the new run at step 0 from this checkpoint's weights only (its EMA); "
                   "the config may add modules, which start at their initialization")
      ->type_name("CKPT");
  command->callback([config, options] {
    options->files = config->files;
    options->overrides = config->overrides;
    options->argv = command_line();
    train::run_training(*options);
  });
}

}  // namespace skelmo::cli
