// skelmo bench <target>: benchmarks that write their figures into a run directory.
//   matmul: the machine's float32 GEMM rate on 1 thread and on run.threads, the peak against
//           which model benchmarks report their FLOP rate.
//   model:  forward + backward time of one training step of the configured model on a synthetic
//           batch, split by part, with the FLOP rate against the matmul peak measured in the same
//           run.
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "skelmo/cli/commands.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/log.h"
#include "skelmo/core/machine.h"
#include "skelmo/core/progress.h"
#include "skelmo/core/run_dir.h"
#include "skelmo/model/benchmark.h"

namespace skelmo::cli {
namespace {

struct MatmulOptions {
  ConfigOptions config;
  std::vector<int64_t> sizes = {128, 256, 512, 1024};
  double seconds = 0.5;
};

void run_matmul(const MatmulOptions& options) {
  const ResolvedConfig resolved = options.config.resolve();
  const int threads = start_program(resolved.config);
  for (int64_t n : options.sizes)
    if (n < 1 || n > 8192)
      throw InputError("--sizes: " + std::to_string(n) + " must be in [1, 8192]");
  const RunDir dir = RunDir::create(resolved, "bench-matmul", command_line());
  auto logger = log::get("bench");
  logger->info("float32 matmul on 1 and {} threads, {} s per size, BLAS {}", threads,
               options.seconds, blas_library());

  std::vector<int> thread_counts = {1};
  if (threads > 1) thread_counts.push_back(threads);
  nlohmann::json rows = nlohmann::json::array();
  std::ostringstream table;
  table << "| n | threads | ms per matmul | GFLOP/s |\n|---|---|---|---|\n";
  double peak = 0.0;
  Progress progress("matmul", int64_t(options.sizes.size() * thread_counts.size()));
  for (int t : thread_counts) {
    configure_threads(t);
    for (int64_t n : options.sizes) {
      const MatmulRate rate = measure_matmul(n, options.seconds);
      peak = std::max(peak, rate.gflops);
      rows.push_back({{"n", n},
                      {"threads", rate.threads},
                      {"gflops", rate.gflops},
                      {"ms_per_matmul", rate.seconds_per_matmul * 1e3}});
      char line[128];
      std::snprintf(line, sizeof line, "| %ld | %d | %.3f | %.1f |\n", long(n), rate.threads,
                    rate.seconds_per_matmul * 1e3, rate.gflops);
      table << line;
      progress.advance();
    }
  }
  progress.finish();
  configure_threads(threads);

  const nlohmann::json results = {
      {"benchmark", "matmul"}, {"blas", blas_library()}, {"peak_gflops", peak}, {"rows", rows}};
  write_file_atomic(dir.file("results.json"), results.dump(2) + "\n");
  write_file_atomic(dir.file("results.md"), table.str());
  std::printf("%s", table.str().c_str());
  logger->info("peak {:.1f} GFLOP/s; results in {}", peak, dir.file("results.json"));
  if (peak < 20.0)
    logger->warn(
        "this looks like the reference BLAS (30x slower); scripts/setup.sh selects "
        "OpenBLAS-OpenMP");
}

struct ModelOptions {
  ConfigOptions config;
  int64_t steps = 5, joints = 24, batch = 0;
};

void run_model(const ModelOptions& options) {
  const ResolvedConfig resolved = options.config.resolve();
  const Config& config = resolved.config;
  const int threads = start_program(config);
  const RunDir dir = RunDir::create(resolved, "bench-model", command_line());
  auto logger = log::get("bench");
  model::BenchmarkOptions bench;
  bench.steps = options.steps;
  bench.dims = model::cost_dims(config);
  bench.dims.joints = options.joints;
  if (options.batch > 0) bench.dims.batch = options.batch;
  const auto& d = bench.dims;
  logger->info("model step on {} threads: B={} L={} J={} image {} views {}x{} V={}, {} steps",
               threads, d.batch, d.frames, d.joints, d.image, d.views, d.view_size, d.vertices,
               options.steps);
  // The peak before and after: the better one, since other processes only slow it down.
  MatmulRate peak = measure_matmul(1024, 1.0);
  const model::ModelBenchmark result = model::benchmark_model(config, bench);
  const MatmulRate after = measure_matmul(1024, 1.0);
  if (after.gflops > peak.gflops) peak = after;
  const double step = result.step_seconds();
  const double rate = result.step_flops / step * 1e-9;

  nlohmann::json parts = nlohmann::json::array();
  std::ostringstream table;
  char line[256];
  std::snprintf(line, sizeof line,
                "step %.3f s (forward %.3f, backward %.3f, AdamW %.3f); %.2f GFLOP per step, "
                "%.1f GFLOP/s = %.0f%% of the %.1f GFLOP/s matmul peak; %ld parameters\n\n",
                step, result.forward_seconds, result.backward_seconds, result.optimizer_seconds,
                result.step_flops * 1e-9, rate, 100.0 * rate / peak.gflops, peak.gflops,
                long(result.parameters));
  table << line << "| part (fwd+bwd, alone) | ms | share of step | GFLOP | GFLOP/s |\n"
        << "|---|---|---|---|---|\n";
  double parts_seconds = 0.0;
  for (const auto& p : result.parts) {
    parts_seconds += p.seconds;
    std::snprintf(line, sizeof line, "| %s | %.1f | %.0f%% | %.3f | %.1f |\n", p.name.c_str(),
                  p.seconds * 1e3, 100.0 * p.seconds / step, p.flops * 1e-9,
                  p.seconds > 0 ? p.flops / p.seconds * 1e-9 : 0.0);
    table << line;
    parts.push_back({{"name", p.name}, {"seconds", p.seconds}, {"flops", p.flops}});
  }
  std::snprintf(line, sizeof line, "| rest (norms, copies, loss, AdamW) | %.1f | %.0f%% | | |\n",
                (step - parts_seconds) * 1e3, 100.0 * (step - parts_seconds) / step);
  table << line;
  const nlohmann::json results = {{"benchmark", "model"},
                                  {"threads", threads},
                                  {"dims", model::to_json(d)},
                                  {"parameters", result.parameters},
                                  {"step_seconds", step},
                                  {"forward_seconds", result.forward_seconds},
                                  {"backward_seconds", result.backward_seconds},
                                  {"optimizer_seconds", result.optimizer_seconds},
                                  {"step_flops", result.step_flops},
                                  {"gflops", rate},
                                  {"peak_gflops", peak.gflops},
                                  {"blas", blas_library()},
                                  {"parts", parts}};
  write_file_atomic(dir.file("results.json"), results.dump(2) + "\n");
  write_file_atomic(dir.file("results.md"), table.str());
  std::printf("%s", table.str().c_str());
  logger->info("step {:.3f} s, {:.1f} GFLOP/s of {:.1f} peak; results in {}", step, rate,
               peak.gflops, dir.file("results.json"));
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "run a benchmark; figures go to a run directory");
  bench->require_subcommand(1);
  auto* matmul = bench->add_subcommand("matmul", "float32 GEMM rate (the machine's peak)");
  auto options = std::make_shared<MatmulOptions>();
  options->config.add_to(matmul);
  matmul->add_option("--sizes", options->sizes, "square matrix sides")->delimiter(',');
  matmul->add_option("--seconds", options->seconds, "time per size")
      ->check(finite_range(0.01, 60.0));
  matmul->callback([options] { run_matmul(*options); });

  auto* model = bench->add_subcommand(
      "model", "training-step time of the configured model, by part, with its FLOP rate");
  auto model_options = std::make_shared<ModelOptions>();
  model_options->config.add_to(model);
  model->add_option("--steps", model_options->steps, "timed steps")->check(CLI::Range(1, 1000));
  model->add_option("--joints", model_options->joints, "joints per skeleton")
      ->check(CLI::Range(1, 1024));
  model->add_option("--batch", model_options->batch, "batch size; 0 = train.batch_size")
      ->check(CLI::Range(0, 65536));
  model->callback([model_options] { run_model(*model_options); });

  add_bench_render_command(*bench);
  add_bench_data_command(*bench);
}

}  // namespace skelmo::cli
