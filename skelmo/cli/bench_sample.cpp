// skelmo bench sample [-c configs/small.yaml] [--joints 24] [--triangles N] [--frames 40]
// [--steps 10,50] [--optimize]: the sampler's wall time by stage (load, views + features, search,
// sampling, IK, export) for a zoo humanoid (or the procedural worm) and a driving video, and the
// optimization baseline's on the same case, with a randomly initialized model of the configured
// size (the weights do not change the time), written into a run directory
// (skelmo/sample/benchmark.h).
#include <cstdio>
#include <memory>

#include "skelmo/cli/commands.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/log.h"
#include "skelmo/core/machine.h"
#include "skelmo/core/run_dir.h"
#include "skelmo/sample/benchmark.h"

namespace skelmo::cli {
namespace {

struct SampleBenchArgs {
  ConfigOptions config;
  sample::SamplerBenchmarkOptions options;
};

void run_bench_sample(const SampleBenchArgs& args) {
  const ResolvedConfig resolved = args.config.resolve();
  for (int64_t n : args.options.steps)
    if (n < 1 || n > resolved.config.diffusion.steps)
      throw InputError("--steps: " + std::to_string(n) + " must be in [1, " +
                       std::to_string(resolved.config.diffusion.steps) + "] (diffusion.steps)");
  start_program(resolved.config);
  const RunDir dir = RunDir::create(resolved, "bench-sample", command_line());
  const sample::SamplerBenchmark result =
      sample::benchmark_sampler(resolved.config, args.options, dir.path());
  nlohmann::json results = result.to_json();
  results["blas"] = blas_library();
  results["weights"] = "random initialization (timing only)";
  const std::string table = result.table();
  write_file_atomic(dir.file("results.json"), results.dump(2) + "\n");
  write_file_atomic(dir.file("results.md"), table);
  std::printf("%s", table.c_str());
  log::get("bench")->info("{} joints, {} vertices, {} frames in {} windows; results in {}",
                          result.joints, result.vertices, result.frames, result.windows,
                          dir.file("results.json"));
}

}  // namespace

void add_bench_sample_command(CLI::App& bench) {
  auto* command =
      bench.add_subcommand("sample", "sampler wall time by stage at several DDIM step counts");
  auto args = std::make_shared<SampleBenchArgs>();
  args->config.add_to(command);
  command->add_option("--joints", args->options.joints, "joints of the zoo humanoid (closest)")
      ->check(CLI::Range(2, 1024));
  command
      ->add_option("--triangles", args->options.triangles,
                   "the procedural worm of --joints joints and about this many triangles "
                   "(0: the zoo humanoid)")
      ->check(CLI::Range(0, 2000000));
  command->add_flag("--optimize", args->options.optimize,
                    "also time the optimization baseline on the same case");
  command->add_option("--frames", args->options.frames, "driving-video frames")
      ->check(CLI::Range(1, 10000));
  command->add_option("--steps", args->options.steps, "DDIM step counts")->delimiter(',');
  command->callback([args] { run_bench_sample(*args); });
}

}  // namespace skelmo::cli
