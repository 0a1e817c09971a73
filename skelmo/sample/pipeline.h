#pragma once
// `skelmo sample` as a library (request.h is its torch-free face), in three calls that
// run_sample() and the benchmark share:
//   load_job   every input read and checked (checkpoint, config, asset, video, --out); nothing
//              is written, so a bad input leaves the output folder untouched
//   run_job    the asset's views and texture features, the windows' video tokens, DDIM/DDPM,
//              the windows' blend, IK (paper Sec. 5.1) on the whole motion of each sample, the
//              root search's candidate (sample/animate.h)
//   write_job  DIR/animated.glb, motion.bvh, joints.json, preview.mp4, sample.json (last), and
//              DIR/samples/<k>/ (glb, bvh, joints) for samples after the first
// Each stage's wall time is recorded (StageSeconds) and written into sample.json.
#include <torch/torch.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "skelmo/asset/asset.h"
#include "skelmo/core/config_io.h"
#include "skelmo/model/denoiser.h"
#include "skelmo/sample/animate.h"
#include "skelmo/sample/request.h"
#include "skelmo/sample/video_input.h"

namespace skelmo::sample {

struct SampleJob {
  SampleRequest request;
  ResolvedConfig resolved;  // the checkpoint's config with the request's layers
  Config checkpoint_config;
  std::string checkpoint_path;
  int64_t checkpoint_step = 0;
  model::SkelMoModel model{nullptr};  // eval mode, on `device`
  c10::Device device = torch::kCPU;
  Asset asset;  // normalized space
  DrivingVideo video;
  StageSeconds seconds;
};

// Throws InputError (exit 2) naming the input and the problem: a missing or corrupt checkpoint,
// a layer that changes what the model depends on, an asset without a skin or with more than
// data.max_joints joints, an unreadable or empty video, an --out that cannot be a folder.
SampleJob load_job(const SampleRequest& request);

// The motions (animate.h), each stage's seconds added to job.seconds.
Animation run_job(SampleJob& job);

// Writes the outputs into request.out (created now) and returns the sample.json record.
nlohmann::json write_job(SampleJob& job, const Animation& result);

}  // namespace skelmo::sample
