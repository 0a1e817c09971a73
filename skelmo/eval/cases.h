#pragma once
// The evaluator's cases (evaluate.h): each a character, its true motion and the video the
// methods read, rendered by our rasterizer through the protocol's camera or by Blender
// (Renderer::blender).
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "skelmo/data/build.h"
#include "skelmo/eval/evaluate.h"
#include "skelmo/render/video.h"
#include "skelmo/sample/subject_framing.h"

namespace skelmo::eval {

// One test case: the character (zoo or imported), its true motion and the video of it.
struct Case {
  data::SampleInfo info;
  data::ZooDraw draw;
  render::Video video;  // video_size, front view, camera 2 m away
  std::vector<cv::Mat>
      model_frames;                // the same frames at data.image_size, as the sampler cuts them
  sample::SubjectFraming framing;  // how they were cut (sample.frame_subject)
  nlohmann::json camera;           // Renderer::blender: the camera drawn for the case
};

// The case of `info`: its window drawn (turned by options.heading), rendered (options.renderer;
// Blender works in work_dir/blender-<id>, removed after) and cut as the sampler cuts a video.
Case make_case(const Config& config, const data::SampleInfo& info, const EvalOptions& options,
               const std::string& work_dir);

}  // namespace skelmo::eval
