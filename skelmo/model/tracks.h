#pragma once
// Point tracks through a driving video (model.tracks): where the spot under each joint's framed
// rest place goes, frame to frame, by pyramidal Lucas-Kanade optical flow (OpenCV). A cue that
// does not depend on what the character is: the joint reads how the video moves where it starts,
// which a family never seen in training shows as plainly as any other.
#include <torch/torch.h>

namespace skelmo::model {

// video [B, L, 3, H, W] in [0, 1], frame_mask [B, L], start [B, J, 2] (row, col) in pixels (the
// centre of pixel (r, c) is (r, c)), joint_mask [B, J] -> [B, L, J, 3]: the tracked (row, col)
// in pixels and 1 while the track holds; once lost (flow failed or left the frame) the last place
// and 0. Frame 0 is the start itself; padded frames and joints are zero. Runs on the CPU, no
// autograd.
torch::Tensor point_tracks(const torch::Tensor& video, const torch::Tensor& frame_mask,
                           const torch::Tensor& start, const torch::Tensor& joint_mask);

}  // namespace skelmo::model
