#include "skelmo/train/run.h"

#include <filesystem>
#include <thread>

#include "skelmo/core/config_io.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/limits.h"
#include "skelmo/core/log.h"
#include "skelmo/core/machine.h"
#include "skelmo/core/run_dir.h"
#include "skelmo/data/dataset.h"
#include "skelmo/train/checkpoint.h"
#include "skelmo/train/distributed.h"
#include "skelmo/train/interrupt.h"
#include "skelmo/train/source.h"
#include "skelmo/train/trainer.h"

namespace skelmo::train {
namespace {

namespace fs = std::filesystem;

bool allowed_on_resume(const std::string& key) {
  return key.rfind("run.", 0) == 0 && key != "run.seed";
}

bool allowed_on_branch(const std::string& key) {
  return !fixes_the_model(key);
}

// The first key where `given` differs from `run` and `allowed` refuses it, as a sentence
// ending in `rule`; train.steps is always allowed down to the checkpoint's step.
std::string config_mismatch(const Config& run, int64_t step, const Config& given,
                            bool (*allowed)(const std::string&), const std::string& rule) {
  const auto a = flatten(run), b = flatten(given);
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) {
    const auto& key = a[i].first;
    if (key == "train.steps") {
      if (given.train.steps >= step) continue;
      return "train.steps is " + b[i].second + " here, below the checkpoint's step " +
             std::to_string(step);
    }
    if (a[i].second == b[i].second || allowed(key)) continue;
    return key + " is " + b[i].second + " here but " + a[i].second + " in the run; " + rule;
  }
  return "";
}

// Applies run.* to this process (as cli::start_program, per rank): the log level (warnings only
// beside rank 0), the limits, and the threads: run.threads, or the cores shared among the
// processes of this machine. Returns the thread count.
int start_rank(const Config& config, const DistributedEnv& env) {
  log::set_level(env.rank == 0 ? config.run.log_level : LogLevel::warn);
  set_limits(config.run.limits);
  if (config.run.threads > 0 || env.local_world_size <= 1)
    return configure_threads(config.run.threads);
  const int cores = int(std::max(1u, std::thread::hardware_concurrency()));
  return configure_threads(std::max(1, cores / env.local_world_size));
}

}  // namespace

std::string resume_config_mismatch(const Config& run, int64_t step, const Config& given) {
  return config_mismatch(run, step, given, allowed_on_resume,
                         "a resumed run may change only train.steps and run.* other than run.seed");
}

std::string branch_config_mismatch(const Config& run, int64_t step, const Config& given) {
  return config_mismatch(run, step, given, allowed_on_branch,
                         "a run started --from a checkpoint may change all but what fixes the "
                         "model's meaning (model.*, diffusion.* but the dropouts, the data sizes)");
}

void run_training(const TrainCommand& command) {
  const DistributedEnv env = DistributedEnv::from_environment();
  if (command.run_dir.empty()) throw InputError("--run-dir: a folder is needed");
  if (int(command.resume) + int(!command.from.empty()) + int(!command.weights.empty()) > 1)
    throw InputError(
        "--resume, --from and --weights: --resume continues the run in --run-dir, "
        "--from and --weights start a new one; give one of them");
  fs::path dir = fs::path(command.run_dir).lexically_normal();
  if (!dir.has_filename()) dir = dir.parent_path();  // "runs/a/" -> "runs/a"
  std::vector<std::string> files = command.files;
  if (command.resume && files.empty()) {
    if (!fs::exists(dir / "config.yaml"))
      throw InputError("--run-dir " + dir.string() +
                       ": no config.yaml there, so it is not a training run to resume");
    files.push_back((dir / "config.yaml").string());
  }
  ResolvedConfig resolved = load_config(files, command.overrides);
  Config& config = resolved.config;
  // --run-dir chooses the folder; the config records it.
  config.run.dir = dir.has_parent_path() ? dir.parent_path().string() : ".";
  config.run.name = dir.filename().string();
  if (config.train.batch_size < env.world_size)
    throw InputError("train.batch_size: " + std::to_string(config.train.batch_size) +
                     " is below the " + std::to_string(env.world_size) +
                     " processes; each needs at least one sample");

  const int threads = start_rank(config, env);
  auto logger = log::get("train");
  install_interrupt_handler();
  Distributed dist(env, config.train.dist_timeout, resolve_device(config.run.device));

  // Opened before the run directory is made: a bad data.root leaves no half-made run behind.
  auto dataset = data::Dataset::open(config.data.root);
  std::string checkpoint;
  if (command.resume) {
    checkpoint = latest_checkpoint(dir.string());
    if (checkpoint.empty())
      throw InputError("--resume: no checkpoint in " + checkpoint_dir(dir.string()));
    const CheckpointFile file(checkpoint);
    const std::string mismatch = resume_config_mismatch(file.config(), file.state().step, config);
    if (!mismatch.empty()) throw InputError("--resume: " + mismatch + " (" + checkpoint + ")");
    if (dist.is_main()) {
      log::add_file((dir / "skelmo.log").string());
      if (file.config() != config)
        write_file_atomic((dir / "config.yaml").string(),
                          dump_config(config, {"SkelMo train run, resolved config (resumed)"}));
    }
  } else {
    if (!command.from.empty()) {  // checked before the run directory is made
      const CheckpointFile file(command.from);
      if (!file.has_optimizer())
        throw InputError("--from " + command.from +
                         ": an exported model (no optimizer state); give a training checkpoint "
                         "from a run's checkpoints/");
      const std::string mismatch = branch_config_mismatch(file.config(), file.state().step, config);
      if (!mismatch.empty()) throw InputError("--from " + command.from + ": " + mismatch);
    }
    if (!command.weights.empty()) {  // the weights must fit this config's model
      model::SkelMoModel probe(config.model);
      try {
        CheckpointFile(command.weights).load_matching(*probe);
      } catch (const InputError& e) {
        throw InputError("--weights " + command.weights + ": " + e.what());
      }
    }
    if (dist.is_main()) {
      if (fs::exists(dir) && !(fs::is_directory(dir) && fs::is_empty(dir)))
        throw InputError("--run-dir " + dir.string() +
                         ": exists and is not empty; add --resume to continue its run, or choose "
                         "another folder");
      RunDir::create(resolved, "train", command.argv);
    }
  }
  logger->info("{} thread(s), rank {} of {}", threads, env.rank, env.world_size);

  auto source = loader_source(dataset, train_loader_options(config, env.rank, env.world_size));
  auto validation = validation_set(*dataset, config, env.rank, env.world_size);
  logger->info("data {}: {} training batches per epoch, {} validation samples", dataset->dir(),
               source->batches_per_epoch(), validation.total);
  if (validation.total < 2)
    logger->warn("the val split has {} sample: the swapped-video MPJPE needs 2 to swap",
                 validation.total);

  Trainer trainer(config, std::move(source), std::move(validation), dist,
                  dist.is_main() ? dir.string() : "");
  if (!checkpoint.empty()) trainer.resume(checkpoint);
  if (!command.from.empty()) trainer.start_from(command.from);
  if (!command.weights.empty()) trainer.start_from_weights(command.weights);
  const TrainResult result = trainer.run();
  if (result.interrupted)
    throw Interrupted("interrupted at step " + std::to_string(result.step) +
                      "; continue with: skelmo train --run-dir " + dir.string() + " --resume");
  if (!dist.is_main()) return;
  logger->info(
      "done: step {}, best val MPJPE {:.4g} at step {}, {:.0f} s training + {:.0f} s "
      "validation; checkpoints in {}",
      result.step, result.best_mpjpe, result.best_step, result.train_seconds,
      result.validation_seconds, checkpoint_dir(dir.string()));
}

}  // namespace skelmo::train
