#pragma once
// The driving video as the sampler reads it (DESIGN.md, "Videos the model has never seen"): any
// video OpenCV reads (.mp4, ...) or a folder of PNG/JPEG frames sorted by name, normalized the
// same way every time: cut to a square (the subject framed as the protocol frames the asset,
// sample/subject_framing.h, when the asset's rest is given; else the centred square), resized
// to data.image_size (INTER_AREA when shrinking), resampled to data.fps (nearest source frame),
// BGR -> RGB. The record says what was done. Frames are normalized as they are read, so a long,
// large video never sits in memory: with framing the source is read twice, first as small copies
// to find the subject in.
// torch-free.
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "skelmo/sample/subject_framing.h"

namespace skelmo::sample {

struct VideoInputOptions {
  int size = 128;          // data.image_size: square frame side
  float fps = 24;          // data.fps: the rate frames are resampled to
  float source_fps = 0;    // the rate of a frames folder (or of a file that does not say); 0: fps
  int max_frames = 0;      // keep at most this many frames after resampling; 0 = all
  int frame_limit = 2400;  // sample.max_video_frames: with max_frames 0, more is refused
  std::optional<RestFrame> rest;  // the asset's rest, to frame the subject by (none: centre crop)
};

struct DrivingVideo {
  std::string source;
  float fps = 24;
  std::vector<cv::Mat> frames;  // [F] RGB CV_8UC3, size x size, at fps
  // {"source", "kind": "video"|"frames", "width", "height", "source_fps", "source_fps_from",
  //  "source_frames", "crop": {"x", "y", "side"}, "framing" (with a rest: SubjectFraming's
  //  record), "size", "interpolation", "fps", "frames"}
  nlohmann::json record;
};

// Throws InputError naming the file: missing, unreadable, no frames, a frame that cannot be
// decoded, or an empty folder.
DrivingVideo read_driving_video(const std::string& path, const VideoInputOptions& options);

// One BGR (or grey, or BGRA) frame -> RGB size x size: the centred square, resized.
cv::Mat normalize_frame(const cv::Mat& frame, int size);

// Output frame i shows source frame round(i * source_fps / fps); output frames run while that
// index exists. For `source_frames` frames: the source index of every output frame.
std::vector<int> resample_indices(int source_frames, double source_fps, double fps);

}  // namespace skelmo::sample
