#include "skelmo/data/dataset_tracks.h"

#include <filesystem>

#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/log.h"
#include "skelmo/core/progress.h"
#include "skelmo/core/stopwatch.h"
#include "skelmo/data/build.h"
#include "skelmo/fit/video_search.h"

namespace skelmo::data {
namespace {

namespace fs = std::filesystem;

// The first `count` samples of `split` (-1: all of them).
std::vector<int64_t> chosen(const data::Dataset& source, Split split, int64_t count) {
  std::vector<int64_t> indices = source.indices(split);
  if (count > int64_t(indices.size()))
    throw InputError(source.dir() + ": --" + to_string(split) + " " + std::to_string(count) +
                     ": the split has " + std::to_string(indices.size()) + " samples");
  if (count >= 0) indices.resize(size_t(count));
  return indices;
}

// The sample with its searched tracks, or as it was when there is nothing to search.
data::Sample tracked(data::Sample s, const Config& config) {
  if (s.info.source != "zoo") return s;
  const data::ZooDraw draw = data::draw_zoo(s.info, s.num_frames(), s.fps);
  Asset asset;
  asset.path = s.info.id;
  asset.skeleton = draw.character.skeleton;
  asset.mesh = draw.character.mesh;
  std::vector<cv::Mat> frames;
  for (const auto& jpeg : s.video) frames.push_back(data::decode_image(jpeg, s.info.id));
  Config at_frames = config;  // tracks in the stored frames' pixels
  at_frames.data.image_size = frames.at(0).rows;
  // Through the camera the sample was rendered with: the dataset varies its distance, height
  // and framing, which the protocol's front camera would read as travel in depth.
  const render::Camera camera = render::Camera::from_json(s.camera.dump(), s.info.id);
  if (camera.width != frames[0].cols || camera.height != frames[0].rows)
    throw InputError(s.info.id + ": camera of " + std::to_string(camera.width) + "x" +
                     std::to_string(camera.height) + " for " + std::to_string(frames[0].cols) +
                     "x" + std::to_string(frames[0].rows) + " frames");
  const auto search = fit::search_video(asset, s.rest, frames, at_frames, &camera);
  if (!search) return s;
  const auto tracks = fit::searched_tracks(*search, asset, s.rest, at_frames).contiguous();
  s.tracks.assign(tracks.data_ptr<float>(), tracks.data_ptr<float>() + tracks.numel());
  const auto roots = fit::searched_roots(*search, asset).contiguous();
  s.roots.assign(roots.data_ptr<float>(), roots.data_ptr<float>() + roots.numel());
  return s;
}

}  // namespace

TrackedDatasetReport write_tracked_dataset(const data::Dataset& source, const Config& config,
                                           const TrackedDatasetOptions& options) {
  const auto start = Clock::now();
  if (fs::weakly_canonical(source.dir()) == fs::weakly_canonical(options.out))
    throw InputError(options.out + ": --out is the source dataset");
  std::vector<int64_t> indices = chosen(source, Split::train, options.train);
  for (int64_t i : chosen(source, Split::val, options.val)) indices.push_back(i);
  std::vector<data::SampleInfo> infos;
  const int64_t shard_size = source.info().value("shard_size", int64_t(64));
  for (size_t n = 0; n < indices.size(); ++n) {
    data::SampleInfo info = source.samples()[size_t(indices[n])];
    info.shard = int(int64_t(n) / shard_size);
    info.slot = int(int64_t(n) % shard_size);
    infos.push_back(info);
  }
  TrackedDatasetReport report;
  report.samples = int64_t(infos.size());
  if (infos.empty()) throw InputError(options.out + ": no samples chosen (--train, --val)");

  // dataset.json: the source's, and where the tracks came from; a resumed run must agree.
  nlohmann::json info = source.info();
  info["count"] = infos.size();
  info["tracks"] = {
      {"source", source.dir()},
      {"train", options.train},
      {"val", options.val},
      {"by", "sample.searched_tracks: fit::search_root on the stored frames, through their camera"},
      {"roots", true}};
  create_directories_or_throw((fs::path(options.out) / "shards").string(), "--out");
  const std::string info_path = (fs::path(options.out) / "dataset.json").string();
  if (fs::exists(info_path)) {
    if (data::read_json_file(info_path) != info)
      throw InputError(info_path +
                       ": another dataset (use another --out, or the same "
                       "source and counts to resume)");
  } else {
    write_file_atomic(info_path, info.dump(2) + "\n");
  }

  const int shards = int((int64_t(infos.size()) + shard_size - 1) / shard_size);
  const auto range = [&](int s) {
    return std::pair<size_t, size_t>(size_t(s * shard_size),
                                     std::min(size_t((s + 1) * shard_size), infos.size()));
  };
  const auto finished = [&](int s) {  // shard s lists its samples
    std::vector<std::string> ids;
    for (size_t i = range(s).first; i < range(s).second; ++i) ids.push_back(infos[i].id);
    return data::shard_lists(data::shard_path(options.out, s), ids);
  };
  std::vector<int> todo;
  for (int s = options.shard_index; s < shards; s += options.shard_count) {
    if (finished(s))
      ++report.shards_skipped;
    else
      todo.push_back(s);
  }
  int64_t todo_samples = 0;
  for (int s : todo) todo_samples += int64_t(range(s).second - range(s).first);
  auto logger = log::get("dataset");
  logger->info("{}: {} samples in {} shards; {} to search, {} shards finished earlier", options.out,
               infos.size(), shards, todo_samples, report.shards_skipped);
  Progress progress("dataset tracks", todo_samples);
  for (int s : todo) {
    const auto [begin, end] = range(s);
    std::vector<data::Sample> samples;
    for (size_t i = begin; i < end; ++i) {
      data::Sample sample = tracked(source.read(indices[i]), config);
      sample.info = infos[i];
      (sample.tracks.empty() ? report.untracked : report.searched) += 1;
      samples.push_back(std::move(sample));
      progress.advance();
    }
    data::write_shard(data::shard_path(options.out, s), samples);
    ++report.shards_built;
  }
  progress.finish();

  bool all = true;
  for (int s = 0; s < shards && all; ++s) all = finished(s);
  if (all) {
    const nlohmann::json counts = data::write_manifest(options.out, infos);
    report.complete = true;
    logger->info("{}: complete, manifest.json lists {} samples ({})", options.out, infos.size(),
                 counts.dump());
  }
  report.seconds = seconds_since(start);
  return report;
}

}  // namespace skelmo::data
