#include "skelmo/fit/tracks.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <optional>
#include <vector>

#include "skelmo/fit/foreground.h"
#include "skelmo/render/framing.h"

namespace skelmo::fit {
namespace {

// Frame [3, H, W] float in [0, 1] -> 8-bit RGB (owning its pixels).
cv::Mat rgb8(const torch::Tensor& frame) {
  const auto hwc = (frame.permute({1, 2, 0}).clamp(0, 1) * 255).round().to(torch::kUInt8);
  const auto rgb = hwc.contiguous();
  return cv::Mat(int(rgb.size(0)), int(rgb.size(1)), CV_8UC3, rgb.data_ptr<uint8_t>()).clone();
}

cv::Mat grey(const torch::Tensor& frame) {
  cv::Mat out;
  cv::cvtColor(rgb8(frame), out, cv::COLOR_RGB2GRAY);
  return out;
}

}  // namespace

torch::Tensor joint_grid_place(const torch::Tensor& rest, const torch::Tensor& joint_mask,
                               int64_t side) {
  // The framed front view: the frame spans [-half, half] at the origin's depth, half from the
  // real rest joints (render::frame_half_extent: their distance from the vertical axis, or
  // their height).
  const auto x = rest.select(-1, 0), y = rest.select(-1, 1), z = rest.select(-1, 2);  // [B, J]
  const auto seen = torch::maximum(torch::hypot(x, z), y.abs()) * joint_mask.to(rest.dtype());
  const auto extent = seen.amax(1, /*keepdim=*/true);  // [B, 1]
  const auto span = 2.0 * (render::kFrameMargin * extent).clamp_min(render::kMinFrameHalfExtent);
  const auto col = (0.5 + x / span) * double(side) - 0.5;
  const auto row = (0.5 - y / span) * double(side) - 0.5;  // image rows run down
  return torch::stack({row, col}, -1);
}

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

torch::Tensor track_heading(const torch::Tensor& tracks, const torch::Tensor& start,
                            const torch::Tensor& rest, const torch::Tensor& joint_mask) {
  torch::NoGradGuard no_grad;
  const auto real = joint_mask.to(rest.dtype());              // [B, J]
  const auto n = real.sum(1, /*keepdim=*/true).clamp_min(1);  // [B, 1]
  const auto x = rest.select(-1, 0), z = rest.select(-1, 2);  // [B, J]
  // The rest's own scale a0 [B, 1, 1] from its frame-0 places: col0 = a0 x + c0.
  const auto col0 = start.select(-1, 1).to(rest.dtype());
  const auto dx = (x - (x * real).sum(1, true) / n) * real;
  const auto dc = (col0 - (col0 * real).sum(1, true) / n) * real;
  const auto a0 = ((dx * dc).sum(1, true) / (dx * dx).sum(1, true).clamp_min(1e-12))
                      .clamp_min(1e-6)
                      .unsqueeze(1);
  // Per frame, weighted least squares in rest units u = col / a0 = a x + b z + c.
  const auto w = tracks.select(-1, 2).to(rest.dtype()) * real.unsqueeze(1);  // [B, L, J]
  const auto u = tracks.select(-1, 1).to(rest.dtype()) / a0;
  const auto A = torch::stack({x, z, torch::ones_like(x)}, -1).unsqueeze(1);  // [B, 1, J, 3]
  const auto wA = A * w.unsqueeze(-1);                                        // [B, L, J, 3]
  auto M = torch::matmul(wA.transpose(-1, -2), A);                            // [B, L, 3, 3]
  auto v = torch::matmul(wA.transpose(-1, -2), u.unsqueeze(-1));              // [B, L, 3, 1]
  // The ridge: 1e-5 per held track on (a - 1, b), next to x^2 and z^2 of 0.01-0.05 per joint.
  const auto held = w.sum(-1);  // [B, L]
  const auto ridge = (1e-5 * held + 1e-6).view({held.size(0), held.size(1), 1, 1});
  const auto pull = torch::tensor({1.0, 1.0, 0.0}, rest.options()).diag();
  M = M + ridge * pull + 1e-6 * torch::eye(3, rest.options());
  v = v + ridge * torch::tensor({1.0, 0.0, 0.0}, rest.options()).view({3, 1});
  const auto fit = torch::linalg_solve(M, v).squeeze(-1);  // [B, L, 3]
  const auto heading = torch::atan2(fit.select(-1, 1), fit.select(-1, 0));
  return torch::where(held >= 3, heading, torch::zeros_like(heading));
}

torch::Tensor turned_rest_offsets(const torch::Tensor& rest, const torch::Tensor& heading,
                                  const torch::Tensor& joint_mask) {
  const auto real = joint_mask.to(rest.dtype()).unsqueeze(-1);  // [B, J, 1]
  const auto centre = (rest * real).sum(1, true) / real.sum(1, true).clamp_min(1);
  const auto d = (rest - centre).unsqueeze(1);                                  // [B, 1, J, 3]
  const auto c = heading.cos().unsqueeze(-1), s = heading.sin().unsqueeze(-1);  // [B, L, 1]
  const auto x = d.select(-1, 0), z = d.select(-1, 2);                          // [B, 1, J]
  const auto offsets =
      torch::stack({(c - 1) * x + s * z, torch::zeros_like(c * x), -s * x + (c - 1) * z}, -1);
  return offsets * real.unsqueeze(1);
}

torch::Tensor start_rest(const torch::Tensor& rest, const torch::Tensor& start_heading,
                         const torch::Tensor& joint_mask) {
  if (!start_heading.defined()) return rest;
  const auto heading = start_heading.to(rest.dtype()).view({rest.size(0), 1});
  return rest + turned_rest_offsets(rest, heading, joint_mask).squeeze(1);
}

}  // namespace skelmo::fit
