// Do the point tracks (data.clip_tracks) follow the joints? Per split, family and motion: how far
// each joint's projection moves from frame 0 (the truth, through the clip's camera), how far its
// track is from that, and the same for the body's sideways travel (the mean over joints of the
// column displacement). Displacements from frame 0 in pixels of the 128 px video, so the tracks'
// starting places (joint_grid_place, which assumes the protocol's framing) need not match the
// randomized camera. Whole clips, every frame; the held joints only. Beside model::point_tracks,
// the same tracker with a forward-backward check of FB_PX pixels. Not part of the build; against
// a built tree (session 16), compiled and linked as heading_check.cpp says:
//   /tmp/track_check datasets/zoo3-30k 200 1   (up to 200 samples of each split, 1 px)
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "skelmo/data/batch.h"
#include "skelmo/data/dataset.h"
#include "skelmo/model/tracks.h"
#include "skelmo/model/video.h"
#include "skelmo/render/camera.h"

using namespace skelmo;

namespace {

cv::Mat grey(const torch::Tensor& frame) {  // as model/tracks.cpp
  const auto rgb =
      (frame.permute({1, 2, 0}).clamp(0, 1) * 255).round().to(torch::kUInt8).contiguous();
  cv::Mat colour(int(rgb.size(0)), int(rgb.size(1)), CV_8UC3, rgb.data_ptr<uint8_t>()), out;
  cv::cvtColor(colour, out, cv::COLOR_RGB2GRAY);
  return out;
}

// model::point_tracks with a forward-backward check (Kalal et al. 2010): a step whose backward
// flow misses its start by more than `threshold` px loses the track. video [L, 3, H, W],
// start [J, 2] (row, col) -> [L, J, 3].
torch::Tensor checked_tracks(const torch::Tensor& video, const torch::Tensor& start,
                             float threshold) {
  const int64_t L = video.size(0), J = start.size(0);
  const float H = float(video.size(2)), W = float(video.size(3));
  auto out = torch::zeros({L, J, 3});
  std::vector<cv::Point2f> points;
  for (int64_t j = 0; j < J; ++j)
    points.emplace_back(start[j][1].item<float>(), start[j][0].item<float>());
  std::vector<uint8_t> held(size_t(J), 1);
  const cv::Size window(15, 15);
  const cv::TermCriteria until(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.03);
  cv::Mat previous;
  for (int64_t l = 0; l < L; ++l) {
    cv::Mat current = grey(video[l]);
    if (l > 0) {
      std::vector<cv::Point2f> next, back;
      std::vector<uint8_t> status, back_status;
      std::vector<float> error;
      cv::calcOpticalFlowPyrLK(previous, current, points, next, status, error, window, 2, until);
      cv::calcOpticalFlowPyrLK(current, previous, next, back, back_status, error, window, 2, until);
      for (size_t i = 0; i < points.size(); ++i) {
        const bool inside =
            next[i].x >= 0 && next[i].y >= 0 && next[i].x <= W - 1 && next[i].y <= H - 1;
        const bool consistent = back_status[i] && cv::norm(back[i] - points[i]) <= threshold;
        if (held[i] && status[i] && inside && consistent)
          points[i] = next[i];
        else
          held[i] = 0;
      }
    }
    for (int64_t j = 0; j < J; ++j) {
      out[l][j][0] = points[size_t(j)].y;
      out[l][j][1] = points[size_t(j)].x;
      out[l][j][2] = float(held[size_t(j)]);
    }
    previous = current;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) return std::fprintf(stderr, "usage: track_check DATASET SAMPLES FB_PX\n"), 2;
  const auto dataset = data::Dataset::open(argv[1]);
  const int limit = std::atoi(argv[2]);
  const float threshold = float(std::atof(argv[3]));
  constexpr int S = 128;
  // per group and tracker (0: point_tracks, 1: checked): joint-frames, held, |truth| of held,
  // |track - truth| of held, frames with a held joint, |sideways truth|, |sideways miss|; samples
  std::map<std::string, std::array<std::array<double, 7>, 2>> sums;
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
      const auto& in = batch.inputs;
      const auto places = model::joint_grid_place(in.rest, in.joint_mask, S);
      const std::array<torch::Tensor, 2> trackers{
          model::point_tracks(in.video, in.frame_mask, places, in.joint_mask)[0],
          checked_tracks(in.video[0], places[0], threshold)};
      const auto truth = batch.motion[0];  // [L, J, 3]
      const auto& c = sample.camera;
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
      const float scale = float(S) / float(camera.width);
      const int64_t L = truth.size(0), J = info.joints;
      const auto place = [&](int64_t l, int64_t j) {  // (row, col) in the S px video
        const Eigen::Vector3f p(truth[l][j][0].item<float>(), truth[l][j][1].item<float>(),
                                truth[l][j][2].item<float>());
        const Eigen::Vector2f uv = camera.project(p) * scale;
        return Eigen::Vector2f(uv.y(), uv.x());
      };
      const std::string group = split == Split::train
                                    ? "train " + info.motion
                                    : info.split_reason + " " + info.category + " " + info.motion;
      samples[group] += 1;
      for (int t = 0; t < 2; ++t) {
        const auto& tracks = trackers[size_t(t)];
        auto& s = sums[group][size_t(t)];
        for (int64_t l = 1; l < L; ++l) {
          double side_truth = 0, side_track = 0, n = 0;
          for (int64_t j = 0; j < J; ++j) {
            s[0] += 1;
            if (tracks[l][j][2].item<float>() < 0.5f) continue;
            const Eigen::Vector2f moved = place(l, j) - place(0, j);
            const Eigen::Vector2f tracked(
                tracks[l][j][0].item<float>() - tracks[0][j][0].item<float>(),
                tracks[l][j][1].item<float>() - tracks[0][j][1].item<float>());
            s[1] += 1;
            s[2] += moved.norm();
            s[3] += (tracked - moved).norm();
            side_truth += moved.y();
            side_track += tracked.y();
            n += 1;
          }
          if (n == 0) continue;
          s[4] += 1;
          s[5] += std::abs(side_truth / n);
          s[6] += std::abs((side_track - side_truth) / n);
        }
      }
    }
  }
  std::printf(
      "| group | samples | tracks held | held: joints moved (px) | tracks' miss (px) | sideways "
      "travel (px) | tracks' miss (px) | checked: held | joints moved | miss | sideways | miss "
      "|\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const auto& [key, v] : sums) {
    std::printf("| %s | %.0f", key.c_str(), samples[key]);
    for (const auto& s : v)
      std::printf(" | %.0f%% | %.2f | %.2f | %.2f | %.2f", 100 * s[1] / s[0], s[2] / s[1],
                  s[3] / s[1], s[5] / s[4], s[6] / s[4]);
    std::printf(" |\n");
  }
}
