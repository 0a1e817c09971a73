#include "skelmo/fit/root_search.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "skelmo/core/error.h"
#include "skelmo/fit/rig.h"
#include "skelmo/fit/targets.h"

namespace skelmo::fit {
namespace {

// The hypotheses: H headings x D depths, N = H * D, heading-major.
struct Hypotheses {
  std::vector<float> heading, depth;  // [N] radians about +Y, units along the view
  int count() const { return int(heading.size()); }
};

Hypotheses hypotheses(const RootSearchOptions& search) {
  const int H = search.headings, D = int(search.depths.size());
  Hypotheses h{std::vector<float>(H * D), std::vector<float>(H * D)};
  for (int a = 0; a < H; ++a)
    for (int d = 0; d < D; ++d) {
      h.heading[a * D + d] = float(std::remainder(2 * M_PI * a / H, 2 * M_PI));
      h.depth[a * D + d] = search.depths[d];
    }
  return h;
}

// Every frame's hypotheses scored against the video.
struct Scores {
  torch::Tensor score;       // [L, N] silhouette and coverage terms after the slide
  torch::Tensor shift;       // [L, N, 2] the slide in pixels
  torch::Tensor mean_depth;  // [L, N] the points' mean camera depth
};

// Each frame's surface points `world` [L, S, 3] turned about the vertical through its centre
// `centre` [L, 3] by each hypothesis' heading, moved along the view by its depth, projected,
// slid onto the foreground's centroid and scored.
Scores score_frames(const Rig& rig, const Targets& targets, const OptimizeOptions& o,
                    const Hypotheses& hyp, const torch::Tensor& world,
                    const torch::Tensor& centre) {
  const int N = hyp.count();
  const int64_t L = world.size(0), S = world.size(1);
  // Turned [L, N, S, 3] (x' = x cos + z sin, z' = -x sin + z cos).
  const torch::Tensor d = (world - centre.unsqueeze(1)).unsqueeze(1);  // [L, 1, S, 3]
  const torch::Tensor cs = torch::tensor(hyp.heading).cos().view({1, N, 1}),
                      sn = torch::tensor(hyp.heading).sin().view({1, N, 1});
  const torch::Tensor x = d.select(3, 0), y = d.select(3, 1), z = d.select(3, 2);  // [L, 1, S]
  const torch::Tensor turned =
      torch::stack({cs * x + sn * z, y.expand({L, N, S}), -sn * x + cs * z}, -1) +
      centre.view({L, 1, 1, 3});  // [L, N, S, 3]
  // Camera coordinates [L, N, S, 3], moved along the view by the hypothesis' depth.
  torch::Tensor camera =
      torch::matmul(turned.view({L, N * S, 3}), rig.camera_rotation.transpose(1, 2)) +
      rig.camera_translation.unsqueeze(1);  // [L, N * S, 3]
  camera = camera.view({L, N, S, 3});
  camera.select(3, 2).add_(torch::tensor(hyp.depth).view({1, N, 1}));
  const torch::Tensor zc = camera.select(3, 2).clamp_min(1e-3);  // [L, N, S]
  const torch::Tensor k = rig.intrinsics.view({L, 1, 1, 4});
  torch::Tensor px = torch::stack({k.select(3, 0) * camera.select(3, 0) / zc + k.select(3, 2),
                                   k.select(3, 1) * camera.select(3, 1) / zc + k.select(3, 3)},
                                  -1);  // [L, N, S, 2]
  Scores s;
  s.shift = centroid_shift(targets, px);  // [L, N, 2]
  px = px + s.shift.unsqueeze(2);
  s.score = data_terms(rig, targets, o, px).contiguous();  // [L, N]
  s.mean_depth = zc.mean(-1);
  return s;
}

// Frames [begin, begin + n) of what scoring reads per frame: the cameras and the targets.
Rig frames_of(const Rig& rig, int64_t begin, int64_t n) {
  Rig r = rig;
  r.camera_rotation = rig.camera_rotation.narrow(0, begin, n);
  r.camera_translation = rig.camera_translation.narrow(0, begin, n);
  r.intrinsics = rig.intrinsics.narrow(0, begin, n);
  return r;
}

Targets frames_of(const Targets& t, int64_t begin, int64_t n) {
  Targets r;
  r.outside = t.outside.narrow(0, begin, n);
  r.pixels = t.pixels.narrow(0, begin, n);
  r.has_pixels = t.has_pixels.narrow(0, begin, n);
  r.centroid = t.centroid.narrow(0, begin, n);
  return r;
}

// score_frames a few frames at a time: its [frames, N, S] tensors then stay near a million
// values (a few MB, in cache, and below glibc's 32 MB threshold above which every allocation
// is a fresh mmap, page-faulted in again: 30% of the search at 40 frames at once).
Scores score_hypotheses(const Rig& rig, const Targets& targets, const OptimizeOptions& o,
                        const Hypotheses& hyp, const torch::Tensor& world,
                        const torch::Tensor& centre) {
  const int64_t L = world.size(0),
                per_chunk = std::max<int64_t>(1, (1 << 20) / (hyp.count() * world.size(1)));
  std::vector<torch::Tensor> score, shift, mean_depth;
  for (int64_t begin = 0; begin < L; begin += per_chunk) {
    const int64_t n = std::min(per_chunk, L - begin);
    const Scores s = score_frames(frames_of(rig, begin, n), frames_of(targets, begin, n), o, hyp,
                                  world.narrow(0, begin, n), centre.narrow(0, begin, n));
    score.push_back(s.score);
    shift.push_back(s.shift);
    mean_depth.push_back(s.mean_depth);
  }
  return {torch::cat(score), torch::cat(shift), torch::cat(mean_depth)};
}

// The hypothesis of each frame [L] on the sequence of least total cost: the scores [L, N], a
// squared change between consecutive frames, a squared pull toward `prior` [L] (or none), the
// squared cost of every frame's turn and depth away from the start's and frame 0's pull to
// heading 0 and depth 0.
std::vector<int> viterbi(const torch::Tensor& score, const Hypotheses& hyp,
                         const std::vector<float>& prior, const RootSearchOptions& search) {
  const int L = int(score.size(0)), N = hyp.count();
  const std::vector<float>&heading = hyp.heading, &depth = hyp.depth;
  const auto sc = score.accessor<float, 2>();
  // cost[l][n]: the least total cost of a sequence ending in n at l.
  const auto wrapped = [](float a) { return float(std::remainder(a, 2 * M_PI)); };
  const auto unary = [&](int l, int n) {
    const float off = prior.empty() ? 0.0f : wrapped(heading[n] - prior[l]);
    return sc[l][n] + search.prior * off * off + search.hold_heading * heading[n] * heading[n] +
           search.hold_depth * depth[n] * depth[n];
  };
  std::vector<float> step(size_t(N) * N);
  for (int a = 0; a < N; ++a)
    for (int b = 0; b < N; ++b) {
      const float dh = wrapped(heading[a] - heading[b]), dz = depth[a] - depth[b];
      step[size_t(a) * N + b] = search.turn * dh * dh + search.depth * dz * dz;
    }
  std::vector<float> cost(N), next(N);
  std::vector<int> from(size_t(L) * N, 0);
  for (int n = 0; n < N; ++n)
    cost[n] = unary(0, n) + search.first_heading * heading[n] * heading[n] +
              search.first_depth * depth[n] * depth[n];
  for (int l = 1; l < L; ++l) {
    for (int b = 0; b < N; ++b) {
      float best = std::numeric_limits<float>::infinity();
      for (int a = 0; a < N; ++a) {
        const float total = cost[a] + step[size_t(a) * N + b];
        if (total < best) best = total, from[size_t(l) * N + b] = a;
      }
      next[b] = best + unary(l, b);
    }
    std::swap(cost, next);
  }
  std::vector<int> chosen(L);
  chosen[L - 1] = int(std::min_element(cost.begin(), cost.end()) - cost.begin());
  for (int l = L - 1; l > 0; --l) chosen[l - 1] = from[size_t(l) * N + chosen[l]];

  return chosen;
}

}  // namespace

Motion search_root(const Skeleton& skeleton, const SkinnedMesh& mesh, const Motion& start,
                   const std::vector<render::Camera>& cameras, const std::vector<cv::Mat>& frames,
                   const RootSearchOptions& search, const OptimizeOptions& terms,
                   const std::vector<float>& prior, const std::vector<cv::Mat>& masks) {
  check_inputs(skeleton, mesh, cameras, frames, start.fps, masks);
  const int L = int(frames.size()), J = skeleton.num_joints();
  if (start.frames != L || start.joints != J)
    throw InputError("root search: a start motion of " + std::to_string(start.frames) +
                     " frames of " + std::to_string(start.joints) + " joints for " +
                     std::to_string(L) + " frames of " + std::to_string(J) + " joints");
  if (!prior.empty() && int(prior.size()) != L)
    throw InputError("root search: " + std::to_string(prior.size()) + " prior headings for " +
                     std::to_string(L) + " frames");
  if (search.headings < 1 || search.depths.empty())
    throw InputError("root search: no headings or no depths to search");
  torch::NoGradGuard no_grad;
  OptimizeOptions o = terms;
  o.points = search.points;
  o.flow = 0;  // the targets' flow is not used
  const Rig rig = make_rig(skeleton, mesh, cameras, L, o);
  const Targets targets = make_targets(frames, masks, rig, o);
  const Hypotheses hyp = hypotheses(search);
  // Each frame turns about the vertical through its joints' centroid.
  const JointPositions joints = joint_positions(skeleton, start);
  std::vector<Eigen::Vector3f> centres(size_t(L), Eigen::Vector3f::Zero());
  auto centre = torch::empty({L, 3});
  for (int l = 0; l < L; ++l) {
    for (int j = 0; j < J; ++j) centres[size_t(l)] += joints.at(l, j);
    centres[size_t(l)] /= float(J);
    centre[l].copy_(to_tensor(centres[size_t(l)]));
  }
  const Scores s =
      score_hypotheses(rig, targets, o, hyp, posed_points(skeleton, mesh, rig, start), centre);
  const std::vector<int> chosen = viterbi(s.score, hyp, prior, search);

  // The start turned and moved per frame: the slide and depth in camera coordinates, at the
  // points' mean depth, back to the world.
  Motion motion = start;
  for (int l = 0; l < L; ++l) {
    const int n = chosen[l];
    const render::Camera& cam = cameras[cameras.size() == 1 ? 0 : l];
    const float zm = s.mean_depth[l][n].item<float>();
    const Eigen::Quaternionf turn(Eigen::AngleAxisf(hyp.heading[n], Eigen::Vector3f::UnitY()));
    motion.rotation(l, 0) = turn * motion.rotation(l, 0);
    Eigen::Vector3f& root = motion.root_translations[size_t(l)];
    const Eigen::Vector3f& c = centres[size_t(l)];
    root = turn * (root - c) + c +
           image_move_to_world(cam, s.shift[l][n][0].item<float>(), s.shift[l][n][1].item<float>(),
                               zm, hyp.depth[n]);
  }
  return motion;
}

std::vector<double> video_costs(const Skeleton& skeleton, const SkinnedMesh& mesh,
                                const std::vector<render::Camera>& cameras,
                                const std::vector<cv::Mat>& frames,
                                const std::vector<Motion>& motions, const OptimizeOptions& terms,
                                const std::vector<cv::Mat>& masks) {
  torch::NoGradGuard no_grad;
  const int L = int(frames.size());
  check_inputs(skeleton, mesh, cameras, frames, motions.empty() ? 1.0f : motions[0].fps, masks);
  for (const Motion& motion : motions)
    if (motion.frames != L || motion.joints != skeleton.num_joints())
      throw InputError("video costs: a motion of " + std::to_string(motion.frames) + " frames of " +
                       std::to_string(motion.joints) + " joints for " + std::to_string(L) +
                       " frames of " + std::to_string(skeleton.num_joints()) + " joints");
  OptimizeOptions o = terms;
  o.flow = 0;
  const Rig rig = make_rig(skeleton, mesh, cameras, L, o);
  const Targets targets = make_targets(frames, masks, rig, o);
  const double seen = std::max(1.0, targets.has_pixels.sum().item<double>());
  std::vector<double> costs;
  for (const Motion& motion : motions) {
    const torch::Tensor px = project(rig, posed_points(skeleton, mesh, rig, motion)).unsqueeze(1);
    costs.push_back(data_terms(rig, targets, o, px).sum().item<double>() / seen);
  }
  return costs;
}

}  // namespace skelmo::fit
