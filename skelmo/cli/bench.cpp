// skelmo bench <target>: benchmarks that write their figures into a run directory.
//   matmul: the machine's float32 GEMM rate on 1 thread and on run.threads, the peak against
//           which model benchmarks report their FLOP rate.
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

}  // namespace

void add_bench_command(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "run a benchmark; figures go to a run directory");
  bench->require_subcommand(1);
  auto* matmul = bench->add_subcommand("matmul", "float32 GEMM rate (the machine's peak)");
  auto options = std::make_shared<MatmulOptions>();
  options->config.add_to(matmul);
  matmul->add_option("--sizes", options->sizes, "square matrix sides")->delimiter(',');
  matmul->add_option("--seconds", options->seconds, "time per size")->check(CLI::Range(0.01, 60.0));
  matmul->callback([options] { run_matmul(*options); });

  add_bench_render_command(*bench);
}

}  // namespace skelmo::cli
