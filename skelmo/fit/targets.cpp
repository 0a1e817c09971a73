#include "skelmo/fit/targets.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <random>
#include <string>

#include "skelmo/core/error.h"
#include "skelmo/fit/foreground.h"

namespace skelmo::fit {
namespace {

// Pixels by which a flow vector and the backward flow at its end may fail to cancel.
constexpr float kFlowConsistency = 0.5f;

}  // namespace

void check_inputs(const Skeleton& skeleton, const SkinnedMesh& mesh,
                  const std::vector<render::Camera>& cameras, const std::vector<cv::Mat>& frames,
                  float fps, const std::vector<cv::Mat>& masks) {
  const std::string where = "optimize baseline: ";
  skeleton.check("optimize baseline");
  if (frames.empty()) throw InputError(where + "the video has no frames");
  if (!(fps > 0)) throw InputError(where + "fps " + std::to_string(fps) + " must be positive");
  if (cameras.size() != 1 && cameras.size() != frames.size())
    throw InputError(where + std::to_string(cameras.size()) + " cameras for " +
                     std::to_string(frames.size()) + " frames (one, or one per frame)");
  if (!masks.empty() && masks.size() != frames.size())
    throw InputError(where + std::to_string(masks.size()) + " masks for " +
                     std::to_string(frames.size()) + " frames");
  for (size_t l = 0; l < frames.size(); ++l) {
    const cv::Mat& f = frames[l];
    if (f.type() != CV_8UC3 || f.cols != cameras[0].width || f.rows != cameras[0].height)
      throw InputError(where + "frame " + std::to_string(l) + " is " + std::to_string(f.cols) +
                       "x" + std::to_string(f.rows) + " with " + std::to_string(f.channels()) +
                       " channels; the camera expects " + std::to_string(cameras[0].width) + "x" +
                       std::to_string(cameras[0].height) + " 8-bit RGB");
    if (!masks.empty() && (masks[l].type() != CV_8U || masks[l].size() != f.size()))
      throw InputError(where + "mask " + std::to_string(l) + " is not an 8-bit single-channel " +
                       "image of the frame's size");
  }
  for (const render::Camera& c : cameras)
    if (c.width != cameras[0].width || c.height != cameras[0].height)
      throw InputError(where + "cameras of different image sizes");
  if (mesh.bind_vertices.empty() ||
      mesh.influence_offsets.size() != mesh.bind_vertices.size() + 1 ||
      int(mesh.inverse_bind.size()) != skeleton.num_joints())
    throw InputError(where + "the mesh has " + std::to_string(mesh.bind_vertices.size()) +
                     " bind vertices, " + std::to_string(mesh.influence_offsets.size()) +
                     " influence offsets and " + std::to_string(mesh.inverse_bind.size()) +
                     " inverse binds for " + std::to_string(skeleton.num_joints()) + " joints");
}

Targets make_targets(const std::vector<cv::Mat>& frames, const std::vector<cv::Mat>& given_masks,
                     const Rig& rig, const OptimizeOptions& o) {
  const int L = static_cast<int>(frames.size());
  std::vector<torch::Tensor> outside, pixels, flow, trusted;
  std::vector<float> has_pixels, centroid;
  std::mt19937_64 rng(o.seed + 1);
  std::vector<cv::Mat> gray(L), interior(L);
  for (int l = 0; l < L; ++l) {
    const cv::Mat m = given_masks.empty() ? foreground_mask(frames[l], o.background_threshold)
                                          : cv::Mat(given_masks[l] > 0);
    cv::Mat distance;
    // Distance from each outside pixel centre to the nearest foreground pixel centre, less one
    // pixel: the true outline runs between the two, so a point on it costs nothing (without the
    // offset, bilinear sampling charges outline points half a pixel and the fit shrinks).
    cv::distanceTransform(255 - m, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    distance = cv::max(distance - 1.0f, 0.0f) / rig.size;
    outside.push_back(from_mat(distance));
    // Flow near the outline mixes the figure's motion with the still background (Farneback
    // fits a polynomial over a window): the flow term uses points well inside only.
    cv::distanceTransform(m, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    interior[l] = distance >= o.flow_margin;
    // A fixed subsample of the pixels of the silhouette's rim, drawn with replacement when there
    // are few. Pixels deep inside would reward packing the projected points densely, that is
    // moving the figure away from the camera.
    std::vector<cv::Point> fg;
    cv::findNonZero(o.coverage_band > 0 ? cv::Mat(m & (distance <= o.coverage_band)) : m, fg);
    torch::Tensor p = torch::zeros({o.pixels, 2});
    if (!fg.empty()) {
      std::shuffle(fg.begin(), fg.end(), rng);
      auto a = p.accessor<float, 2>();
      for (int i = 0; i < o.pixels; ++i) {
        a[i][0] = fg[i % fg.size()].x + 0.5f;
        a[i][1] = fg[i % fg.size()].y + 0.5f;
      }
    }
    pixels.push_back(p);
    has_pixels.push_back(fg.empty() ? 0.0f : 1.0f);
    const cv::Moments moments = cv::moments(m, /*binaryImage=*/true);
    const bool any = moments.m00 > 0;
    centroid.push_back(any ? float(moments.m10 / moments.m00) + 0.5f : 0.0f);
    centroid.push_back(any ? float(moments.m01 / moments.m00) + 0.5f : 0.0f);
    cv::cvtColor(frames[l], gray[l], cv::COLOR_RGB2GRAY);
  }
  const cv::Size size = gray[0].size();
  cv::Mat grid(size, CV_32FC2);  // each pixel's own coordinates, for remap
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) grid.at<cv::Vec2f>(y, x) = cv::Vec2f(float(x), float(y));
  for (int l = 0; o.flow > 0 && l + 1 < L; ++l) {
    cv::Mat forward, backward, back_at, m32;
    // A 9-pixel window: OpenCV's usual 15 smooths over whole limbs of these small figures.
    cv::calcOpticalFlowFarneback(gray[l], gray[l + 1], forward, 0.5, 3, 9, 3, 5, 1.1, 0);
    cv::calcOpticalFlowFarneback(gray[l + 1], gray[l], backward, 0.5, 3, 9, 3, 5, 1.1, 0);
    // Forward-backward check: the flow back from where a pixel went must lead home.
    cv::remap(backward, back_at, grid + forward, cv::noArray(), cv::INTER_LINEAR,
              cv::BORDER_REPLICATE);
    cv::Mat loop = forward + back_at, parts[2], miss;
    cv::split(loop, parts);
    cv::magnitude(parts[0], parts[1], miss);
    cv::Mat(interior[l] & (miss < kFlowConsistency)).convertTo(m32, CV_32F, 1.0 / 255);
    flow.push_back(from_mat(forward));
    trusted.push_back(from_mat(m32));
  }
  Targets t;
  t.outside = torch::stack(outside);

  t.pixels = torch::stack(pixels);
  t.has_pixels = torch::tensor(has_pixels);
  t.centroid = torch::tensor(centroid).view({L, 2});
  if (!flow.empty()) {
    t.flow = torch::stack(flow);
    t.trusted = torch::stack(trusted);
  }
  return t;
}

torch::Tensor data_terms(const Rig& rig, const Targets& targets, const OptimizeOptions& o,
                         const torch::Tensor& px) {
  const int64_t L = px.size(0), N = px.size(1), S = px.size(2);
  const torch::Tensor silhouette =
      sample_at(rig, targets.outside, px.reshape({L, N * S, 2})).view({L, N, S}).mean(-1);
  const int64_t P = targets.pixels.size(1);
  const torch::Tensor queries =
      targets.pixels.unsqueeze(1).expand({L, N, P, 2}).reshape({L * N, P, 2});
  // Each foreground pixel's distance to its nearest point; no gradients flow here (the search
  // and the video costs only score).
  const torch::Tensor gap =
      nearest_points(queries, px.reshape({L * N, S, 2})).squared_distance.sqrt() / rig.size;
  const torch::Tensor coverage = (gap - o.coverage_radius / rig.size).relu().mean(-1).view({L, N});
  return (o.silhouette * silhouette + o.coverage * coverage) * targets.has_pixels.view({L, 1});
}
torch::Tensor centroid_shift(const Targets& targets, const torch::Tensor& px) {
  const int64_t L = px.size(0);
  return (targets.centroid.view({L, 1, 2}) - px.mean(2)) * targets.has_pixels.view({L, 1, 1});
}

}  // namespace skelmo::fit
