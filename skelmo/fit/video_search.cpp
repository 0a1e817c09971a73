#include "skelmo/fit/video_search.h"

#include <algorithm>
#include <limits>

#include "skelmo/fit/foreground.h"
#include "skelmo/fit/root_search.h"
#include "skelmo/fit/tracks.h"
#include "skelmo/render/framing.h"
#include "skelmo/render/views.h"

namespace skelmo::fit {

torch::Tensor projected_tracks(const std::vector<render::Camera>& cameras,
                               const JointPositions& positions, const std::vector<float>& rest,
                               int image_size) {
  const int64_t F = positions.frames, J = positions.joints;
  TORCH_CHECK(int64_t(rest.size()) == J * 3 && int64_t(cameras.size()) >= F && F > 0,
              "projected_tracks: ", rest.size(), " rest values, ", cameras.size(), " cameras for ",
              F, " frames of ", J, " joints");
  const auto start = joint_grid_place(torch::tensor(rest).view({1, J, 3}),
                                      torch::ones({1, J}, torch::kBool), image_size)[0];
  const auto s = start.accessor<float, 2>();
  auto tracks = torch::zeros({F, J, 3});
  auto t = tracks.accessor<float, 3>();
  const auto pixels = [&](int64_t l, int64_t j) {  // (col, row) in the image_size px video
    const render::Camera& camera = cameras[size_t(l)];
    return Eigen::Vector2f(camera.project(positions.at(int(l), int(j))) *
                           (float(image_size) / float(camera.width)));
  };
  for (int64_t l = 0; l < F; ++l) {
    for (int64_t j = 0; j < J; ++j) {
      const Eigen::Vector2f moved = pixels(l, j) - pixels(0, j);
      t[l][j][0] = s[j][0] + moved.y();
      t[l][j][1] = s[j][1] + moved.x();
      const bool inside = t[l][j][0] >= 0 && t[l][j][0] <= float(image_size - 1) &&
                          t[l][j][1] >= 0 && t[l][j][1] <= float(image_size - 1);
      t[l][j][2] = inside ? 1.0f : 0.0f;
    }
  }
  return tracks;
}

namespace {

// The heading model.heading fits to the spots' tracks (track_heading) [F], radians: right
// where the spots follow a broadside turn (an insect's), near 0 where they miss one (a fish seen
// end-on). The root search's prior.
std::vector<float> spots_heading(const std::vector<float>& rest,
                                 const std::vector<cv::Mat>& frames) {
  const int64_t F = int64_t(frames.size()), J = int64_t(rest.size()) / 3;
  const int64_t S = frames[0].rows;
  auto video = torch::empty({1, F, 3, S, S});
  for (int64_t l = 0; l < F; ++l) {
    const cv::Mat frame =
        frames[size_t(l)].isContinuous() ? frames[size_t(l)] : frames[size_t(l)].clone();
    video[0][l].copy_(torch::from_blob(frame.data, {S, S, 3}, torch::kUInt8)
                          .permute({2, 0, 1})
                          .to(torch::kFloat)
                          .div(255));
  }
  const auto rest_joints = torch::tensor(rest).view({1, J, 3});
  const auto joints = torch::ones({1, J}, torch::kBool);
  const auto start = joint_grid_place(rest_joints, joints, S);
  const auto spots = point_tracks(video, torch::ones({1, F}, torch::kBool), start, joints);
  const auto heading = track_heading(spots, start, rest_joints, joints)[0].contiguous();
  return {heading.data_ptr<float>(), heading.data_ptr<float>() + F};
}

// The search's terms: the optimization's defaults (masks by foreground_mask, right for the flat
// or graded backdrops the zoo renders) and the config's seed.
OptimizeOptions search_terms(const Config& config) {
  OptimizeOptions terms;
  terms.seed = uint64_t(config.run.seed);
  return terms;
}

// The search from the model's motion: its root turned and moved at a cost (per frame and
// squared radian or unit), so that a pose the silhouette already fits keeps its root. Calibrated
// on the val cases of the zoo and the imported characters (experiments/root-search).
RootSearchOptions start_search_options() {
  RootSearchOptions o;
  o.hold_heading = 0.02f;
  o.hold_depth = 0.2f;
  return o;
}

// Every `step`-th frame of a motion, from frame 0.
Motion every_nth_frame(const Motion& motion, int step) {
  Motion out;
  out.fps = motion.fps / float(step);
  out.joints = motion.joints;
  for (int l = 0; l < motion.frames; l += step, ++out.frames) {
    out.root_translations.push_back(motion.root_translations[size_t(l)]);
    for (int j = 0; j < motion.joints; ++j) out.rotations.push_back(motion.rotation(l, j));
  }
  return out;
}

template <class T>
std::vector<T> every_nth(const std::vector<T>& items, int step) {
  std::vector<T> out;
  for (size_t i = 0; i < items.size(); i += size_t(step)) out.push_back(items[i]);
  return out;
}

}  // namespace

std::vector<render::Camera> widened(std::vector<render::Camera> cameras, float framing) {
  for (render::Camera& c : cameras) {
    c.fx /= framing;
    c.fy /= framing;
  }
  return cameras;
}

FramedCameras search_framing(const std::vector<render::Camera>& cameras, const Asset& asset,
                             const std::vector<cv::Mat>& frames, const Motion& start,
                             const Config& config) {
  // About six frames spread over the clip: the framing is the clip's, a few frames tell it, and
  // the cost then stays the same for a clip of any length.
  constexpr int kFrames = 6;
  const int step = std::max(1, (int(frames.size()) + kFrames - 1) / kFrames);
  const std::vector<cv::Mat> some_frames = every_nth(frames, step);
  // The model's motion and the rest pose: a model that misreads the pose (a whole body turning,
  // an untrained one) must not choose a framing that only its wrong pose fits.
  const std::vector<Motion> starts = {
      every_nth_frame(start, step),
      every_nth_frame(Motion::rest(asset.skeleton, start.frames, start.fps), step)};
  const OptimizeOptions terms = search_terms(config);
  const auto cost_at = [&](float framing) {
    const std::vector<render::Camera> some = every_nth(widened(cameras, framing), step);
    double least = std::numeric_limits<double>::infinity();
    for (const Motion& some_start : starts) {
      const Motion found = search_root(asset.skeleton, asset.mesh, some_start, some, some_frames,
                                       start_search_options(), terms);
      least = std::min(
          least, video_costs(asset.skeleton, asset.mesh, some, some_frames, {found}, terms)[0]);
    }
    return least;
  };
  // From the protocol's framing outward while the cost falls (it falls toward the video's framing
  // and rises past it). Never tighter than the protocol's (which frames the rest pose with a
  // margin): a body turning rigidly fits a little better a little nearer, and its search then
  // moves it in depth (two zoo test fish turns taken to 0.71: the rest pose's search 0.35 off
  // instead of 0.05).
  FramedCameras best;
  double best_cost = cost_at(best.framing);
  for (const float framing : {1.41f, 2.0f, 2.83f, 4.0f}) {
    const double cost = cost_at(framing);
    if (cost >= best_cost) break;
    best_cost = cost, best.framing = framing;
  }
  best.cameras = widened(cameras, best.framing);
  return best;
}

std::optional<std::vector<render::Camera>> search_cameras(const Asset& asset,
                                                          const std::vector<cv::Mat>& frames,
                                                          const Config& config,
                                                          const render::Camera* camera) {
  const OptimizeOptions terms = search_terms(config);
  size_t plain = 0;
  for (const cv::Mat& frame : frames)
    plain += plain_backdrop(frame, terms.background_threshold / 2);
  if (frames.empty() || 2 * plain < frames.size()) return std::nullopt;
  // The protocol's framing, or the subject's cut with its margin (sample.frame_margin).
  const float fov = render::framed_fov_degrees(
      asset.skeleton.rest_positions(), 2.0f,
      config.sample.frame_subject ? float(config.sample.frame_margin) : 1.0f);
  return std::vector<render::Camera>(
      frames.size(), camera ? *camera : render::front_camera(frames[0].cols, 2.0f, 0.0f, fov));
}

std::optional<RootSearch> search_video(const Asset& asset, const std::vector<float>& rest,
                                       const std::vector<cv::Mat>& frames, const Config& config,
                                       const render::Camera* camera) {
  std::optional<std::vector<render::Camera>> cameras =
      search_cameras(asset, frames, config, camera);
  if (!cameras) return std::nullopt;
  RootSearch search;
  search.cameras = std::move(*cameras);
  const Motion still = Motion::rest(asset.skeleton, int(frames.size()), float(config.data.fps));
  // With sample.start_heading = search, frame 0 may face any way (its heading is what the model
  // is then given); else it faces the camera, as in the protocol's videos.
  RootSearchOptions options;
  if (config.sample.start_heading == StartHeading::search) options.first_heading = 0;
  search.motion = search_root(asset.skeleton, asset.mesh, still, search.cameras, frames, options,
                              search_terms(config), spots_heading(rest, frames));
  return search;
}

Motion search_start_root(const std::vector<render::Camera>& cameras, const Asset& asset,
                         const std::vector<cv::Mat>& frames, const Motion& start,
                         const Config& config) {
  return search_root(asset.skeleton, asset.mesh, start, cameras, frames, start_search_options(),
                     search_terms(config));
}

torch::Tensor searched_tracks(const RootSearch& search, const Asset& asset,
                              const std::vector<float>& rest, const Config& config) {
  return projected_tracks(search.cameras, joint_positions(asset.skeleton, search.motion), rest,
                          int(config.data.image_size));
}

torch::Tensor searched_roots(const RootSearch& search, const Asset& asset) {
  // The root (joint 0, parent -1) is its own global: its local transform alone.
  const Skeleton& skeleton = asset.skeleton;
  const Eigen::Matrix4f from_rest = skeleton.rest_local[0].matrix().inverse();
  auto roots = torch::empty({search.motion.frames, 3, 4});
  auto r = roots.accessor<float, 3>();
  for (int l = 0; l < search.motion.frames; ++l) {
    const Eigen::Matrix4f moved = local_transform(skeleton, search.motion, l, 0) * from_rest;
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 4; ++k) r[l][i][k] = moved(i, k);
  }
  return roots;
}

std::vector<double> video_costs(const std::vector<render::Camera>& cameras, const Asset& asset,
                                const std::vector<cv::Mat>& frames,
                                const std::vector<Motion>& motions, const Config& config) {
  return video_costs(asset.skeleton, asset.mesh, cameras, frames, motions, search_terms(config));
}

}  // namespace skelmo::fit
