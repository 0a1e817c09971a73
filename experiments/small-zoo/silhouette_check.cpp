// Does model.silhouette see what the point tracks miss? Per backdrop kind: how much of the
// foreground mask (render::foreground_mask, as model::silhouette_moments reads it) is the
// character, i.e. share of the truth joints' projections on or next to the mask, and share of the
// mask beyond their bounding box grown by an eighth of the frame. Per group and motion: the
// sideways travel from frame 0 of the mask's centroid against the joints' mean column (the
// truth, through the clip's camera), and the change of the mask's column spread against the
// joints' column spread, in pixels of the 128 px video, over the frames silhouette_moments reads
// (with frame 0); track_check.cpp gives the point tracks'
// sideways miss on the same samples. Not part of the build; against a built tree (session 17),
// compiled and linked as heading_check.cpp says:
//   /tmp/silhouette_check datasets/zoo3-30k 200
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <opencv2/imgproc.hpp>

#include "skelmo/data/batch.h"
#include "skelmo/data/dataset.h"
#include "skelmo/model/tracks.h"
#include "skelmo/render/camera.h"
#include "skelmo/render/foreground.h"

using namespace skelmo;

namespace {

cv::Mat rgb8(const torch::Tensor& frame) {  // as model/tracks.cpp
  const auto rgb =
      (frame.permute({1, 2, 0}).clamp(0, 1) * 255).round().to(torch::kUInt8).contiguous();
  return cv::Mat(int(rgb.size(0)), int(rgb.size(1)), CV_8UC3, rgb.data_ptr<uint8_t>()).clone();
}

render::Camera camera_of(const nlohmann::json& c) {
  render::Camera camera;
  camera.width = c.at("width");
  camera.fx = c.at("fx");
  camera.fy = c.at("fy");
  camera.cx = c.at("cx");
  camera.cy = c.at("cy");
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) camera.rotation(r, k) = c.at("world_to_camera")[r][k];
    camera.translation(r) = c.at("world_to_camera")[r][3];
  }
  return camera;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) return std::fprintf(stderr, "usage: silhouette_check DATASET SAMPLES\n"), 2;
  const auto dataset = data::Dataset::open(argv[1]);
  const int limit = std::atoi(argv[2]);
  constexpr int S = 128;
  // per backdrop: joint-frames, joints on the mask, mask pixels, mask pixels beyond the box,
  // frames, frames read
  std::map<std::string, std::array<double, 6>> masks;
  // per group: frames, |sideways truth|, |centroid - truth|, |spread change truth|,
  // |spread change miss|; samples
  std::map<std::string, std::array<double, 5>> cues;
  std::map<std::string, double> samples;
  for (auto split : {Split::train, Split::val, Split::test}) {
    int taken = 0;
    for (auto i : dataset->indices(split)) {
      if (++taken > limit) break;
      const auto& info = dataset->samples()[size_t(i)];
      const data::Sample sample = dataset->read(i);
      data::BatchOptions options;
      options.frames = sample.num_frames();
      options.image_size = S;
      options.view_size = 64;
      options.window_start = 0;
      const auto batch = data::collate({sample}, options, {1});
      const auto truth = batch.motion[0];  // [L, J, 3]
      const render::Camera camera = camera_of(sample.camera);
      const float scale = float(S) / float(camera.width);
      const int64_t L = truth.size(0), J = info.joints;
      const std::string backdrop = sample.render.value("background", "?");
      const std::string group = split == Split::train
                                    ? "train " + info.motion
                                    : info.split_reason + " " + info.category + " " + info.motion;
      samples[group] += 1;
      auto& m = masks[backdrop];
      auto& q = cues[group];
      // silhouette_moments' last feature: the frame was read (a plain backdrop, a foreground)
      const auto read =
          model::silhouette_moments(batch.inputs.video, batch.inputs.frame_mask)[0].select(
              -1, model::kSilhouetteFeatures - 1);
      double col0 = 0, spread0 = 0, truth_col0 = 0, truth_spread0 = 0;
      for (int64_t l = 0; l < L; ++l) {
        m[4] += 1;
        m[5] += read[l].item<float>();
        const cv::Mat mask = render::foreground_mask(rgb8(batch.inputs.video[0][l]), 24);
        cv::Mat near;
        cv::dilate(mask, near, cv::Mat::ones(3, 3, CV_8U));
        std::vector<Eigen::Vector2f> uv;  // (col, row)
        double mean = 0, sq = 0;
        for (int64_t j = 0; j < J; ++j) {
          const Eigen::Vector3f p(truth[l][j][0].item<float>(), truth[l][j][1].item<float>(),
                                  truth[l][j][2].item<float>());
          uv.push_back(camera.project(p) * scale);
          mean += uv.back().x() / double(J);
          sq += uv.back().x() * uv.back().x() / double(J);
        }
        const double spread = std::sqrt(std::max(0.0, sq - mean * mean));
        Eigen::Vector2f lo = uv[0], hi = uv[0];
        for (const auto& p : uv) {
          lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
          const int c = int(std::lround(p.x())), r = int(std::lround(p.y()));
          m[0] += 1;
          if (r >= 0 && c >= 0 && r < S && c < S && near.at<uint8_t>(r, c)) m[1] += 1;
        }
        const float grow = S / 8.0f;
        for (int r = 0; r < S; ++r)
          for (int c = 0; c < S; ++c)
            if (mask.at<uint8_t>(r, c)) {
              m[2] += 1;
              if (c < lo.x() - grow || c > hi.x() + grow || r < lo.y() - grow || r > hi.y() + grow)
                m[3] += 1;
            }
        const cv::Moments mo = cv::moments(mask, true);
        if (read[l].item<float>() < 0.5f || read[0].item<float>() < 0.5f) continue;
        const double col = mo.m10 / mo.m00, col_spread = std::sqrt(mo.mu20 / mo.m00);
        if (l == 0) {
          col0 = col, spread0 = col_spread, truth_col0 = mean, truth_spread0 = spread;
          continue;
        }
        q[0] += 1;
        q[1] += std::abs(mean - truth_col0);
        q[2] += std::abs((col - col0) - (mean - truth_col0));
        q[3] += std::abs(spread - truth_spread0);
        q[4] += std::abs((col_spread - spread0) - (spread - truth_spread0));
      }
    }
  }
  std::printf(
      "| backdrop | joints on the mask | mask beyond the joints' box | frames read |\n"
      "|---|---:|---:|---:|\n");
  for (const auto& [key, m] : masks)
    std::printf("| %s | %.0f%% | %.1f%% | %.0f%% |\n", key.c_str(), 100 * m[1] / m[0],
                100 * m[3] / m[2], 100 * m[5] / m[4]);
  std::printf(
      "\n| group | samples | sideways travel (px) | centroid's miss (px) | column spread's change "
      "(px) | mask's miss (px) |\n|---|---:|---:|---:|---:|---:|\n");
  for (const auto& [key, q] : cues)
    std::printf("| %s | %.0f | %.2f | %.2f | %.2f | %.2f |\n", key.c_str(), samples[key],
                q[1] / q[0], q[2] / q[0], q[3] / q[0], q[4] / q[0]);
}
