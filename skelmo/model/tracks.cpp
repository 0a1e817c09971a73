#include "skelmo/model/tracks.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <vector>

namespace skelmo::model {
namespace {

// Frame [3, H, W] float in [0, 1] -> 8-bit grey.
cv::Mat grey(const torch::Tensor& frame) {
  const auto hwc = (frame.permute({1, 2, 0}).clamp(0, 1) * 255).round().to(torch::kUInt8);
  const auto rgb = hwc.contiguous();
  cv::Mat colour(int(rgb.size(0)), int(rgb.size(1)), CV_8UC3, rgb.data_ptr<uint8_t>());
  cv::Mat out;
  cv::cvtColor(colour, out, cv::COLOR_RGB2GRAY);  // copies: `rgb` may go
  return out;
}

}  // namespace

torch::Tensor point_tracks(const torch::Tensor& video, const torch::Tensor& frame_mask,
                           const torch::Tensor& start, const torch::Tensor& joint_mask) {
  torch::NoGradGuard no_grad;
  TORCH_CHECK(video.dim() == 5 && video.size(2) == 3, "point_tracks: video ", video.sizes(),
              " must be [B, L, 3, H, W]");
  const int64_t B = video.size(0), L = video.size(1), J = start.size(1);
  const float H = float(video.size(3)), W = float(video.size(4));
  const auto frames = video.detach().to(torch::kCPU, torch::kFloat);
  const auto real_frames = frame_mask.to(torch::kCPU, torch::kBool).contiguous();
  const auto real_joints = joint_mask.to(torch::kCPU, torch::kBool).contiguous();
  const auto real = real_frames.accessor<bool, 2>(), joints = real_joints.accessor<bool, 2>();
  const auto from = start.detach().to(torch::kCPU, torch::kFloat).contiguous();
  auto out = torch::zeros({B, L, J, 3});
  auto o = out.accessor<float, 4>();
  const auto f = from.accessor<float, 3>();
  // A 15 px window over 3 pyramid levels follows a few pixels per frame at 64-256 px.
  const cv::Size window(15, 15);
  const cv::TermCriteria until(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.03);
  for (int64_t b = 0; b < B; ++b) {
    std::vector<int64_t> ids;
    std::vector<cv::Point2f> points;  // OpenCV points are (x, y) = (col, row)
    for (int64_t j = 0; j < J; ++j)
      if (joints[b][j]) {
        ids.push_back(j);
        points.emplace_back(f[b][j][1], f[b][j][0]);
      }
    std::vector<uint8_t> held(ids.size(), 1);
    cv::Mat previous;
    for (int64_t l = 0; l < L && real[b][l]; ++l) {
      cv::Mat current = grey(frames[b][l]);
      if (l > 0 && !points.empty()) {
        std::vector<cv::Point2f> next;
        std::vector<uint8_t> status;
        std::vector<float> error;
        cv::calcOpticalFlowPyrLK(previous, current, points, next, status, error, window, 2, until);
        for (size_t i = 0; i < points.size(); ++i) {
          const bool inside =
              next[i].x >= 0 && next[i].y >= 0 && next[i].x <= W - 1 && next[i].y <= H - 1;
          if (held[i] && status[i] && inside)
            points[i] = next[i];
          else
            held[i] = 0;
        }
      }
      for (size_t i = 0; i < ids.size(); ++i) {
        o[b][l][ids[i]][0] = points[i].y;
        o[b][l][ids[i]][1] = points[i].x;
        o[b][l][ids[i]][2] = held[i];
      }
      previous = current;
    }
  }
  return out.to(video.device());
}

}  // namespace skelmo::model
