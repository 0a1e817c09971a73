#pragma once
// One training sample: a rigged character at rest (skeleton, topology, N static views with vertex
// projections and visibility, skin weights on a vertex subsample), a window of its motion, and
// the driving video of that window. The dataset builder makes samples from zoo characters and
// real assets; the sampler makes one from the user's asset and video (no motion). torch-free.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "skelmo/asset/motion.h"
#include "skelmo/core/config.h"

namespace skelmo::data {

// What the manifest lists for each sample.
struct SampleInfo {
  std::string id;        // unique in the dataset: "zoo-000123", "asset-RiggedFigure-walk-0000"
  std::string category;  // the zoo family, or "asset" for real assets
  std::string motion;    // the zoo motion kind, or the clip name
  std::string source;    // "zoo", or the asset file (--assets, or an imported character's GLB)
  std::string species;   // an imported character's species ("" for the zoo and --assets)
  uint64_t seed = 0;     // zoo: the sample's seed (character, motion and render choices)
  Split split = Split::train;
  std::string split_reason;  // seen, unseen_family, unseen_motion, held_out_character
  int joints = 0, frames = 0;
  int clip = -1;            // an asset's clip index (-1 for the zoo)
  int start_frame = 0;      // first frame of the window in the clip
  int shard = 0, slot = 0;  // where it is stored
};
nlohmann::json to_json(const SampleInfo& info);
SampleInfo sample_info_from_json(const nlohmann::json& j);  // throws InputError

struct Sample {
  SampleInfo info;
  float fps = 24;
  std::vector<std::string> names;           // [J]
  std::vector<int> parents;                 // [J], -1 for the root, parents before children
  std::vector<float> rest;                  // [J, 3] rest-pose global joint positions
  std::vector<uint8_t> hops;                // [J, J] tree distance, capped at 255
  std::vector<uint8_t> relations;           // [J, J] skelmo::Relation of j seen from i
  std::vector<float> positions;             // [L, J, 3] global joint positions (empty: no motion)
  std::vector<float> rotations;             // [L, J, 4] local rotations, quaternion x y z w
  std::vector<float> root_translations;     // [L, 3]
  std::vector<std::vector<uint8_t>> video;  // [L] JPEG frames (RGB once decoded)
  std::vector<std::vector<uint8_t>> views;  // [N] JPEG static views of the rest mesh
  std::vector<float> projections;           // [N, V, 2] vertex projections in [-1, 1]
  std::vector<uint8_t> visible;             // [N, V] 1 where the vertex is seen
  std::vector<int32_t> vertex_ids;          // [V] which mesh vertices were subsampled
  int influences = 0;                       // K
  std::vector<int32_t> skin_joints;         // [V, K], -1 for an unused slot
  std::vector<float> skin_weights;          // [V, K], each row sums to 1
  nlohmann::json camera;                    // the video camera (render::Camera::to_json)
  nlohmann::json render;                    // randomized render choices (background, light, ...)
  // Which way the body faces in frame 0, radians about +Y (x' = x cos + z sin): a random view's
  // heading (render's heading_degrees), or the sampler's estimate of it; 0: facing the camera.
  float start_heading = 0;
  // [L, J, 3] clip tracks (row, col, held) in pixels of the stored frames, the ones the sampler
  // reads with sample.searched_tracks (`skelmo dataset tracks`); empty: collate tracks the video
  // itself (fit::point_tracks).
  std::vector<float> tracks;
  // [L, 3, 4] the root searched against the stored frames (`skelmo dataset tracks`), per frame
  // the rigid transform (R | t, x -> R x + t, normalized space) taking the rest joints to the
  // search's: the `search_offset` representation's origin; empty: none (the rest pose).
  std::vector<float> roots;

  int num_joints() const { return int(parents.size()); }
  int num_frames() const { return int(video.size()); }
  int num_views() const { return int(views.size()); }
  int num_vertices() const { return int(vertex_ids.size()); }
};

struct RestOptions {
  int views = 6, view_size = 128, vertex_samples = 1024, jpeg_quality = 90;
  int hop_cap = 255;
};

// Skeleton, topology, N static views (render::orbit_cameras), projections, visibility and the
// skin on `vertex_samples` vertices drawn from `seed` (all of them, repeated, when the mesh has
// fewer). The mesh and skeleton are in normalized space.
void add_rest(Sample& sample, const Skeleton& skeleton, const SkinnedMesh& mesh,
              const RestOptions& options, uint64_t seed);
// The motion's global positions, local rotations and root translations (all its frames).
void add_motion(Sample& sample, const Skeleton& skeleton, const Motion& motion);
// Frames (RGB CV_8UC3) as JPEG.
void add_video(Sample& sample, const std::vector<cv::Mat>& frames, int jpeg_quality = 90);

// JPEG bytes -> RGB image. Throws InputError naming `what`.
cv::Mat decode_image(const std::vector<uint8_t>& jpeg, const std::string& what);
std::vector<uint8_t> encode_image(const cv::Mat& rgb, int jpeg_quality);

}  // namespace skelmo::data
