// skelmo bench data: the dataset builder's rate, and the loader against the training step that
// consumes its batches, measured in one run on the same cores.
//   build:  --count zoo samples with the config's data sizes (the paper-scale 20k estimated)
//   loader: training batches (random crops, augmentation as configured), read and collated
//   step:   forward + backward + AdamW of the configured model on those batches
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "skelmo/cli/commands.h"
#include "skelmo/core/files.h"
#include "skelmo/core/log.h"
#include "skelmo/core/run_dir.h"
#include "skelmo/core/stopwatch.h"
#include "skelmo/data/build.h"
#include "skelmo/data/loader.h"
#include "skelmo/diffusion/gaussian.h"
#include "skelmo/model/denoiser.h"

namespace skelmo::cli {
namespace {

struct DataBenchOptions {
  ConfigOptions config;
  int64_t count = 200, batches = 20, steps = 3;
};

void run_data(const DataBenchOptions& options) {
  const ResolvedConfig resolved = options.config.resolve();
  const Config& config = resolved.config;
  const int threads = start_program(config);
  const RunDir dir = RunDir::create(resolved, "bench-data", command_line());
  auto logger = log::get("bench");
  const std::string dataset_dir = dir.file("dataset");

  data::BuildOptions build;
  build.out = dataset_dir;
  build.count = options.count;
  auto start = Clock::now();
  data::build_dataset(config, build);
  const double build_seconds = seconds_since(start), rate = double(options.count) / build_seconds;

  const auto dataset = data::Dataset::open(dataset_dir);
  data::LoaderOptions loader_options;
  loader_options.batch_size = config.train.batch_size;
  loader_options.batch = data::BatchOptions::training(config.data);
  loader_options.workers = 0;  // timed in this thread: the workers' cost per batch
  data::Loader loader(dataset, loader_options);
  std::vector<data::Batch> batches;
  start = Clock::now();
  for (int64_t i = 0; i < options.batches; ++i) {
    data::Batch batch = loader.next();
    if (int64_t(batches.size()) < options.steps) batches.push_back(std::move(batch));
  }
  const double batch_seconds = seconds_since(start) / double(options.batches);

  model::SkelMoModel model(config.model);
  const diffusion::GaussianDiffusion diffusion(config.diffusion);
  torch::optim::AdamW optimizer(model->parameters(), torch::optim::AdamWOptions(config.train.lr));
  double step_seconds = 0;
  for (size_t i = 0; i <= batches.size() && !batches.empty(); ++i) {
    const data::Batch& batch = batches[i % batches.size()];
    const auto step_start = Clock::now();
    const model::Condition cond = model->condition(batch.inputs);
    const diffusion::DenoiseFn fn = [&](const torch::Tensor& x_t, const torch::Tensor& t,
                                        const torch::Tensor& drop) {
      return model->forward(x_t, t, batch.inputs, cond, drop);
    };
    const auto loss = diffusion.loss(fn, model->encode_motion(batch.motion, cond),
                                     model::SkelMoModelImpl::motion_mask(batch.inputs));
    optimizer.zero_grad();
    loss.backward();
    optimizer.step();
    if (i > 0) step_seconds += seconds_since(step_start);  // the first step warms up
  }
  step_seconds /= double(std::max<size_t>(1, batches.size()));

  char text[1024];
  std::snprintf(text, sizeof text,
                "| measure | value |\n|---|---|\n"
                "| build: %ld samples (%ld frames of %ld px, %ld views of %ld px) | %.1f s = "
                "%.1f samples/s |\n"
                "| build estimate: 2,000 samples | %.1f min |\n"
                "| build estimate: 20,000 samples (paper scale) | %.1f min |\n"
                "| loader: one batch of %ld on one thread | %.3f s |\n"
                "| training step on %d threads | %.3f s |\n"
                "| loader speed / training consumption | %.1fx |\n",
                long(options.count), long(config.data.frames), long(config.data.image_size),
                long(config.data.views), long(config.data.view_size), build_seconds, rate,
                2000.0 / rate / 60.0, 20000.0 / rate / 60.0, long(config.train.batch_size),
                batch_seconds, threads, step_seconds, step_seconds / batch_seconds);
  const nlohmann::json results = {{"benchmark", "data"},
                                  {"threads", threads},
                                  {"build_samples", options.count},
                                  {"build_seconds", build_seconds},
                                  {"build_samples_per_second", rate},
                                  {"estimate_2000_seconds", 2000.0 / rate},
                                  {"estimate_20000_seconds", 20000.0 / rate},
                                  {"batch_size", config.train.batch_size},
                                  {"loader_seconds_per_batch", batch_seconds},
                                  {"train_step_seconds", step_seconds},
                                  {"loader_over_step", step_seconds / batch_seconds}};
  write_file_atomic(dir.file("results.json"), results.dump(2) + "\n");
  write_file_atomic(dir.file("results.md"), text);
  std::printf("%s", text);
  logger->info("results in {}", dir.file("results.json"));
}

}  // namespace

void add_bench_data_command(CLI::App& bench) {
  auto* command = bench.add_subcommand(
      "data", "dataset build rate, and loader batches against the training step");
  auto options = std::make_shared<DataBenchOptions>();
  options->config.add_to(command);
  command->add_option("--count", options->count, "zoo samples to build")
      ->check(CLI::Range(int64_t(1), int64_t(1000000)));
  command->add_option("--batches", options->batches, "loader batches timed")
      ->check(CLI::Range(int64_t(1), int64_t(100000)));
  command->add_option("--steps", options->steps, "training steps timed")
      ->check(CLI::Range(int64_t(1), int64_t(1000)));
  command->callback([options] { run_data(*options); });
}

}  // namespace skelmo::cli
