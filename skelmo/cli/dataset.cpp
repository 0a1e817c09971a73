// skelmo dataset: training data on disk (format: datasets/README.md).
//   skelmo dataset build -c CONFIG --out DIR [--count N] [--assets GLB_DIR] [--shard i/n]
//     zoo samples and windows of every skinned clip of the assets, shard by shard; an
//     interrupted build resumes where it stopped (finished shards are kept).
//   skelmo dataset stats DIR --out REPORT_DIR
//     counts per category and motion (stats.md), joints.png, frames.png, characters.png,
//     videos.png
#include <memory>

#include "skelmo/cli/commands.h"
#include "skelmo/core/log.h"
#include "skelmo/data/build.h"
#include "skelmo/data/stats.h"

namespace skelmo::cli {
namespace {

struct BuildArgs {
  ConfigOptions config;
  data::BuildOptions options;
  std::string shard;
};

void run_build(BuildArgs args) {
  const ResolvedConfig resolved = args.config.resolve();
  start_program(resolved.config);
  if (!args.shard.empty()) {
    const auto slash = args.shard.find('/');
    try {
      if (slash == std::string::npos) throw std::invalid_argument("no slash");
      size_t used = 0;
      args.options.shard_index = std::stoi(args.shard.substr(0, slash), &used);
      args.options.shard_count = std::stoi(args.shard.substr(slash + 1));
    } catch (const std::exception&) {
      throw InputError("--shard " + args.shard + ": expected i/n, e.g. 0/4");
    }
  }
  const data::BuildReport report = data::build_dataset(resolved.config, args.options);
  log::get("dataset")->info(
      "{}: {} samples; built {} shards, {} were finished already{}; {:.1f} s{}", args.options.out,
      report.samples, report.shards_built, report.shards_skipped,
      report.assets_skipped ? ", " + std::to_string(report.assets_skipped) + " assets skipped"
                            : std::string(),
      report.seconds, report.complete ? "" : " (waiting for other shards)");
}

struct StatsArgs {
  std::string dir, out;
};

void run_stats(const StatsArgs& args) {
  const auto dataset = data::Dataset::open(args.dir);
  const data::StatsFiles files = data::write_stats(*dataset, args.out);
  log::get("dataset")->info("{} samples -> {}, {}, {}, {}, {}", dataset->samples().size(),
                            files.markdown, files.joints_png, files.frames_png, files.sheet_png,
                            files.videos_png);
}

}  // namespace

void add_dataset_command(CLI::App& app) {
  auto* dataset = app.add_subcommand("dataset", "build and inspect training datasets");
  dataset->require_subcommand(1);

  auto* build = dataset->add_subcommand("build", "zoo samples and real assets -> a dataset");
  auto b = std::make_shared<BuildArgs>();
  b->config.add_to(build);
  build->add_option("--out", b->options.out, "dataset folder")->required();
  build->add_option("--count", b->options.count, "zoo samples (default: data.zoo_count)")
      ->check(CLI::Range(int64_t(0), int64_t(100000000)));
  build->add_option("--assets", b->options.assets,
                    "folder of .glb/.gltf rigged assets to add (every skinned clip)");
  build->add_option("--shard", b->shard, "build only shards s with s % n == i (i/n)");
  build->callback([b] { run_build(*b); });

  auto* stats = dataset->add_subcommand("stats", "counts, histograms and a contact sheet");
  auto s = std::make_shared<StatsArgs>();
  stats->add_option("dir", s->dir, "dataset folder")->required();
  stats->add_option("--out", s->out, "report folder")->required();
  stats->callback([s] { run_stats(*s); });
}

}  // namespace skelmo::cli
