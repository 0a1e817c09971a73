#include "skelmo/sample/subject_framing.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "skelmo/fit/foreground.h"
#include "skelmo/render/framing.h"
#include "skelmo/render/rasterizer.h"
#include "skelmo/render/skinned.h"
#include "skelmo/render/views.h"

namespace skelmo::sample {
namespace {

constexpr int kThreshold = 24;      // colour difference (0-255) from the backdrop: foreground
constexpr int kFramesForCrop = 12;  // the crop is the median of this many frames' squares
constexpr int kMedianFrames = 25;   // frames the temporal median backdrop is taken over
constexpr double kMinShare = 5e-4;  // a subject covers at least this share of the frame...
constexpr double kMaxShare = 0.6;   // ...and at most this (more: the backdrop was not found)
constexpr int kWorkingSide = 192;   // the long side of the copies the subject is found in

// The per-pixel, per-channel median of up to kMedianFrames frames spread over the clip.
cv::Mat temporal_median(const std::vector<cv::Mat>& frames) {
  const size_t F = frames.size(), n = std::min<size_t>(F, kMedianFrames);
  std::vector<const cv::Mat*> picked;
  for (size_t i = 0; i < n; ++i) picked.push_back(&frames[i * F / n]);
  cv::Mat median(frames[0].size(), CV_8UC3);
  std::vector<uchar> values(n);
  for (int r = 0; r < median.rows; ++r)
    for (int c = 0; c < median.cols; ++c)
      for (int k = 0; k < 3; ++k) {
        for (size_t i = 0; i < n; ++i) values[i] = picked[i]->at<cv::Vec3b>(r, c)[k];
        std::nth_element(values.begin(), values.begin() + n / 2, values.end());
        median.at<cv::Vec3b>(r, c)[k] = values[n / 2];
      }
  return median;
}

// The box of a mask's pixels between their 1st and 99th percentiles on each axis (a few stray
// pixels do not stretch it); empty when the mask holds too few or too many.
cv::Rect2d subject_box(const cv::Mat& mask) {
  std::vector<cv::Point> points;
  cv::findNonZero(mask, points);
  const double share = double(points.size()) / double(mask.total());
  if (points.size() < 4 || share < kMinShare || share > kMaxShare) return {};
  std::vector<int> xs, ys;
  for (const cv::Point& p : points) xs.push_back(p.x), ys.push_back(p.y);
  const auto at = [](std::vector<int>& v, double q) {
    const size_t i = size_t(q * double(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + long(i), v.end());
    return double(v[i]);
  };
  const double x0 = at(xs, 0.01), x1 = at(xs, 0.99) + 1, y0 = at(ys, 0.01), y1 = at(ys, 0.99) + 1;
  return {x0, y0, x1 - x0, y1 - y0};
}

// The top-left corner of the square of `side` that puts `box`'s centre where the rest box's
// centre sits in the protocol's square (same pixels as `box`).
cv::Point2d square_corner(const cv::Rect2d& box, const RestFrame& rest, double side) {
  return {box.x + box.width / 2 - (rest.front.x + rest.front.width / 2) * side,
          box.y + box.height / 2 - (rest.front.y + rest.front.height / 2) * side};
}

double median_of(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

RestFrame rest_frame(const SkinnedMesh& mesh, const Skeleton& skeleton, double margin) {
  // The rest mesh in the protocol's square (render/framing.h, the camera 2 m away), turned about
  // the vertical as a video's subject may be, shaded grey on black.
  constexpr int kSide = 128;
  RestFrame frame;
  frame.margin = margin;
  if (mesh.faces.empty()) return frame;  // a skeleton alone: the defaults
  const render::Camera camera = render::front_camera(
      kSide, 2.0f, 0.0f, render::framed_fov_degrees(skeleton.rest_positions(), 2.0f));
  render::RenderMesh drawn = render::to_render_mesh(mesh);
  const std::vector<Eigen::Vector3f> rest = drawn.positions;
  render::RenderOptions options;
  options.background = Eigen::Vector3f::Zero();
  frame.widest = 0;
  render::Rasterizer rasterizer;
  for (const float degrees : {0.0f, 45.0f, 90.0f, 135.0f}) {
    const Eigen::Matrix3f turn =
        Eigen::AngleAxisf(degrees * float(M_PI) / 180, Eigen::Vector3f::UnitY()).matrix();
    for (size_t v = 0; v < rest.size(); ++v) drawn.positions[v] = turn * rest[v];
    const cv::Rect2d box = subject_box(rasterizer.render(drawn, camera, options).mask);
    if (box.area() <= 0) continue;  // nothing drawn, or most of the square: the defaults
    const cv::Rect2d share(box.x / kSide, box.y / kSide, box.width / kSide, box.height / kSide);
    if (degrees == 0) frame.front = share;
    frame.widest = std::max(frame.widest, share.width);
  }
  if (frame.widest <= 0) frame.widest = frame.front.width;
  return frame;
}

nlohmann::json SubjectFraming::record() const {
  nlohmann::json r = {{"backdrop", backdrop},
                      {"subject_found", found},
                      {"frames_with_subject", frames_with_subject},
                      {"crop", {{"x", crop.x}, {"y", crop.y}, {"side", crop.width}}}};
  if (found)
    r["first_box"] = {{"x", first_box.x},
                      {"y", first_box.y},
                      {"width", first_box.width},
                      {"height", first_box.height}};
  return r;
}

cv::Mat small_copy(const cv::Mat& frame, double* to_source) {
  *to_source = std::max(1.0, double(std::max(frame.cols, frame.rows)) / kWorkingSide);
  cv::Mat copy;
  cv::resize(frame, copy,
             {std::max(1, int(frame.cols / *to_source)), std::max(1, int(frame.rows / *to_source))},
             0, 0, cv::INTER_AREA);
  return copy;
}

std::vector<cv::Mat> cut_to_subject(const std::vector<cv::Mat>& frames, const RestFrame& rest,
                                    int size, SubjectFraming* framing) {
  if (frames.empty()) return {};
  std::vector<cv::Mat> small;
  double to_source = 1;
  for (const cv::Mat& frame : frames) small.push_back(small_copy(frame, &to_source));
  const SubjectFraming found =
      frame_subject(small, to_source, frames[0].cols, frames[0].rows, rest);
  std::vector<cv::Mat> cut;
  for (const cv::Mat& frame : frames) cut.push_back(crop_square(frame, found.crop, size));
  if (framing) *framing = found;
  return cut;
}

cv::Rect2d centre_square(int width, int height) {
  const double side = std::min(width, height);
  return {(width - side) / 2, (height - side) / 2, side, side};
}

SubjectFraming frame_subject(const std::vector<cv::Mat>& frames, double to_source, int width,
                             int height, const RestFrame& rest) {
  SubjectFraming framing;
  framing.crop = centre_square(width, height);
  framing.backdrop = "none";
  if (frames.empty()) return framing;
  size_t plain = 0;
  for (const cv::Mat& frame : frames) plain += fit::plain_backdrop(frame, kThreshold / 2);
  cv::Mat backdrop;
  if (2 * plain >= frames.size())
    framing.backdrop = "borders";
  else if (frames.size() >= 8) {
    framing.backdrop = "temporal median";
    backdrop = temporal_median(frames);
  } else {
    return framing;
  }

  // Each frame's square: the side no view makes too large, the rest box's place in it.
  std::vector<double> sides, xs, ys;
  for (const cv::Mat& frame : frames) {
    const cv::Mat mask = backdrop.empty() ? fit::foreground_mask(frame, kThreshold)
                                          : fit::differs_from(frame, backdrop, kThreshold);
    const cv::Rect2d box = subject_box(mask);
    if (box.area() <= 0) continue;
    if (framing.frames_with_subject++ == 0)
      framing.first_box = {box.x * to_source, box.y * to_source, box.width * to_source,
                           box.height * to_source};
    if (int(sides.size()) < kFramesForCrop) {
      const double side = std::max(box.height / rest.front.height, box.width / rest.widest);
      sides.push_back(side * to_source);
      const cv::Point2d corner = square_corner(box, rest, side);
      xs.push_back(corner.x * to_source);
      ys.push_back(corner.y * to_source);
    }
  }
  if (sides.empty()) return framing;
  framing.found = true;
  // The protocol's square, then widened about its centre by the margin (a wider camera view).
  const double s = median_of(sides), wide = s * rest.margin;
  framing.crop = {median_of(xs) - (wide - s) / 2, median_of(ys) - (wide - s) / 2, wide, wide};
  return framing;
}

cv::Mat crop_square(const cv::Mat& frame, const cv::Rect2d& crop, int size) {
  const double s = double(size) / crop.width;
  const cv::Rect2d inside = crop & cv::Rect2d(0, 0, frame.cols, frame.rows);
  cv::Mat out;
  if (inside.area() <= 0) {  // the crop misses the frame: its edge colour everywhere
    cv::resize(frame(cv::Rect(0, 0, 1, 1)), out, {size, size}, 0, 0, cv::INTER_NEAREST);
    return out;
  }
  const cv::Rect cut(int(std::floor(inside.x)), int(std::floor(inside.y)),
                     std::max(1, int(std::round(inside.width))),
                     std::max(1, int(std::round(inside.height))));
  const cv::Rect clipped = cut & cv::Rect(0, 0, frame.cols, frame.rows);
  const int w = std::clamp(int(std::round(clipped.width * s)), 1, size),
            h = std::clamp(int(std::round(clipped.height * s)), 1, size);
  cv::Mat piece;
  cv::resize(frame(clipped), piece, {w, h}, 0, 0,
             clipped.width > w ? cv::INTER_AREA : cv::INTER_LINEAR);
  const int left = std::clamp(int(std::round((clipped.x - crop.x) * s)), 0, size - w),
            top = std::clamp(int(std::round((clipped.y - crop.y) * s)), 0, size - h);
  cv::copyMakeBorder(piece, out, top, size - h - top, left, size - w - left, cv::BORDER_REPLICATE);
  return out;
}

std::vector<cv::Mat> zoomed(const std::vector<cv::Mat>& frames, double framing,
                            const RestFrame& rest) {
  const int S = frames[0].cols;
  const double side = S / framing;
  cv::Rect2d crop((S - side) / 2, (S - side) / 2, side, side);  // the centre without a subject
  for (const cv::Mat& frame : frames) {
    const cv::Rect2d box = subject_box(fit::foreground_mask(frame, kThreshold));
    if (box.area() <= 0) continue;
    const cv::Point2d corner = square_corner(box, rest, side);  // placed by the first box
    crop.x = corner.x, crop.y = corner.y;
    break;
  }
  std::vector<cv::Mat> out;
  for (const cv::Mat& frame : frames) out.push_back(crop_square(frame, crop, S));
  return out;
}

}  // namespace skelmo::sample
