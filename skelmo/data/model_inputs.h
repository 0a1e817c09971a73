#pragma once
// The inputs of one batch as the model sees them: what data/batch.h collates and the sampler
// fills for a user's video, and what model/denoiser.h reads.
#include <torch/torch.h>

namespace skelmo::data {

// One batch as the model sees it (DESIGN.md, "Tensor layouts"). Masks are bool, true = real.
struct ModelInputs {
  torch::Tensor rest;        // [B, J, 3] rest-pose joint positions P0
  torch::Tensor joint_mask;  // [B, J]
  torch::Tensor frame_mask;  // [B, L]
  torch::Tensor hops;        // [B, J, J] int64 tree distance
  torch::Tensor relations;   // [B, J, J] int64 RelationType of j seen from i (topology.h)
  torch::Tensor video;       // [B, L, 3, H, W] driving video
  // Texture injection (when model.injection.enabled).
  torch::Tensor views;        // [B, N, 3, H, W] static views of the rest mesh
  torch::Tensor projections;  // [B, N, V, 2] vertex projections in [-1, 1]
  torch::Tensor visibility;   // [B, N, V]
  torch::Tensor skin;         // [B, J, V] skinning weights
  // Optional precomputed backbone tokens (a frozen DINOv2): used instead of video / views.
  torch::Tensor video_features;  // [B, L, P, C_backbone]
  torch::Tensor view_features;   // [B, N, P, C_backbone]
  // Optional point tracks of the window, [B, L, J, 3] as fit::point_tracks gives them (pixels of
  // `video`), made by the loader over the whole clip (data.clip_tracks); undefined: the model
  // tracks the window's own frames.
  torch::Tensor tracks;
  // Optional root searched against the video (model.representation = search_offset), [B, L, 3, 4]:
  // per frame the rigid transform (R | t) taking the rest joints to the search's, identity where
  // a sample has none; undefined: the rest pose for all.
  torch::Tensor roots;
  // Optional [B] radians about +Y: which way each body faces in its clip's first frame
  // (Sample::start_heading); the tracks start at the rest turned so, and the heading cue adds it.
  // Undefined: facing the camera.
  torch::Tensor start_heading;
};

}  // namespace skelmo::data
