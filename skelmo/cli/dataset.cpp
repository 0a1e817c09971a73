// skelmo dataset: training data on disk (format: datasets/README.md).
//   skelmo dataset build -c CONFIG --out DIR [--count N] [--assets DIR] [--shard i/n]
//     zoo samples and windows of every skinned clip of the assets, shard by shard; an
//     interrupted build resumes where it stopped (finished shards are kept).
//   skelmo dataset tracks DIR -c CONFIG --out DIR2 [--train N] [--val M] [--shard i/n]
//     the first N train and M val samples of DIR, each with the clip tracks the sampler reads
//     with sample.searched_tracks (sample/dataset_tracks.h); resumes like build
//   skelmo dataset stats DIR --out REPORT_DIR
//     counts per category and motion (stats.md), joints.png, frames.png, characters.png,
//     videos.png
#include <filesystem>
#include <memory>

#include "skelmo/cli/commands.h"
#include "skelmo/core/log.h"
#include "skelmo/data/build.h"
#include "skelmo/data/dataset_tracks.h"
#include "skelmo/data/stats.h"

namespace skelmo::cli {
namespace {

struct BuildArgs {
  ConfigOptions config;
  data::BuildOptions options;
  std::string shard;
};

// --shard i/n -> (i, n); empty: (0, 1).
std::pair<int, int> parse_shard(const std::string& shard) {
  if (shard.empty()) return {0, 1};
  const auto slash = shard.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    const int index = std::stoi(shard.substr(0, slash)), count = std::stoi(shard.substr(slash + 1));
    if (count < 1 || index < 0 || index >= count) throw std::invalid_argument("range");
    return {index, count};
  } catch (const std::exception&) {
    throw InputError("--shard " + shard + ": expected i/n with 0 <= i < n, e.g. 0/4");
  }
}

void run_build(BuildArgs args) {
  const ResolvedConfig resolved = args.config.resolve();
  start_program(resolved.config);
  std::tie(args.options.shard_index, args.options.shard_count) = parse_shard(args.shard);
  const data::BuildReport report = data::build_dataset(resolved.config, args.options);
  log::get("dataset")->info(
      "{}: {} samples; built {} shards, {} were finished already{}; {:.1f} s{}", args.options.out,
      report.samples, report.shards_built, report.shards_skipped,
      report.assets_skipped ? ", " + std::to_string(report.assets_skipped) + " assets skipped"
                            : std::string(),
      report.seconds, report.complete ? "" : " (waiting for other shards)");
}

struct TracksArgs {
  ConfigOptions config;
  std::string dir, shard;
  data::TrackedDatasetOptions options;
};

void run_tracks(TracksArgs args) {
  const ResolvedConfig resolved = args.config.resolve();
  start_program(resolved.config);
  std::tie(args.options.shard_index, args.options.shard_count) = parse_shard(args.shard);
  const auto source = data::Dataset::open(args.dir);
  const data::TrackedDatasetReport report =
      data::write_tracked_dataset(*source, resolved.config, args.options);
  log::get("dataset")->info(
      "{}: {} samples; built {} shards ({} samples searched, {} left to the video's spots), {} "
      "were finished already; {:.1f} s{}",
      args.options.out, report.samples, report.shards_built, report.searched, report.untracked,
      report.shards_skipped, report.seconds, report.complete ? "" : " (waiting for other shards)");
}

struct StatsArgs {
  std::string dir, out;
};

void run_stats(const StatsArgs& args) {
  const auto dataset = data::Dataset::open(args.dir);
  std::error_code ec;
  const bool existed = std::filesystem::exists(args.out, ec);
  data::StatsFiles files;
  try {  // the samples are read while the report is written: a damaged one leaves no half report
    files = data::write_stats(*dataset, args.out);
  } catch (...) {
    if (!existed) std::filesystem::remove_all(args.out, ec);
    throw;
  }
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
      ->check(CLI::Range(int64_t(1), int64_t(100000000)));
  build->add_option("--assets", b->options.assets,
                    "folder of rigged assets to add, every skinned clip (.glb .gltf, and through "
                    "Assimp .fbx .dae .x .smd .md5mesh .ms3d .b3d .iqm)");
  build->add_option("--shard", b->shard, "build only shards s with s % n == i (i/n)");
  build->callback([b] { run_build(*b); });

  auto* tracks = dataset->add_subcommand(
      "tracks",
      "samples of a dataset, with the clip tracks the sampler reads (sample.searched_tracks)");
  auto t = std::make_shared<TracksArgs>();
  t->config.add_to(tracks);
  tracks->add_option("dir", t->dir, "source dataset folder")->required();
  tracks->add_option("--out", t->options.out, "new dataset folder")->required();
  tracks->add_option("--train", t->options.train, "train samples, the first (-1: all)")
      ->check(CLI::Range(int64_t(-1), int64_t(100000000)));
  tracks->add_option("--val", t->options.val, "val samples, the first (-1: all)")
      ->check(CLI::Range(int64_t(-1), int64_t(100000000)));
  tracks->add_option("--shard", t->shard, "write only shards s with s % n == i (i/n)");
  tracks->callback([t] { run_tracks(*t); });

  auto* stats = dataset->add_subcommand("stats", "counts, histograms and a contact sheet");
  auto s = std::make_shared<StatsArgs>();
  stats->add_option("dir", s->dir, "dataset folder")->required();
  stats->add_option("--out", s->out, "report folder")->required();
  stats->callback([s] { run_stats(*s); });
}

}  // namespace skelmo::cli
