#include "skelmo/data/build.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "skelmo/asset/gltf_clip.h"
#include "skelmo/asset/import.h"
#include "skelmo/asset/motion.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/log.h"
#include "skelmo/core/progress.h"
#include "skelmo/data/dataset.h"
#include "skelmo/data/proportions.h"
#include "skelmo/data/real_source.h"
#include "skelmo/render/framing.h"
#include "skelmo/render/video.h"
#include "skelmo/zoo/motion.h"
#include "skelmo/zoo/random.h"

namespace skelmo::data {
namespace {

namespace fs = std::filesystem;

struct Plan {
  std::vector<Asset> assets;
  std::vector<PlanItem> items;
  int64_t assets_skipped = 0;
};

// Unseen families first, then unseen motions, then held-out characters of seen families.
void assign_split(SampleInfo& info, const DataConfig& data, uint64_t character_seed) {
  auto set = [&](Split split, const char* reason) {
    info.split = split;
    info.split_reason = reason;
  };
  if (listed(data.test_families, info.category))
    set(Split::test, "unseen_family");
  else if (listed(data.val_families, info.category))
    set(Split::val, "unseen_family");
  else if (listed(data.test_motions, info.motion))
    set(Split::test, "unseen_motion");
  else if (zoo::Rng(zoo::mix_seed(character_seed, 77)).uniform() < data.val_fraction)
    set(Split::val, "held_out_character");
  else
    set(Split::train, "seen");
}

void check_names(const Names& names, const char* key) {
  for (const auto& name : names) {
    zoo::Family family;
    zoo::MotionKind kind;
    const bool is_family = enum_from_string(name, family), is_motion = enum_from_string(name, kind);
    if (std::string(key) == "data.test_motions" ? !is_motion : !is_family)
      throw InputError(std::string(key) + ": '" + name + "' is not a zoo " +
                       (std::string(key) == "data.test_motions"
                            ? "motion (allowed: " + enum_list<zoo::MotionKind>() + ")"
                            : "family (allowed: " + enum_list<zoo::Family>() + ")"));
  }
}

std::vector<std::string> asset_files(const std::string& dir) {
  std::error_code error;
  if (!fs::is_directory(dir, error)) throw InputError("--assets " + dir + ": not a folder");
  std::vector<std::string> files;
  for (auto it = fs::recursive_directory_iterator(dir, error);
       !error && it != fs::recursive_directory_iterator(); it.increment(error)) {
    const std::string ext = it->path().extension().string();
    if (it->is_regular_file() && rigged_extension(ext)) files.push_back(it->path().string());
  }
  if (error) throw InputError("--assets " + dir + ": cannot list: " + error.message());
  std::sort(files.begin(), files.end());
  return files;
}

Plan make_plan(const Config& config, const BuildOptions& options) {
  const DataConfig& data = config.data;
  Plan plan;
  for (const SampleInfo& info :
       zoo_plan(config, options.count > 0 ? options.count : data.zoo_count)) {
    PlanItem item;
    item.info = info;
    plan.items.push_back(item);
  }
  RealSource real = plan_real(config, data.real_root);
  plan.items.insert(plan.items.end(), real.windows.begin(), real.windows.end());
  plan.assets = std::move(real.assets);
  plan.assets_skipped = real.skipped;
  if (options.assets.empty()) return plan;

  const ImportOptions import = import_options(data);
  for (const std::string& file : asset_files(options.assets)) {
    Asset asset;
    try {
      asset = import_asset(file, import);
    } catch (const InputError& e) {
      log::get("dataset")->warn("skipping {}", e.what());
      ++plan.assets_skipped;
      continue;
    }
    const std::string stem = fs::path(file).stem().string();
    int windows = 0;
    for (const ClipInfo& clip : asset.clips) {
      const int frames = clip.frames(float(data.fps));
      if (frames < 2) {
        log::get("dataset")->warn("{}: clip {} '{}' has {} frames at {} fps, skipped", file,
                                  clip.index, clip.name, frames, data.fps);
        continue;
      }
      // Windows of L frames; the last one may be shorter (the loader pads it).
      for (int start = 0; start < frames; start += int(data.frames)) {
        if (start > 0 && frames - start < int(data.frames) / 2) break;  // a short tail adds little
        PlanItem item;
        SampleInfo& info = item.info;
        info.id = "asset-" + stem + "-" + std::to_string(clip.index) + "-" + std::to_string(start);
        info.category = "asset";
        info.motion = clip.name.empty() ? "clip" + std::to_string(clip.index) : clip.name;
        info.source = file;
        info.seed = zoo::mix_seed(uint64_t(config.run.seed), std::hash<std::string>{}(info.id));
        info.clip = clip.index;
        info.start_frame = start;
        info.frames = std::min(int(data.frames), frames - start);
        info.split = Split::train;
        info.split_reason = "seen";
        item.asset = int(plan.assets.size());
        plan.items.push_back(item);
        ++windows;
      }
    }
    if (windows == 0) {
      log::get("dataset")->warn("skipping {}: no clip of 2 frames or more", file);
      ++plan.assets_skipped;
      continue;
    }
    plan.assets.push_back(std::move(asset));
  }
  return plan;
}

// A random view (data.view_share of the samples; issue 31: users film from any side, framed
// loosely or tightly): the heading the motion is turned by, about the vertical through the
// origin, the camera's elevation and how many times the protocol's extent the frame spans.
struct View {
  float heading_degrees = 0, elevation_degrees = 0, framing = 0;  // framing 0: the protocol's
};

View random_view(const DataConfig& data, zoo::Rng& rng) {
  View view;
  if (!(data.view_share > 0 && rng.uniform() < float(data.view_share))) return view;
  view.heading_degrees = rng.range(-180.0f, 180.0f);
  view.elevation_degrees = rng.range(0.0f, float(data.view_max_elevation));
  view.framing = 0.9f * std::pow(float(data.view_max_framing) / 0.9f, rng.uniform());
  return view;
}

// The protocol's front camera framed on the character (render/framing.h), with what does not
// carry motion randomized (DESIGN.md, "Videos the model has never seen"): background, light,
// shading, camera distance, height and framing (how much around the character is seen); and
// `view`'s elevation and framing where it has them.
render::VideoOptions random_video_options(const DataConfig& data, const Skeleton& skeleton,
                                          const View& view, zoo::Rng& rng, nlohmann::json& record) {
  render::VideoOptions video;
  video.frames = int(data.frames);
  video.size = int(data.image_size);
  video.distance = rng.range(1.8f, 2.3f);
  video.height = rng.range(-0.1f, 0.4f);
  video.elevation_degrees = view.elevation_degrees;
  const float protocol_framing = rng.range(0.9f, 1.15f);
  const float framing = view.framing > 0 ? view.framing : protocol_framing;
  video.fov_y_degrees =
      render::framed_fov_degrees(skeleton.rest_positions(), video.distance, framing);
  render::RenderOptions& r = video.render;
  const Eigen::Vector3f a(rng.uniform(), rng.uniform(), rng.uniform()),
      b(rng.uniform(), rng.uniform(), rng.uniform());
  const int background = rng.integer(0, 3);  // flat, gradient, noise, white
  const char* kinds[] = {"flat", "gradient", "noise", "white"};
  const int size = video.size;
  if (background == 0) {
    r.background = a;
  } else if (background == 1 || background == 2) {
    cv::Mat image(size, size, CV_32FC3);
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const float t = float(y) / float(size - 1);
        const Eigen::Vector3f c = a * (1 - t) + b * t;
        image.at<cv::Vec3f>(y, x) = cv::Vec3f(c.x(), c.y(), c.z());
      }
    if (background == 2) {
      cv::Mat noise(size / 8 + 1, size / 8 + 1, CV_32FC3);
      cv::RNG(uint64_t(rng.integer(0, 1 << 30))).fill(noise, cv::RNG::UNIFORM, -0.25, 0.25);
      cv::resize(noise, noise, image.size(), 0, 0, cv::INTER_CUBIC);
      image += noise;
    }
    image.convertTo(r.background_image, CV_8UC3, 255.0);
  } else {
    r.background = Eigen::Vector3f::Ones();
  }
  r.light_direction =
      Eigen::Vector3f(rng.range(-1, 1), rng.range(0.1f, 1), rng.range(0.2f, 1)).normalized();
  r.ambient = rng.range(0.2f, 0.5f);
  r.diffuse = 1.0f - r.ambient;
  r.shading = rng.uniform() > 0.1f;
  record = {
      {"background", kinds[background]},
      {"distance", video.distance},
      {"height", video.height},
      {"framing", framing},
      {"fov_y_degrees", video.fov_y_degrees},
      {"light_direction", {r.light_direction.x(), r.light_direction.y(), r.light_direction.z()}},
      {"ambient", r.ambient},
      {"shading", r.shading}};
  if (view.framing > 0) {
    record["heading_degrees"] = view.heading_degrees;
    record["elevation_degrees"] = view.elevation_degrees;
  }
  return video;
}

Sample build_sample(const Config& config, const Plan& plan, const PlanItem& item) {
  const DataConfig& data = config.data;
  Sample sample;
  sample.info = item.info;
  zoo::Rng rng(zoo::mix_seed(item.info.seed, 2));
  const Skeleton* skeleton = nullptr;
  const SkinnedMesh* mesh = nullptr;
  zoo::Character character;
  Proportioned reshaped;
  Motion motion;
  if (item.asset < 0) {
    ZooDraw draw = draw_zoo(item.info, int(data.frames), float(data.fps));
    character = std::move(draw.character);
    motion = std::move(draw.motion);
    skeleton = &character.skeleton;
    mesh = &character.mesh;
  } else {
    const Asset& asset = plan.assets[size_t(item.asset)];
    motion = window(sample_clip(asset, item.info.clip, float(data.fps)), item.info.start_frame,
                    item.info.frames);
    skeleton = &asset.skeleton;
    mesh = &asset.mesh;
    const bool imported = !item.info.species.empty();  // data.real_root's, not --assets'
    if (imported && item.info.split == Split::train && data.real_proportions > 0) {
      reshaped = proportioned(asset.skeleton, asset.mesh, motion, float(data.real_proportions),
                              zoo::mix_seed(item.info.seed, 6));
      skeleton = &reshaped.skeleton;
      mesh = &reshaped.mesh;
      motion = std::move(reshaped.motion);
    }
  }
  sample.info.joints = skeleton->num_joints();
  const View view = random_view(data, rng);
  if (view.heading_degrees != 0)
    motion = turned_about_vertical(*skeleton, motion, view.heading_degrees * float(M_PI) / 180.0f);
  RestOptions rest;
  rest.views = int(data.views);
  rest.view_size = int(data.view_size);
  rest.vertex_samples = int(data.vertex_samples);
  rest.jpeg_quality = int(data.jpeg_quality);
  add_rest(sample, *skeleton, *mesh, rest, zoo::mix_seed(item.info.seed, 5));
  add_motion(sample, *skeleton, motion);
  const render::VideoOptions video_options =
      random_video_options(data, *skeleton, view, rng, sample.render);
  const render::Video video = render::render_video(*mesh, *skeleton, motion, video_options);
  add_video(sample, video.frames, int(data.jpeg_quality));
  sample.camera = nlohmann::json::parse(video.cameras.front().to_json());
  return sample;
}

// The parameters a resumed build must share with the first run.
nlohmann::json build_parameters(const Config& config, const BuildOptions& options,
                                const Plan& plan) {
  const DataConfig& d = config.data;
  return {{"format", "skelmo-dataset"},
          {"version", kFormatVersion},
          {"count", int64_t(plan.items.size())},
          {"zoo_count", options.count > 0 ? options.count : d.zoo_count},
          {"assets", options.assets},
          {"real_root", d.real_root},
          {"real_count", d.real_count},
          {"seed", config.run.seed},
          {"fps", d.fps},
          {"frames", d.frames},
          {"image_size", d.image_size},
          {"views", d.views},
          {"view_size", d.view_size},
          {"vertex_samples", d.vertex_samples},
          {"jpeg_quality", d.jpeg_quality},
          {"shard_size", d.shard_size},
          {"max_joints", d.max_joints},
          {"splits",
           {{"test_families", d.test_families},
            {"val_families", d.val_families},
            {"test_motions", d.test_motions},
            {"val_fraction", d.val_fraction},
            {"real_test_species", d.real_test_species},
            {"real_val_species", d.real_val_species},
            {"real_test_fraction", d.real_test_fraction}}},
          {"real_proportions", d.real_proportions},
          {"random_views",
           {{"share", d.view_share},
            {"max_elevation", d.view_max_elevation},
            {"max_framing", d.view_max_framing}}}};
}

void check_or_write_info(const std::string& dir, const nlohmann::json& parameters) {
  const std::string path = (fs::path(dir) / "dataset.json").string();
  if (!fs::exists(path)) {
    write_file_atomic(path, parameters.dump(2) + "\n");
    return;
  }
  const nlohmann::json existing = read_json_file(path);
  for (const auto& [key, value] : parameters.items())
    if (existing.value(key, nlohmann::json()) != value)
      throw InputError(path + ": " + key + ": the dataset was built with " +
                       existing.value(key, nlohmann::json()).dump() + ", this build asks for " +
                       value.dump() + " (use another --out, or the same settings to resume)");
}

// The ids of plan items [begin, end).
std::vector<std::string> planned_ids(const std::vector<PlanItem>& items, size_t begin, size_t end) {
  std::vector<std::string> ids;
  for (size_t i = begin; i < end; ++i) ids.push_back(items[i].info.id);
  return ids;
}

}  // namespace

std::vector<SampleInfo> zoo_plan(const Config& config, int64_t count) {
  const size_t families = enum_names(zoo::Family{}).size();
  std::vector<SampleInfo> out;
  char id[32];
  for (int64_t i = 0; i < count; ++i) {
    SampleInfo info;
    std::snprintf(id, sizeof id, "zoo-%06lld", static_cast<long long>(i));
    info.id = id;
    info.source = "zoo";
    info.seed = zoo::mix_seed(uint64_t(config.run.seed), uint64_t(i));
    const auto family = static_cast<zoo::Family>(size_t(i) % families);  // balanced families
    const auto& kinds = zoo::motions_for(family);
    zoo::Rng rng(zoo::mix_seed(info.seed, 1));
    info.category = to_string(family);
    info.motion = to_string(kinds[size_t(rng.integer(0, int(kinds.size()) - 1))]);
    info.frames = int(config.data.frames);
    assign_split(info, config.data, info.seed);
    out.push_back(info);
  }
  return out;
}

Motion window(const Motion& motion, int start, int count) {
  Motion out = motion;
  out.frames = count;
  out.rotations.assign(motion.rotations.begin() + int64_t(start) * motion.joints,
                       motion.rotations.begin() + int64_t(start + count) * motion.joints);
  out.root_translations.assign(motion.root_translations.begin() + start,
                               motion.root_translations.begin() + start + count);
  return out;
}

ZooDraw draw_zoo(const SampleInfo& info, int frames, float fps) {
  zoo::Family family;
  zoo::MotionKind kind;
  if (!enum_from_string(info.category, family) || !enum_from_string(info.motion, kind))
    throw InputError(info.id + ": '" + info.category + "' / '" + info.motion +
                     "' is not a zoo family and motion");
  ZooDraw draw;
  draw.character = zoo::make_character(family, zoo::mix_seed(info.seed, 3));
  draw.motion = zoo::make_motion(draw.character, kind, zoo::mix_seed(info.seed, 4), frames, fps);
  return draw;
}

BuildReport build_dataset(const Config& config, const BuildOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  check_names(config.data.test_families, "data.test_families");
  check_names(config.data.val_families, "data.val_families");
  check_names(config.data.test_motions, "data.test_motions");
  if (options.shard_count < 1 || options.shard_index < 0 ||
      options.shard_index >= options.shard_count)
    throw InputError("--shard " + std::to_string(options.shard_index) + "/" +
                     std::to_string(options.shard_count) + ": must be i/n with 0 <= i < n");
  Plan plan = make_plan(config, options);
  if (plan.items.empty())
    throw InputError("dataset build: nothing to build (count 0, no assets, no real characters)");
  create_directories_or_throw((fs::path(options.out) / "shards").string(), "dataset folder");
  remove_stale_temporaries((fs::path(options.out) / "shards").string());  // a killed build's
  check_or_write_info(options.out, build_parameters(config, options, plan));

  BuildReport report;
  report.samples = int64_t(plan.items.size());
  report.assets_skipped = plan.assets_skipped;
  const size_t shard_size = size_t(config.data.shard_size);
  const int shards = int((plan.items.size() + shard_size - 1) / shard_size);
  for (size_t i = 0; i < plan.items.size(); ++i) {
    plan.items[i].info.shard = int(i / shard_size);
    plan.items[i].info.slot = int(i % shard_size);
  }
  std::vector<int> todo;
  for (int s = options.shard_index; s < shards; s += options.shard_count) {
    const size_t begin = size_t(s) * shard_size,
                 end = std::min(begin + shard_size, plan.items.size());
    if (shard_lists(shard_path(options.out, s), planned_ids(plan.items, begin, end)))
      ++report.shards_skipped;
    else
      todo.push_back(s);
  }
  auto logger = log::get("dataset");
  logger->info("{}: {} samples in {} shards; {} to build, {} finished earlier", options.out,
               plan.items.size(), shards, todo.size(), report.shards_skipped);

  const int threads = config.run.threads > 0
                          ? int(config.run.threads)
                          : std::max(1, int(std::thread::hardware_concurrency()));
  int64_t todo_samples = 0;
  for (int s : todo)
    todo_samples +=
        int64_t(std::min(size_t(s + 1) * shard_size, plan.items.size()) - size_t(s) * shard_size);
  Progress progress("dataset build", todo_samples);
  for (int s : todo) {
    const size_t begin = size_t(s) * shard_size,
                 end = std::min(begin + shard_size, plan.items.size());
    std::vector<Sample> samples(end - begin);
    std::atomic<size_t> next{begin};
    std::exception_ptr failure;
    std::mutex failure_mutex;
    auto work = [&] {
      for (size_t i; (i = next++) < end;) {
        try {
          samples[i - begin] = build_sample(config, plan, plan.items[i]);
        } catch (...) {
          std::lock_guard<std::mutex> lock(failure_mutex);
          if (!failure) failure = std::current_exception();
        }
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (auto& thread : pool) thread.join();
    if (failure) std::rethrow_exception(failure);
    write_shard(shard_path(options.out, s), samples);
    progress.advance(int64_t(samples.size()));
    ++report.shards_built;
  }
  progress.finish();

  // The manifest is written by whichever process finds every shard finished.
  bool all = true;
  std::vector<SampleInfo> infos;
  for (int s = 0; s < shards && all; ++s) {
    const size_t begin = size_t(s) * shard_size,
                 end = std::min(begin + shard_size, plan.items.size());
    all = shard_lists(shard_path(options.out, s), planned_ids(plan.items, begin, end));
    if (all)
      for (const SampleInfo& info :
           read_shard_infos(read_tensor_header(shard_path(options.out, s))))
        infos.push_back(info);
  }
  if (all) {
    const nlohmann::json counts = write_manifest(options.out, infos);
    report.complete = true;
    logger->info("{}: complete, manifest.json lists {} samples ({})", options.out, infos.size(),
                 counts.dump());
  } else {
    logger->info(
        "{}: shards of other processes are not finished yet; the last one to finish "
        "writes manifest.json",
        options.out);
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace skelmo::data
