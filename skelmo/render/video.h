#pragma once
// Driving videos: a skinned motion rendered frame by frame (paper Sec. 3 and Sec. 5.1: at most
// 40 frames, object at the origin, camera 2 m in front), and the files a video is written as.
#include <string>
#include <vector>

#include "skelmo/asset/motion.h"
#include "skelmo/asset/normalize.h"
#include "skelmo/core/enum.h"
#include "skelmo/render/rasterizer.h"

namespace skelmo::render {

SKELMO_ENUM(View, front, side, orbit)

struct VideoOptions {
  int frames = 40;  // at most this many frames, from the motion's first
  int size = 256;   // square frame side in pixels
  View view = View::front;
  float distance = 2.0f, height = 0.0f, fov_y_degrees = 50.0f;
  float elevation_degrees = 0.0f;  // front view: the camera raised on its circle about the origin
  RenderOptions render;
};

struct Video {
  float fps = 24;
  std::vector<cv::Mat> frames;  // [L] RGB
  std::vector<Camera> cameras;  // [L] (all equal except for the orbit view)
  JointPositions joints;        // [L, J, 3] ground truth of the rendered frames, normalized space
};

// Renders min(options.frames, motion.frames) frames of the skinned motion.
// Throws InputError for zero frames, a size outside [1, limit], frames over run.limits.video_gib in
// all or an undrawable mesh.
Video render_video(const SkinnedMesh& mesh, const Skeleton& skeleton, const Motion& motion,
                   const VideoOptions& options, int size_limit = 4096);

// Which files write_video makes besides video.mp4, camera.json and joints.json.
struct VideoFiles {
  bool png_frames = true;  // frames/%04d.png
  bool preview = true;     // preview.mp4: the video beside its skeleton
};

// Writes `dir`/video.mp4 (mp4v), camera.json, joints.json and the `files` asked for, each to a
// temporary name renamed into place. Throws InputError if `dir` cannot be written.
// joints.json records `normalization`, the map back to the asset's space.
void write_video(const std::string& dir, const Video& video, const Skeleton& skeleton,
                 const Normalization& normalization, const VideoFiles& files = {});

// MP4 of RGB frames, written atomically.
void write_mp4(const std::string& path, const std::vector<cv::Mat>& frames, float fps);

}  // namespace skelmo::render
