#pragma once
// Cues read from a driving video by classical vision (OpenCV), the same for any character, so a
// family never seen in training shows them as plainly as any other: point tracks (where the
// spot under each joint's framed rest place goes, by pyramidal Lucas-Kanade optical flow) and
// the heading fitted to them.
#include <torch/torch.h>

namespace skelmo::fit {

// Where each real rest joint would appear in a side x side patch grid of the protocol's front
// view, framed on the character (render/framing.h), in patch units (the centre of patch (r, c) is
// (r, c)): rest [B, J, 3], joint_mask [B, J] -> [B, J, 2] (row, col).
torch::Tensor joint_grid_place(const torch::Tensor& rest, const torch::Tensor& joint_mask,
                               int64_t side);

// video [B, L, 3, H, W] in [0, 1], frame_mask [B, L], start [B, J, 2] (row, col) in pixels (the
// centre of pixel (r, c) is (r, c)), joint_mask [B, J] -> [B, L, J, 3]: the tracked (row, col)
// in pixels and 1 while the track holds; once lost (flow failed or left the frame) the last place
// and 0. Frame 0 is the start itself; padded frames and joints are zero. Runs on the CPU, no
// autograd.
torch::Tensor point_tracks(const torch::Tensor& video, const torch::Tensor& frame_mask,
                           const torch::Tensor& start, const torch::Tensor& joint_mask);

// The heading of every frame (model.heading), a cue that holds for any character: tracks
// [B, L, J, 3] (point_tracks), start [B, J, 2] their frame-0 places (joint_grid_place of `rest`,
// linear in its x), rest [B, J, 3], joint_mask [B, J] -> [B, L] radians about +Y (x' = x cos +
// z sin). A front view shows a body turned by h at col = a0 (x cos h + z sin h) + c, so per frame
// col = a x + b z + c is fitted over the held tracks by least squares, a weak ridge pulling
// (a, b) to the rest's (a0, 0) where the joints span little x or z, and h = atan2(b, a): free
// of scale (travel in depth). 0 where fewer than 3 tracks hold.
torch::Tensor track_heading(const torch::Tensor& tracks, const torch::Tensor& start,
                            const torch::Tensor& rest, const torch::Tensor& joint_mask);

// rest [B, J, 3] turned about the vertical axis through its centroid (real joints) by heading
// [B, L], minus the rest -> [B, L, J, 3], zero on padded joints.
torch::Tensor turned_rest_offsets(const torch::Tensor& rest, const torch::Tensor& heading,
                                  const torch::Tensor& joint_mask);

// The rest [B, J, 3] as the body stands in its clip's first frame: turned about the vertical
// through its centroid by start_heading [B] (ModelInputs::start_heading); undefined: the rest.
// Point tracks start at its framed places, and track_heading is measured from it.
torch::Tensor start_rest(const torch::Tensor& rest, const torch::Tensor& start_heading,
                         const torch::Tensor& joint_mask);

}  // namespace skelmo::fit
