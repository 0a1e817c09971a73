#pragma once
// The evaluator (paper Sec. 5.1): a fixed, seeded list of test cases drawn from the zoo plan's
// test split (data::zoo_plan: unseen families and unseen motions), each rendered as the
// protocol's front-view video (camera 2 m away, framed on the character: render/framing.h; at most
// 40 frames), animated by each method, and scored with metrics.h: per split reason, per family and
// overall, the best and the mean of eval.samples samples (aggregate.h). Methods:
//   model     the checkpoint's model (sample::generate, eval.steps DDIM steps) then IK; also
//             MPJPE before IK with the next case's video (does it follow its video?)
//   static    the rest pose held for every frame
//   optimize  the per-case optimization baseline (optimize.h) on the full-size video
//   search    the root search alone (optimize.h search_root) on the full-size video: the rest
//             pose turned and moved, no pose
//   model_rerigged (with EvalOptions::rerig) the model on another rig of the same mesh: vertex
//             MSE and vertex CD only (paper Table 3)
// Every method is timed per case. torch-free header.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "skelmo/core/config.h"
#include "skelmo/core/enum.h"
#include "skelmo/data/sample.h"
#include "skelmo/eval/report.h"
#include "skelmo/eval/truth_tracks.h"

namespace skelmo::eval {

// Who renders the cases' videos: SkelMo's rasterizer through the protocol's camera, or Blender
// (render/blender.h, issue 31: a renderer the model never saw) through a camera drawn per case
// from the case's seed: 1.5-4 away, a 35-85 mm lens on a 36 mm sensor, 0-0.5 above the origin,
// looking at it; the frame is then no longer framed on the character.
SKELMO_ENUM(Renderer, skelmo, blender)

struct EvalOptions {
  std::string checkpoint;  // a checkpoint file or a run directory; needed by "model"
  std::vector<std::string> methods = {"model", "static", "optimize"};
  int frames = 40;       // video frames per case (the protocol's at most 40)
  int video_size = 192;  // rendered side; the model sees it resized to data.image_size
  // The video frames this many times the protocol's extent (2: the subject half as tall), at as
  // many times video_size; the sampler's framing (sample.frame_subject) cuts the subject out.
  double framing = 1;
  // Degrees the whole motion is turned about the vertical (x' = x cos + z sin) before it is
  // rendered, as a camera that far around the character would see it: frame 0 no longer faces
  // the camera (90: it faces the image's right, its right side seen). The truth is the turned
  // motion: the sampler must output what the video shows.
  double heading = 0;
  Renderer renderer = Renderer::skelmo;
  int optimize_iterations = 300;  // the baseline's Adam steps
  // Table 3: the model also animates each mesh re-rigged with sparser chains (rerig.h) from the
  // same video ("model_rerigged"), scored in vertex space against the true rig's animation.
  bool rerig = false;
  // A diagnostic, not a method (truth_tracks.h): the model's clip tracks made from the true
  // motion instead of the video (needs data.clip_tracks; the swapped check still tracks the
  // partner's video).
  TruthTracks truth_tracks = TruthTracks::off;
};

// The protocol's cases: the `split` samples of the zoo plan of data.zoo_count samples, shuffled
// from run.seed, the first `limit` (fewer when the split has fewer).
std::vector<data::SampleInfo> eval_cases(const Config& config, Split split, int64_t limit);

// Runs every method on every case and writes `out_dir`/results.json (protocol, per-method
// summaries, per-case values), results.md and contact.png (each case's first frame as the
// methods saw it, in case order, 10 to a row); returns results.json's content. Throws InputError
// for an unknown method, or "model" without a checkpoint.
nlohmann::json evaluate(const Config& config, const EvalOptions& options,
                        const std::string& out_dir);

}  // namespace skelmo::eval
