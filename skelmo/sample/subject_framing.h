#pragma once
// Where the subject stands in a user's video, and the square crop that frames it as the
// protocol frames a character (render/framing.h), so that camera distance, focal length and
// where the subject stands no longer matter to the model. The subject is the foreground over an
// estimated backdrop: each row's border colour where the backdrop is flat or graded (a render, a
// studio wall), else the per-pixel median over time (a still camera). Its box per frame against
// the rest mesh's box in the protocol's square (RestFrame) gives the square's side, the larger
// of the box's height over the rest box's and its width over the rest box's widest (a turned
// body is no wider), and its place, the rest box's place in the square; the crop is the median
// over the first frames of each frame's square, fixed for the clip as the protocol's camera is.
// A pose far from the rest pose (a body sitting or lying) is framed less exactly.
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "skelmo/asset/mesh.h"
#include "skelmo/asset/skeleton.h"

namespace skelmo::sample {

// What the framing needs of the asset: its rest mesh as the protocol's camera frames it, drawn
// by the project's renderer and measured as a video's subject is (the same threshold and
// percentile box, so that neither thin parts nor perspective bias the scale).
struct RestFrame {
  cv::Rect2d front{0.25, 0.25, 0.5, 0.5};  // the front view's box, in shares of the square's side
  double widest = 0.5;  // the box's largest width over headings 0, 45, 90 and 135 degrees, shares
  double margin = 1.0;  // the cut's square over the protocol's, about its centre (frame_margin)
};
RestFrame rest_frame(const SkinnedMesh& mesh, const Skeleton& skeleton, double margin = 1.0);

struct SubjectFraming {
  std::string backdrop;  // "borders", "temporal median" or "none" (no subject separated)
  bool found = false;    // a subject was separated in the first frames: the crop frames it
  cv::Rect2d crop;       // the square, source pixels; may reach past the frame (edge replicated)
  cv::Rect2d first_box;  // the subject's box in the first frame it was found in, source pixels
  int frames_with_subject = 0;
  nlohmann::json record() const;
};

// `frames` [F] RGB CV_8UC3 of one size: the video's frames scaled by `to_source` (source pixels
// per frame pixel; small copies are enough) -> the crop, in source pixels, of a `width` x
// `height` source. Without a subject, the centred square (what the sampler did before).
SubjectFraming frame_subject(const std::vector<cv::Mat>& frames, double to_source, int width,
                             int height, const RestFrame& rest);

// A copy of `frame` whose long side is at most 192 px, what frame_subject needs; `to_source`
// receives the source pixels per copy pixel.
cv::Mat small_copy(const cv::Mat& frame, double* to_source);

// Frames held in memory [F] (RGB, one size) cut to their subject's square, size x size; the
// framing in `framing` when given.
std::vector<cv::Mat> cut_to_subject(const std::vector<cv::Mat>& frames, const RestFrame& rest,
                                    int size, SubjectFraming* framing = nullptr);

// The centred square of a width x height frame (the crop without a subject).
cv::Rect2d centre_square(int width, int height);

// `frame` cut to `crop` (pixels past its edge repeat the edge) and resized to size x size.
cv::Mat crop_square(const cv::Mat& frame, const cv::Rect2d& crop, int size);

// `frames` [F] (RGB, one square size, a plain backdrop) seen `framing` times nearer: each cut to
// the square of 1/framing its side that puts the subject's box in the first frame it is found in
// where the protocol's camera puts the rest mesh's (`rest`, margin unused; the centred square
// where no subject is found), and resized back. With the framing the silhouette search found
// (fit::search_framing), the model reads the subject at the scale and place it was trained on.
std::vector<cv::Mat> zoomed(const std::vector<cv::Mat>& frames, double framing,
                            const RestFrame& rest);

}  // namespace skelmo::sample
