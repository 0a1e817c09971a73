#include "skelmo/sample/pipeline.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>

#include "skelmo/asset/import.h"
#include "skelmo/asset/joints_json.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/log.h"
#include "skelmo/core/machine.h"
#include "skelmo/core/stopwatch.h"
#include "skelmo/diffusion/gaussian.h"
#include "skelmo/render/video.h"
#include "skelmo/sample/outputs.h"
#include "skelmo/train/checkpoint.h"

namespace skelmo::sample {
namespace {

namespace fs = std::filesystem;
// --out is created only when every input is good; check now that it can be.
void check_out(const std::string& out) {
  if (out.empty()) throw InputError("--out: give an output folder");
  if (fs::exists(out)) {
    if (!fs::is_directory(out)) throw InputError("--out " + out + ": exists and is not a folder");
    if (::access(out.c_str(), W_OK) != 0) throw InputError("--out " + out + ": not writable");
    return;
  }
  fs::path up = fs::absolute(out).parent_path();
  while (!up.empty() && !fs::exists(up) && up != up.root_path()) up = up.parent_path();
  if (!fs::is_directory(up) || ::access(up.c_str(), W_OK) != 0)
    throw InputError("--out " + out + ": cannot create folder (" + up.string() +
                     " is not a writable folder)");
}

}  // namespace

nlohmann::json StageSeconds::to_json() const {
  return {{"load", load},     {"views_features", views_features},
          {"search", search}, {"sampling", sampling},
          {"ik", ik},         {"export", export_},
          {"total", total()}};
}

SampleJob load_job(const SampleRequest& request) {
  const auto start = Clock::now();
  auto logger = log::get("sample");
  SampleJob job;
  job.request = request;
  train::LoadedModel loaded = train::load_model(request.checkpoint, request.ema);
  job.checkpoint_config = loaded.config;
  job.checkpoint_path = loaded.path;
  job.checkpoint_step = loaded.step;
  job.resolved = resolve_sample_config(loaded.config, loaded.path, request.config_files,
                                       request.overrides, request.flags);
  const Config& config = job.resolved.config;
  if (config.data.fps != loaded.config.data.fps)
    logger->warn("data.fps {} differs from the {} fps the model was trained at", config.data.fps,
                 loaded.config.data.fps);
  check_out(request.out);

  ImportOptions import = import_options(config.data);
  import.yaw_degrees = request.yaw_degrees;
  job.asset = import_asset(request.asset, import);

  VideoInputOptions video;
  video.size = int(config.data.image_size);
  video.fps = float(config.data.fps);
  video.source_fps = request.video_fps;
  video.max_frames = request.max_frames;
  video.frame_limit = int(config.sample.max_video_frames);
  if (config.sample.frame_subject)
    video.rest = rest_frame(job.asset.mesh, job.asset.skeleton, config.sample.frame_margin);
  job.video = read_driving_video(request.video, video);

  job.device = resolve_device(config.run.device);
  job.model = loaded.model;
  job.model->to(job.device);
  job.model->eval();
  job.seconds.load = seconds_since(start);
  const auto& r = job.video.record;
  std::string cut = "the centred square";
  if (r.contains("framing"))
    cut = r["framing"]["subject_found"].get<bool>()
              ? fmt::format("the subject framed ({} backdrop; square at {}, {})",
                            r["framing"]["backdrop"].get<std::string>(), r["crop"]["x"].get<int>(),
                            r["crop"]["y"].get<int>())
              : "the centred square (no subject separated from the backdrop)";
  logger->info(
      "{} (step {}); {}: {} joints; {}: {}x{} {} at {} fps ({}), cut to {} of {} px, resized "
      "to {} ({}), {} frames at {} fps",
      job.checkpoint_path, job.checkpoint_step, request.asset, job.asset.skeleton.num_joints(),
      request.video, r["width"].get<int>(), r["height"].get<int>(), r["kind"].get<std::string>(),
      r["source_fps"].get<double>(), r["source_fps_from"].get<std::string>(), cut,
      r["crop"]["side"].get<int>(), r["size"].get<int>(), r["interpolation"].get<std::string>(),
      job.video.frames.size(), job.video.fps);
  if (r.contains("framing") && !r["framing"]["subject_found"].get<bool>())
    logger->warn(
        "{}: no subject could be separated from the backdrop; the model reads the centred "
        "square, framed or not",
        request.video);
  return job;
}

Animation run_job(SampleJob& job) {
  const Config& config = job.resolved.config;
  auto logger = log::get("sample");
  const auto start = Clock::now();
  const data::Sample rest = rest_sample(job.asset, config);
  job.seconds.views_features += seconds_since(start);
  const GenerateOptions options = GenerateOptions::from(config);
  const diffusion::GaussianDiffusion diffusion(config.diffusion);
  logger->info(
      "{} {} steps (eta {}, guidance {}), {} sample(s), seed {}, window {} frames, overlap {}, "
      "on {}",
      to_string(options.diffusion.sampler), options.diffusion.steps, options.diffusion.eta,
      options.diffusion.guidance, options.samples, options.seed, options.window, options.overlap,
      job.device.str());
  Animation a = animate(*job.model, diffusion, job.asset, rest, job.video.frames, options, config,
                        job.device);
  job.seconds.views_features += a.generated.condition_seconds;
  job.seconds.search += a.search_seconds;
  job.seconds.sampling += a.generated.sampling_seconds;
  job.seconds.ik += a.ik_seconds;
  const bool origin = config.model.representation == Representation::search_offset;
  const bool search = config.sample.searched_tracks || config.sample.choose_by_silhouette || origin;
  if (search && !a.searched)
    logger->warn(
        "the video's backdrop is not plain (no silhouette to search against): its clip tracks "
        "follow spots, the model's motion starts from the rest pose and the outputs are the "
        "model's (sample.searched_tracks, model.representation = search_offset, "
        "sample.choose_by_silhouette)");
  if (a.searched && config.sample.searched_tracks)
    logger->info("clip tracks of the root searched against the video");
  if (a.searched && origin)
    logger->info("the model's motion is an offset from the root searched against the video");
  for (size_t k = 0; k < a.costs.size(); ++k)
    logger->info(
        "sample {}: {} (video costs: the model's {:.4f}, with its root searched {:.4f}, the "
        "root search's {:.4f})",
        k, a.sources[k], a.costs[k].model, a.costs[k].searched, a.costs[k].search);
  if (!a.costs.empty())
    logger->info(
        "the candidates' searches took the video framed {:.2f} times as wide as the "
        "protocol's (fit::search_framing)",
        a.framing);
  if (a.searched) logger->info("root search {:.1f} s", a.search_seconds);
  if (config.sample.start_heading == StartHeading::search)
    logger->info("the body taken to face {:.0f} degrees in frame 0 (sample.start_heading)",
                 a.start_heading * 180 / M_PI);
  return a;
}

nlohmann::json write_job(SampleJob& job, const Animation& result) {
  const Config& config = job.resolved.config;
  const std::string& out = job.request.out;
  const auto start = Clock::now();
  // Everything that can fail on the inputs happens before the folder is made.
  const std::vector<cv::Mat> preview =
      preview_frames(job.asset, job.video.frames, result.solved[0].motion,
                     result.generated.positions[0], job.request.preview_size);
  const bool ik = config.sample.ik;
  const auto joints = [&](size_t k) -> const JointPositions& {
    return ik ? result.solved[k].positions : result.generated.positions[k];
  };

  create_directories_or_throw(out, "--out");
  // sample.json, written last, says the folder is complete: a rerun first takes the old one away
  // (and a killed run's temporaries), so that no moment shows old and new files as one result.
  std::error_code ec;
  fs::remove(out + "/sample.json", ec);
  if (ec) throw InputError(out + "/sample.json: cannot replace (" + ec.message() + ")");
  remove_stale_temporaries(out);
  write_motion_files(out, job.asset, result.solved[0].motion, joints(0));
  render::write_mp4(out + "/preview.mp4", preview, job.video.fps);
  std::vector<std::string> files = {"animated.glb", "motion.bvh", "joints.json", "preview.mp4"};
  for (size_t k = 1; k < result.solved.size(); ++k) {
    const std::string dir = "samples/" + std::to_string(k);
    create_directories_or_throw(out + "/" + dir, "--out");
    remove_stale_temporaries(out + "/" + dir);
    write_motion_files(out + "/" + dir, job.asset, result.solved[k].motion, joints(k));
    for (const char* f : {"/animated.glb", "/motion.bvh", "/joints.json"}) files.push_back(dir + f);
  }
  job.seconds.export_ = seconds_since(start);

  nlohmann::json windows = nlohmann::json::array();
  for (const Window& w : result.generated.windows)
    windows.push_back({{"start", w.start}, {"frames", w.frames}});
  nlohmann::json ik_errors = nlohmann::json::array(), ik_iterations = nlohmann::json::array();
  for (const ik::IkResult& s : result.solved) {
    ik_errors.push_back(s.mean_error);
    ik_iterations.push_back(s.max_iterations);
  }
  nlohmann::json costs = nlohmann::json::array();
  for (const CandidateCosts& c : result.costs)
    costs.push_back(
        {{"model", c.model}, {"model_searched", c.searched}, {"root_search", c.search}});
  const GenerateOptions options = GenerateOptions::from(config);
  files.push_back("sample.json");
  const nlohmann::json record = {
      {"checkpoint", job.checkpoint_path},
      {"step", job.checkpoint_step},
      {"ema", job.request.ema},
      {"config", {{"layers", job.resolved.files}, {"overrides", job.resolved.overrides}}},
      {"asset",
       {{"path", job.request.asset},
        {"joints", job.asset.skeleton.num_joints()},
        {"vertices", job.asset.mesh.num_vertices()},
        {"yaw_degrees", job.request.yaw_degrees},
        {"normalization", normalization_json(job.asset.normalization)}}},
      {"video", job.video.record},
      {"frames", job.video.frames.size()},
      {"fps", job.video.fps},
      {"sampler", to_string(options.diffusion.sampler)},
      {"steps", options.diffusion.steps},
      {"eta", options.diffusion.eta},
      {"guidance", options.diffusion.guidance},
      {"samples", options.samples},
      {"seed", options.seed},
      {"window", options.window},
      {"overlap", options.overlap},
      {"windows", windows},
      {"ik",
       {{"enabled", ik},
        {"iterations", config.sample.ik_iterations},
        {"tolerance", config.sample.ik_tolerance},
        {"mean_error", ik_errors},
        {"max_iterations", ik_iterations}}},
      {"outputs",
       {{"sources", result.sources},
        {"choose_by_silhouette", config.sample.choose_by_silhouette},
        {"searched", result.searched},
        {"start_heading",
         {{"mode", to_string(config.sample.start_heading)},
          {"degrees", result.start_heading * 180 / M_PI}}},
        {"video_costs", costs},
        // null where the candidates did not run (no plain backdrop, choose_by_silhouette off)
        {"search_framing",
         result.costs.empty() ? nlohmann::json() : nlohmann::json(result.framing)}}},
      {"joints_json", ik ? "ik: the exported motion's joints (exact bone lengths)"
                         : "generated: the joints before IK (sample.ik = false), moved with the "
                           "searched root or the root search's where outputs.sources says so; "
                           "the GLB and BVH still hold the IK motion"},
      {"device", job.device.str()},
      {"threads", at::get_num_threads()},
      {"seconds", job.seconds.to_json()},
      {"files", files}};
  write_file_atomic(out + "/sample.json", record.dump(2) + "\n");
  return record;
}

nlohmann::json run_sample(const SampleRequest& request,
                          const std::function<void(const Config&)>& start) {
  SampleJob job = load_job(request);
  if (start) start(job.resolved.config);
  const Animation result = run_job(job);
  const nlohmann::json record = write_job(job, result);
  const auto& s = job.seconds;
  log::get("sample")->info(
      "{} frames in {} window(s) -> {}/animated.glb, motion.bvh, joints.json, preview.mp4, "
      "sample.json; {:.2f} s (load {:.2f}, views+features {:.2f}, search {:.2f}, sampling "
      "{:.2f}, IK {:.2f}, export {:.2f})",
      job.video.frames.size(), result.generated.windows.size(), request.out, s.total(), s.load,
      s.views_features, s.search, s.sampling, s.ik, s.export_);
  return record;
}

}  // namespace skelmo::sample
