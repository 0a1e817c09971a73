#include "skelmo/eval/evaluate.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>
#include <sstream>

#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/log.h"
#include "skelmo/core/progress.h"
#include "skelmo/core/stopwatch.h"
#include "skelmo/data/build.h"
#include "skelmo/data/real_source.h"
#include "skelmo/diffusion/gaussian.h"
#include "skelmo/eval/aggregate.h"
#include "skelmo/eval/cases.h"
#include "skelmo/eval/metrics.h"
#include "skelmo/eval/rerig.h"
#include "skelmo/fit/root_search.h"
#include "skelmo/fit/video_search.h"
#include "skelmo/render/preview.h"
#include "skelmo/render/video.h"
#include "skelmo/sample/animate.h"
#include "skelmo/sample/subject_framing.h"
#include "skelmo/train/checkpoint.h"
#include "skelmo/train/draws.h"
#include "skelmo/zoo/motion.h"

namespace skelmo::eval {
namespace {

// What a method made of one case: K motions, and for the model the positions before IK.
struct Prediction {
  std::vector<Motion> motions;                // [K]
  std::vector<JointPositions> raw;            // [K] or empty
  std::vector<double> swapped_mpjpe;          // [K] the model with the next case's video, or empty
  std::vector<std::string> sources;           // [K] the model's: which candidate (sample/animate.h)
  std::vector<sample::CandidateCosts> costs;  // [K] the model's candidates, or empty
  std::vector<std::array<Motion, 3>> candidates;  // [K] their motions
  double start_heading_degrees = 0;               // the model's: where it took frame 0 to face
  double search_framing = 1;                      // the candidates' (fit::search_framing)
  double seconds = 0;
};

// The model: sample::animate (generate, IK, the root search's candidate), as `skelmo sample`
// does.
class ModelMethod {
 public:
  ModelMethod(const Config& config, const std::string& checkpoint, TruthTracks truth_tracks)
      : config_(config),
        loaded_(train::load_model(checkpoint)),
        diffusion_(config.diffusion),
        truth_tracks_(truth_tracks) {
    const std::string mismatch = train::model_config_mismatch(loaded_.config, config);
    if (!mismatch.empty())
      throw InputError("eval: checkpoint " + loaded_.path +
                       " does not fit the config: " + mismatch);
    options_ = sample::GenerateOptions::from(config);
    options_.samples = int(config.eval.samples);
    options_.diffusion.sampler = Sampler::ddim;
    options_.diffusion.steps = config.eval.steps;
  }
  const train::LoadedModel& loaded() const { return loaded_; }

  Prediction predict(const Case& c, const Case* partner) {
    const auto start = Clock::now();
    Asset asset;
    asset.path = c.info.id;
    asset.skeleton = c.draw.character.skeleton;
    asset.mesh = c.draw.character.mesh;
    const data::Sample rest = sample::rest_sample(asset, config_);
    sample::GenerateOptions options = options_;
    if (truth_tracks_ != TruthTracks::off)
      options.given_tracks = fit::projected_tracks(
          c.video.cameras, truth_positions(c.video.joints, rest.rest, truth_tracks_), rest.rest,
          options.image_size);
    const sample::Animation a = sample::animate(*loaded_.model, diffusion_, asset, rest,
                                                c.model_frames, options, config_, torch::kCPU);
    Prediction p;
    p.raw = a.generated.positions;
    for (size_t k = 0; k < a.solved.size(); ++k) {
      p.motions.push_back(a.solved[k].motion);
      p.sources.push_back(a.sources[k]);
    }
    p.costs = a.costs;
    p.candidates = a.candidates;
    p.start_heading_degrees = a.start_heading * 180 / M_PI;
    p.search_framing = a.framing;
    p.seconds = seconds_since(start);  // the swapped run below is a check, not part of the method
    if (partner) {
      std::vector<cv::Mat> frames = partner->model_frames;
      frames.resize(c.model_frames.size(), frames.back());  // the partner's may be shorter
      const sample::Animation swapped = sample::animate(*loaded_.model, diffusion_, asset, rest,
                                                        frames, options_, config_, torch::kCPU);
      for (const JointPositions& positions : swapped.generated.positions)
        p.swapped_mpjpe.push_back(mpjpe(positions, c.video.joints));
    }
    return p;
  }

 private:
  Config config_;
  train::LoadedModel loaded_;
  diffusion::GaussianDiffusion diffusion_;
  sample::GenerateOptions options_;
  TruthTracks truth_tracks_ = TruthTracks::off;
};

Prediction predict_static(const Case& c) {
  const auto start = Clock::now();
  Prediction p;
  p.motions.push_back(Motion::rest(c.draw.character.skeleton, c.draw.motion.frames, c.video.fps));
  p.seconds = seconds_since(start);
  return p;
}

Prediction predict_optimize(const Case& c, const EvalOptions& o, uint64_t seed) {
  fit::OptimizeOptions options;
  options.iterations = o.optimize_iterations;
  options.seed = seed;
  const fit::OptimizeResult r =
      fit::optimize_motion(c.draw.character.skeleton, c.draw.character.mesh, c.video.cameras,
                           c.video.frames, c.video.fps, options);
  Prediction p;
  p.motions.push_back(r.motion);
  p.seconds = r.seconds;
  return p;
}

// The root search alone (fit::search_root): the rest pose turned and moved per frame to
// match the video's silhouette, its prior the rest's heading (the protocol's video starts there).
// A classical baseline of how far the whole body's turn and travel go, with no pose.
Prediction predict_search(const Case& c) {
  const auto start = Clock::now();
  const Skeleton& skeleton = c.draw.character.skeleton;
  Prediction p;
  const int L = int(c.video.frames.size());
  p.motions.push_back(fit::search_root(skeleton, c.draw.character.mesh,
                                       Motion::rest(skeleton, L, c.video.fps), c.video.cameras,
                                       c.video.frames, {}, {}, std::vector<float>(L, 0.0f)));
  p.seconds = seconds_since(start);
  return p;
}

// The first `frames` frames (all when there are fewer).
JointPositions first_frames(const JointPositions& p, int frames) {
  JointPositions out = p;
  out.frames = std::min(p.frames, frames);
  out.xyz.resize(size_t(out.frames) * p.joints * 3);
  return out;
}

// Every metric of one prediction: metric -> [K] values.
std::map<std::string, std::vector<double>> case_metrics(const Config& config, const Case& c,
                                                        const Prediction& p) {
  const Skeleton& skeleton = c.draw.character.skeleton;
  const SkinnedMesh& mesh = c.draw.character.mesh;
  const JointPositions& truth = c.video.joints;
  const PointSequence true_vertices = skinned_vertices(mesh, skeleton, c.draw.motion);
  const std::vector<int> feet = c.draw.character.contacts();
  const std::vector<uint8_t> contacts = zoo::foot_contacts(c.draw.character, truth);
  // The surface points once per case: every method and sample is scored on the same ones.
  const SurfaceSamples surface = sample_surface(
      mesh.vertices, mesh.faces, int(config.eval.chamfer_points), train::hash_text(c.info.id));
  std::map<std::string, std::vector<double>> m;
  for (size_t k = 0; k < p.motions.size(); ++k) {
    const Motion& motion = p.motions[k];
    const JointPositions positions = joint_positions(skeleton, motion);
    const PointSequence vertices = skinned_vertices(mesh, skeleton, motion);
    m["mpjpe"].push_back(mpjpe(positions, truth));
    m["mpjpe_root_aligned"].push_back(root_aligned_mpjpe(positions, truth));
    m["heading_error_degrees"].push_back(heading_error_degrees(positions, truth));
    // What the trainer's validation sees of a clip: its first model window.
    const int window = int(config.data.frames);
    m["mpjpe_first_window"].push_back(
        mpjpe(first_frames(positions, window), first_frames(truth, window)));
    if (!p.raw.empty()) {
      m["mpjpe_before_ik"].push_back(mpjpe(p.raw[k], truth));
      m["bone_length_error"].push_back(bone_length_error(p.raw[k], skeleton));
    }
    m["cd"].push_back(surface_chamfer(vertices, true_vertices, mesh.faces, surface));
    m["vertex_mse"].push_back(vertex_mse(vertices, true_vertices));
    m["vertex_cd"].push_back(vertex_chamfer(vertices, true_vertices));
    if (!feet.empty())
      m["foot_sliding"].push_back(foot_sliding(positions, feet, contacts, c.video.fps));
    m["jitter"].push_back(acceleration_jitter(positions, c.video.fps));
    m["reprojection_px"].push_back(reprojection_error(positions, truth, c.video.cameras));
  }
  if (!p.swapped_mpjpe.empty()) m["mpjpe_swapped"] = p.swapped_mpjpe;
  // The share of outputs that are the root search's, and the model's with its root searched
  // (animate.h).
  for (const std::string& s : p.sources) {
    m["search_chosen"].push_back(s == "root search" ? 1.0 : 0.0);
    m["searched_chosen"].push_back(s == "model searched" ? 1.0 : 0.0);
  }
  // Every candidate's video cost and error, chosen or not, to calibrate the choice by
  // (experiments/root-search): the model's candidate is the model alone.
  for (size_t k = 0; k < p.costs.size(); ++k) {
    const sample::CandidateCosts& c = p.costs[k];
    const char* names[] = {"model", "searched", "search"};
    const double costs[] = {c.model, c.searched, c.search};
    for (int i = 0; i < 3; ++i) {
      m[std::string("candidate_") + names[i] + "_cost"].push_back(costs[i]);
      const JointPositions candidate = joint_positions(skeleton, p.candidates[k][size_t(i)]);
      m[std::string("candidate_") + names[i] + "_mpjpe"].push_back(mpjpe(candidate, truth));
      m[std::string("candidate_") + names[i] + "_mpjpe_root_aligned"].push_back(
          root_aligned_mpjpe(candidate, truth));
      m[std::string("candidate_") + names[i] + "_heading_error_degrees"].push_back(
          heading_error_degrees(candidate, truth));
    }
  }
  return m;
}

// Table 3: the model on the mesh re-rigged with sparser chains, in vertex space against the true
// rig's animation (the same mesh, so vertices correspond).
std::map<std::string, std::vector<double>> rerigged_metrics(ModelMethod& model, const Case& c,
                                                            int* joints) {
  Case rerigged = c;  // the same video and truth
  const Rig rig = sparser_rig(c.draw.character.skeleton, c.draw.character.mesh);
  rerigged.draw.character.skeleton = rig.skeleton;
  rerigged.draw.character.mesh = rig.mesh;
  *joints = rig.skeleton.num_joints();
  const Prediction p = model.predict(rerigged, nullptr);
  const PointSequence truth =
      skinned_vertices(c.draw.character.mesh, c.draw.character.skeleton, c.draw.motion);
  std::map<std::string, std::vector<double>> m;
  for (const Motion& motion : p.motions) {
    const PointSequence vertices = skinned_vertices(rig.mesh, rig.skeleton, motion);
    m["vertex_mse"].push_back(vertex_mse(vertices, truth));
    m["vertex_cd"].push_back(vertex_chamfer(vertices, truth));
  }
  return m;
}

// The protocol's camera in words, as results.md states it.
std::string camera_words(const Config& config, const EvalOptions& options) {
  std::string words = options.renderer == Renderer::blender
                          ? "Blender Workbench, a camera per case 1.5-4 away with a 35-85 mm "
                            "lens, looking at the character (not framed on it)"
                          : "front, 2 m, framed on the character (render/framing.h)";
  if (options.framing != 1)
    words += fmt::format(" with {:g} times its extent in view", options.framing);
  if (options.heading != 0)
    words += fmt::format(", the motion turned {:g} degrees about the vertical", options.heading);
  words += config.sample.frame_subject ? ", the model reading the subject's square as the sampler "
                                         "cuts it (sample.frame_subject)"
                                       : ", the model reading the whole frame";
  return words;
}

// How the sampler's framing cut a case's video (sample.frame_subject), with its error: the
// crop's side against the square the protocol frames (the rendered side over options.framing;
// exact: sample.frame_margin), and its centre's offset in that square's sides.
nlohmann::json framing_record(const Case& c, const EvalOptions& options) {
  const double side = c.video.frames[0].cols, truth = side / options.framing;
  const cv::Rect2d& crop = c.framing.crop;
  nlohmann::json record = c.framing.record();
  record["side_ratio"] = crop.width / truth;
  record["centre_offset"] =
      std::hypot(crop.x + crop.width / 2 - side / 2, crop.y + crop.height / 2 - side / 2) / truth;
  return record;
}

// What results.json says of one case before its methods' figures.
nlohmann::json case_record(const Config& config, const Case& c, const EvalOptions& options) {
  nlohmann::json record = {
      {"id", c.info.id},           {"family", c.info.category},
      {"motion", c.info.motion},   {"split_reason", c.info.split_reason},
      {"species", c.info.species}, {"joints", c.draw.character.skeleton.num_joints()}};
  if (config.sample.frame_subject) record["framing"] = framing_record(c, options);
  if (!c.camera.is_null()) record["camera"] = c.camera;
  return record;
}

// What results.json says of how the cases were made and scored.
nlohmann::json protocol_record(const Config& config, const EvalOptions& options, size_t cases,
                               const ModelMethod* model) {
  nlohmann::json protocol = {{"split", to_string(config.eval.split)},
                             {"cases", cases},
                             {"zoo_plan", config.data.zoo_count},
                             {"seed", config.run.seed},
                             {"frames", options.frames},
                             {"video_size", options.video_size},
                             {"framing", options.framing},
                             {"heading", options.heading},
                             {"renderer", to_string(options.renderer)},
                             {"frame_subject", config.sample.frame_subject},
                             {"model_image_size", config.data.image_size},
                             {"camera", camera_words(config, options)},
                             {"samples", config.eval.samples},
                             {"ddim_steps", config.eval.steps},
                             {"optimize_iterations", options.optimize_iterations}};
  if (options.truth_tracks != TruthTracks::off)
    protocol["truth_tracks"] = to_string(options.truth_tracks);
  if (model) {
    protocol["checkpoint"] = model->loaded().path;
    protocol["checkpoint_step"] = model->loaded().step;
  }
  return protocol;
}

// What the sampler chose for a case besides its motions: where it took frame 0 to face
// (sample.start_heading = search) and, where the candidates ran, the framing their searches took.
void record_choices(const Config& config, const Prediction& p, nlohmann::json& record) {
  if (config.sample.start_heading == StartHeading::search)
    record["start_heading_degrees"] = p.start_heading_degrees;
  if (!p.costs.empty()) record["search_framing"] = p.search_framing;
}

}  // namespace

std::vector<data::SampleInfo> eval_cases(const Config& config, Split split, int64_t limit) {
  std::vector<data::SampleInfo> cases;
  std::mt19937_64 rng(train::mix_seed(uint64_t(config.run.seed), train::hash_text("eval")));
  if (config.eval.source == EvalSource::real) {
    // Species take turns, each its windows in a seeded order: twenty human bodies with 2,000
    // clips do not crowd out the single fox.
    std::map<std::string, std::vector<data::SampleInfo>> by_species;
    for (const data::PlanItem& w : data::plan_real(config, config.eval.real_root).windows)
      if (w.info.split == split) by_species[w.info.species].push_back(w.info);
    for (auto& [species, list] : by_species) std::shuffle(list.begin(), list.end(), rng);
    for (size_t round = 0; int64_t(cases.size()) < limit; ++round) {
      bool any = false;
      for (const auto& [species, list] : by_species)
        if (round < list.size() && int64_t(cases.size()) < limit) {
          cases.push_back(list[round]);
          any = true;
        }
      if (!any) break;
    }
    return cases;
  }
  for (const data::SampleInfo& info : data::zoo_plan(config, config.data.zoo_count))
    if (info.split == split) cases.push_back(info);
  std::shuffle(cases.begin(), cases.end(), rng);
  if (int64_t(cases.size()) > limit) cases.resize(size_t(limit));
  return cases;
}

nlohmann::json evaluate(const Config& config, const EvalOptions& options,
                        const std::string& out_dir) {
  for (const std::string& method : options.methods)
    if (method != "model" && method != "static" && method != "optimize" && method != "search")
      throw InputError("--methods: '" + method +
                       "' is not a method (model, static, optimize, search)");
  const bool use_model =
      std::find(options.methods.begin(), options.methods.end(), "model") != options.methods.end();
  if (use_model && options.checkpoint.empty())
    throw InputError("eval: the model method needs --run DIR or --checkpoint FILE");
  std::optional<ModelMethod> model;
  if (options.truth_tracks != TruthTracks::off && !(use_model && config.data.clip_tracks))
    throw InputError(
        "eval: --truth-tracks replaces the model's clip tracks: it needs the model "
        "method and data.clip_tracks=true");
  if (use_model) model.emplace(config, options.checkpoint, options.truth_tracks);

  const auto infos = eval_cases(config, config.eval.split, config.eval.limit);
  if (infos.empty())
    throw InputError("eval: the " + to_string(config.eval.split) + " split of the " +
                     (config.eval.source == EvalSource::real
                          ? "imported characters of eval.real_root '" + config.eval.real_root + "'"
                          : std::to_string(config.data.zoo_count) + "-sample zoo plan") +
                     " is empty");
  auto logger = log::get("eval");
  logger->info("{} {} cases ({} frames, {} px front view, 2 m), methods {}", infos.size(),
               to_string(config.eval.split), options.frames, options.video_size, [&] {
                 std::string s;
                 for (const auto& m : options.methods) s += (s.empty() ? "" : ", ") + m;
                 return s;
               }());

  std::map<std::string, Aggregate> by_split, by_family;
  std::map<std::string, std::vector<double>> seconds;
  nlohmann::json cases = nlohmann::json::array();
  Progress progress("eval", int64_t(infos.size()));
  // The next case's video drives the swapped check; cases are made one ahead. --out is made
  // only when the results are written: a failed case leaves nothing there.
  const ScratchDir work("eval");  // Blender's files
  Case current = make_case(config, infos[0], options, work.path());
  std::vector<cv::Mat> first_frames;  // [cases] the contact sheet's tiles
  std::vector<std::string> labels;    // [cases] "index species" (or family)
  for (size_t i = 0; i < infos.size(); ++i) {
    std::optional<Case> next;
    if (infos.size() > 1)
      next = make_case(config, infos[(i + 1) % infos.size()], options, work.path());
    nlohmann::json record = case_record(config, current, options);
    first_frames.push_back(current.model_frames.front());
    labels.push_back(std::to_string(i) + " " +
                     (current.info.species.empty() ? current.info.category : current.info.species));
    for (const std::string& method : options.methods) {
      Prediction p;
      if (method == "model") p = model->predict(current, next ? &*next : nullptr);
      if (method == "static") p = predict_static(current);
      if (method == "search") p = predict_search(current);
      if (method == "optimize")
        p = predict_optimize(current, options, train::hash_text(current.info.id));
      const auto metrics = case_metrics(config, current, p);
      for (const auto& [name, values] : metrics) {
        by_split[method].add(current.info.split_reason, name, values);
        by_family[method].add(current.info.category, name, values);
        record["metrics"][method][name] = values;
      }
      record["seconds"][method] = p.seconds;
      if (method == "model") record_choices(config, p, record);
      seconds[method].push_back(p.seconds);
    }
    if (options.rerig && model) {
      int joints = 0;
      for (const auto& [name, values] : rerigged_metrics(*model, current, &joints)) {
        by_split["model_rerigged"].add(current.info.split_reason, name, values);
        by_family["model_rerigged"].add(current.info.category, name, values);
        record["metrics"]["model_rerigged"][name] = values;
      }
      record["rerigged_joints"] = joints;
    }
    cases.push_back(record);
    progress.advance();
    if (next) current = std::move(*next);
  }
  progress.finish();

  nlohmann::json results;
  results["protocol"] = protocol_record(config, options, infos.size(), model ? &*model : nullptr);
  for (const auto& [method, aggregate] : by_split) {
    auto& r = results["methods"][method];
    r["by_split"] = aggregate.to_json();
    r["by_family"] = by_family[method].to_json()["categories"];
    if (seconds.count(method)) r["seconds_per_case"] = to_json(summarize(seconds[method]));
  }
  results["cases"] = cases;
  create_directories_or_throw(out_dir, "--out");
  render::write_png(
      out_dir + "/contact.png",
      render::contact_sheet(first_frames, std::min(int(first_frames.size()), 10), 96, labels));
  write_file_atomic(out_dir + "/results.json", results.dump(2) + "\n");
  write_file_atomic(out_dir + "/results.md", results_table(results));
  return results;
}

}  // namespace skelmo::eval
