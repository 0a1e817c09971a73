#pragma once
// Samples -> one padded batch as the model sees it (DESIGN.md, "Tensor layouts"): joints padded to
// the batch maximum with joint masks, frames to the window with frame masks, the skin weights
// densified to [J, V], images decoded and resized to the config's sizes.
#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "skelmo/data/model_inputs.h"
#include "skelmo/data/sample.h"

namespace skelmo::data {

struct BatchOptions {
  int frames = 40;  // window L; shorter samples are padded (frame mask)
  int image_size = 128, view_size = 128;
  bool random_crop = false;       // random window start; false: the first frames
  double topology_augment = 0.0;  // probability of dropping 10-30% of end joints or
                                  // inserting a joint on a bone (AnyTop)
  bool image_augment = false;     // light colour jitter of video and views
  double heading_error = 0.0;     // probability of a wrong start heading (data.heading_error)
  bool clip_tracks = false;       // point tracks over the clip up to the window (inputs.tracks)
  int window_start = -1;          // a fixed window start (the sampler's windows); -1: above
  static BatchOptions from(const DataConfig& data);      // sizes from the config, no augmentation
  static BatchOptions training(const DataConfig& data);  // and the config's augmentation
};

struct Batch {
  ModelInputs inputs;
  torch::Tensor motion;  // [B, L, J, 3] global joint positions (zero on padding)
  std::vector<SampleInfo> infos;
  int64_t size() const { return int64_t(infos.size()); }
};

// Every random choice of sample i (crop, augmentation) comes from seeds[i], so a batch is a pure
// function of its samples and seeds, however a global batch is split over ranks.
Batch collate(std::vector<Sample> samples, const BatchOptions& options,
              const std::vector<uint64_t>& seeds);

// Point tracks of a sample's whole video from its first frame, [F, J, 3]: fit::point_tracks of
// its frames decoded as collate decodes them (image_size, no augmentation), from the rest
// joints' framed places (turned by its start_heading). The tracker is causal, so rows [s, s + L)
// are the tracks collate gives the window starting at frame s with clip_tracks; the sampler tracks
// a long video once this way rather than from frame 0 again for every window.
torch::Tensor video_tracks(const Sample& sample, int image_size);

// Topology augmentation (AnyTop), in place: drop `count` end joints (their skin goes to their
// parents), or insert a joint in the middle of the bone above joint `child`. Local rotations no
// longer fit the skeleton afterwards and are cleared; hops and relations are recomputed.
void drop_end_joints(Sample& sample, int count, uint64_t seed);
void insert_joint(Sample& sample, int child);

}  // namespace skelmo::data
