#pragma once
// `skelmo sample` for the CLI (torch-free): "animate this rigged character like the thing in this
// video". run_sample() loads and checks every input, samples, runs IK and writes the outputs
// (pipeline.h has the stages).
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "skelmo/core/config.h"
#include "skelmo/sample/settings.h"

namespace skelmo::sample {

struct SampleRequest {
  std::string checkpoint;  // a checkpoint file or a run directory (its best.pt, else its latest)
  bool ema = true;         // the EMA weights when the checkpoint has them
  std::vector<std::string> config_files, overrides;  // layered over the checkpoint's config
  SampleFlags flags;
  std::string asset, video, out;
  float video_fps = 0;    // input frame rate: a frames folder's (0: data.fps), or instead of a
                          // video file's own (0: the file's, else data.fps)
  int max_frames = 0;     // use at most this many (resampled) frames; 0 = all
  float yaw_degrees = 0;  // about +Y before normalization, for assets whose front is not +Z
  int preview_size = 256;
};

struct StageSeconds {
  double load = 0;            // checkpoint, config, asset import, video read and normalization
  double views_features = 0;  // N static views, collate, texture features, video tokens
  double search = 0;          // the root search and the candidates' video costs (animate.h)
  double sampling = 0;        // the denoising loops of every window
  double ik = 0;
  double export_ = 0;  // GLB, BVH, joints JSON, preview render + MP4
  double total() const { return load + views_features + search + sampling + ik + export_; }
  nlohmann::json to_json()
      const;  // {"load", "views_features", "search", "sampling", "ik", "export", "total"}
};

// The whole command; returns what it wrote to <out>/sample.json. `start` is called with the
// resolved config once it is known (the CLI applies run.threads and run.log_level there).
// Throws InputError before anything is written when an input is bad.
nlohmann::json run_sample(const SampleRequest& request,
                          const std::function<void(const Config&)>& start = {});

}  // namespace skelmo::sample
