#include "skelmo/sample/benchmark.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include "skelmo/asset/gltf_build.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/log.h"
#include "skelmo/fit/optimize.h"
#include "skelmo/fit/video_search.h"
#include "skelmo/render/framing.h"
#include "skelmo/render/video.h"
#include "skelmo/sample/pipeline.h"
#include "skelmo/train/checkpoint.h"
#include "skelmo/zoo/motion.h"

namespace skelmo::sample {
namespace {

// The humanoid (seeds 0..199) whose joint count is closest to `joints`, the lowest seed first.
zoo::Character humanoid_with(int joints) {
  zoo::Character best = zoo::make_character(zoo::Family::humanoid, 0);
  for (uint64_t seed = 1; seed < 200 && best.skeleton.num_joints() != joints; ++seed) {
    zoo::Character c = zoo::make_character(zoo::Family::humanoid, seed);
    if (std::abs(c.skeleton.num_joints() - joints) < std::abs(best.skeleton.num_joints() - joints))
      best = std::move(c);
  }
  return best;
}

}  // namespace

nlohmann::json SamplerBenchmark::to_json() const {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& row : rows)
    out.push_back({{"steps", row.steps}, {"seconds", row.seconds.to_json()}});
  return {{"benchmark", "sample"},
          {"joints", joints},
          {"vertices", vertices},
          {"frames", frames},
          {"optimize_seconds", optimize_seconds},
          {"windows", windows},
          {"threads", threads},
          {"asset", asset},
          {"video", video},
          {"checkpoint", checkpoint},
          {"rows", out},
          {"ik_plausible_seconds", ik_plausible_seconds},
          {"ik_plausible_iterations", ik_plausible_iterations}};
}

std::string SamplerBenchmark::table() const {
  std::ostringstream t;
  t << "| stage |";
  for (const auto& row : rows) t << " " << row.steps << " steps (s) |";
  t << "\n|---|";
  for (size_t i = 0; i < rows.size(); ++i) t << "---|";
  t << "\n";
  const auto line = [&](const char* name, double StageSeconds::*field, bool total = false) {
    t << "| " << name << " |";
    char cell[32];
    for (const auto& row : rows) {
      std::snprintf(cell, sizeof cell, " %.3f |", total ? row.seconds.total() : row.seconds.*field);
      t << cell;
    }
    t << "\n";
  };
  line("load (checkpoint, asset, video)", &StageSeconds::load);
  line("views + features", &StageSeconds::views_features);
  line("root search + video costs", &StageSeconds::search);
  line("sampling", &StageSeconds::sampling);
  line("IK", &StageSeconds::ik);
  t << "| IK on plausible targets (true joints + 1 cm noise, " << ik_plausible_iterations
    << " iterations) |";
  for (size_t i = 0; i < rows.size(); ++i) {
    char cell[32];
    std::snprintf(cell, sizeof cell, " %.3f |", ik_plausible_seconds);
    t << cell;
  }
  t << "\n";
  line("export (GLB, BVH, JSON, preview)", &StageSeconds::export_);
  line("total", &StageSeconds::load, true);
  if (optimize_seconds > 0) {
    t << "| optimization baseline (per-case fit, fit::OptimizeOptions defaults) |";
    for (size_t i = 0; i < rows.size(); ++i) {
      char cell[32];
      std::snprintf(cell, sizeof cell, " %.3f |", optimize_seconds);
      t << cell;
    }
    t << "\n";
  }
  return t.str();
}

SamplerBenchmark benchmark_sampler(const Config& config, const SamplerBenchmarkOptions& options,
                                   const std::string& dir) {
  auto logger = log::get("bench");
  SamplerBenchmark result;
  result.checkpoint = dir + "/model.pt";
  result.asset = dir + "/asset.glb";
  result.video = dir + "/video.mp4";

  // A randomly initialized model: the timing does not depend on the weights.
  torch::manual_seed(uint64_t(config.run.seed));
  Config model_config = config;
  model_config.model.video.weights.clear();
  model::SkelMoModel model(model_config.model);
  const train::TrainState state;
  train::save_checkpoint(result.checkpoint, {&model_config, &state, model.get()});

  const zoo::Character character = options.triangles > 0
                                       ? zoo::worm(options.joints, options.triangles)
                                       : humanoid_with(options.joints);
  const auto glb = build_glb(character.name, character.skeleton, character.mesh);
  write_file_atomic(result.asset, std::string(glb.begin(), glb.end()));
  result.joints = character.skeleton.num_joints();
  result.vertices = character.mesh.num_vertices();

  // The character itself walking (the worm waving): its true joints give the IK a target like a
  // trained model's.
  const Motion motion =
      options.triangles > 0
          ? zoo::wave_motion(character.skeleton, options.frames, float(config.data.fps))
          : zoo::make_motion(character, zoo::MotionKind::walk, 0, options.frames,
                             float(config.data.fps));
  render::VideoOptions video;
  video.frames = options.frames;
  video.size = options.video_size;
  video.fov_y_degrees =
      render::framed_fov_degrees(character.skeleton.rest_positions(), video.distance);
  const render::Video rendered =
      render::render_video(character.mesh, character.skeleton, motion, video);
  render::write_mp4(result.video, rendered.frames, float(config.data.fps));
  result.frames = options.frames;
  result.threads = at::get_num_threads();
  logger->info("sampler on {} threads: {} ({} joints), {} frames at {}x{}, L = {}, steps {}",
               result.threads, character.name, result.joints, options.frames, options.video_size,
               options.video_size, config.data.frames, nlohmann::json(options.steps).dump());

  std::vector<int64_t> steps = {1};  // warm-up
  steps.insert(steps.end(), options.steps.begin(), options.steps.end());
  for (size_t i = 0; i < steps.size(); ++i) {
    SampleRequest request;
    request.checkpoint = result.checkpoint;
    request.asset = result.asset;
    request.video = result.video;
    request.out = dir + (i == 0 ? "/warmup" : "/out-" + std::to_string(steps[i]));
    request.flags.steps = steps[i];
    SampleJob job = load_job(request);
    const Animation sampled = run_job(job);
    write_job(job, sampled);
    result.windows = int(sampled.generated.windows.size());
    if (i > 0) result.rows.push_back({steps[i], job.seconds});
  }

  // A random model's joints are far from any pose, and IK stops after a few iterations on them;
  // the true joints with 1 cm of noise are what IK meets after a trained model.
  JointPositions targets = rendered.joints;
  std::mt19937 rng(uint32_t(config.run.seed));
  std::normal_distribution<float> noise(0.0f, 0.01f);
  for (float& x : targets.xyz) x += noise(rng);
  ik::IkOptions ik;
  ik.iterations = int(config.sample.ik_iterations);
  ik.tolerance = float(config.sample.ik_tolerance);
  const auto start = std::chrono::steady_clock::now();
  const ik::IkResult solved = ik::solve(character.skeleton, targets, float(config.data.fps), ik);
  result.ik_plausible_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.ik_plausible_iterations = solved.max_iterations;

  if (options.optimize) {  // the baseline on the sampler's frames, with the search's cameras
    SampleRequest request;
    request.checkpoint = result.checkpoint;
    request.asset = result.asset;
    request.video = result.video;
    request.out = dir + "/optimize";
    const SampleJob job = load_job(request);
    const auto cameras = fit::search_cameras(job.asset, job.video.frames, job.resolved.config);
    if (!cameras) throw InputError("bench sample: the video's backdrop is not plain");
    fit::OptimizeOptions fit;
    fit.seed = uint64_t(config.run.seed);
    const auto begin = std::chrono::steady_clock::now();
    fit::optimize_motion(job.asset.skeleton, job.asset.mesh, *cameras, job.video.frames,
                         job.video.fps, fit);
    result.optimize_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  }
  return result;
}

}  // namespace skelmo::sample
