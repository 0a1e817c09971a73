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

// The rest surface points turned about the vertical through `centre` by each hypothesis'
// heading, moved along the view by its depth, projected, slid onto the foreground's centroid
// and scored.
Scores score_hypotheses(const Skeleton& skeleton, const Rig& rig, const Targets& targets,
                        const OptimizeOptions& o, const Hypotheses& hyp, const torch::Tensor& c) {
  const int J = skeleton.num_joints(), N = hyp.count();
  const int64_t L = rig.camera_rotation.size(0);
  // The rest surface points [S, 3], turned [N, S, 3] (x' = x cos + z sin, z' = -x sin + z cos).
  const torch::Tensor rest_root = to_tensor(skeleton.rest_local[0].translation).view({1, 3});
  const auto [linear, position] =
      forward_kinematics(skeleton, rig, torch::zeros({1, J, 3}), rest_root);
  const torch::Tensor d = skin(rig, linear, position)[0] - c;  // [S, 3]
  const torch::Tensor cs = torch::tensor(hyp.heading).cos().view({N, 1}),
                      sn = torch::tensor(hyp.heading).sin().view({N, 1});
  const torch::Tensor x = d.select(1, 0).unsqueeze(0), y = d.select(1, 1).unsqueeze(0),
                      z = d.select(1, 2).unsqueeze(0);  // [1, S]
  const torch::Tensor turned =
      torch::stack({cs * x + sn * z, y.expand({N, -1}), -sn * x + cs * z}, -1) + c;  // [N, S, 3]
  // Per frame, camera coordinates [L, N, S, 3], moved along the view by the hypothesis' depth.
  const int64_t S = turned.size(1);
  torch::Tensor camera =
      torch::matmul(turned.view({1, N * S, 3}), rig.camera_rotation.transpose(1, 2)) +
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

// The hypothesis of each frame [L] on the sequence of least total cost: the scores [L, N], a
// squared change between consecutive frames, a squared pull toward `prior` [L] (or none) and
// frame 0's pull to heading 0 and depth 0.
std::vector<int> viterbi(const torch::Tensor& score, const Hypotheses& hyp,
                         const std::vector<float>& prior, const RootSearchOptions& search) {
  const int L = int(score.size(0)), N = hyp.count();
  const std::vector<float>&heading = hyp.heading, &depth = hyp.depth;
  const auto sc = score.accessor<float, 2>();
  // cost[l][n]: the least total cost of a sequence ending in n at l.
  const auto wrapped = [](float a) { return float(std::remainder(a, 2 * M_PI)); };
  const auto unary = [&](int l, int n) {
    const float off = prior.empty() ? 0.0f : wrapped(heading[n] - prior[l]);
    return sc[l][n] + search.prior * off * off;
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

Motion search_root(const Skeleton& skeleton, const SkinnedMesh& mesh,
                   const std::vector<render::Camera>& cameras, const std::vector<cv::Mat>& frames,
                   float fps, const RootSearchOptions& search, const OptimizeOptions& terms,
                   const std::vector<float>& prior, const std::vector<cv::Mat>& masks) {
  check_inputs(skeleton, mesh, cameras, frames, fps, masks);
  const int L = int(frames.size()), J = skeleton.num_joints();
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
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  for (const Eigen::Vector3f& p : skeleton.rest_positions()) centre += p;
  centre /= float(J);
  const Scores s = score_hypotheses(skeleton, rig, targets, o, hyp, to_tensor(centre));
  const std::vector<int> chosen = viterbi(s.score, hyp, prior, search);

  // The rest pose turned and moved per frame: the slide and depth in camera coordinates, at the
  // points' mean depth, back to the world.
  Motion motion = Motion::rest(skeleton, L, fps);
  for (int l = 0; l < L; ++l) {
    const int n = chosen[l];
    const render::Camera& cam = cameras[cameras.size() == 1 ? 0 : l];
    const float zm = s.mean_depth[l][n].item<float>();
    const Eigen::Quaternionf turn(Eigen::AngleAxisf(hyp.heading[n], Eigen::Vector3f::UnitY()));
    motion.rotation(l, 0) = turn * motion.rotation(l, 0);
    Eigen::Vector3f& root = motion.root_translations[size_t(l)];
    root = turn * (root - centre) + centre +
           image_move_to_world(cam, s.shift[l][n][0].item<float>(), s.shift[l][n][1].item<float>(),
                               zm, hyp.depth[n]);
  }
  return motion;
}

namespace {

// What video_costs and slide_to_silhouette share: inputs checked, rig and targets built.
struct Scoring {
  OptimizeOptions options;
  Rig rig;
  Targets targets;
};
Scoring scoring(const Skeleton& skeleton, const SkinnedMesh& mesh,
                const std::vector<render::Camera>& cameras, const std::vector<cv::Mat>& frames,
                const std::vector<Motion>& motions, const OptimizeOptions& terms,
                const std::vector<cv::Mat>& masks) {
  const int L = int(frames.size());
  check_inputs(skeleton, mesh, cameras, frames, motions.empty() ? 1.0f : motions[0].fps, masks);
  for (const Motion& motion : motions)
    if (motion.frames != L || motion.joints != skeleton.num_joints())
      throw InputError("video costs: a motion of " + std::to_string(motion.frames) + " frames of " +
                       std::to_string(motion.joints) + " joints for " + std::to_string(L) +
                       " frames of " + std::to_string(skeleton.num_joints()) + " joints");
  Scoring s;
  s.options = terms;
  s.options.flow = 0;
  s.rig = make_rig(skeleton, mesh, cameras, L, s.options);
  s.targets = make_targets(frames, masks, s.rig, s.options);
  return s;
}

}  // namespace

std::vector<double> video_costs(const Skeleton& skeleton, const SkinnedMesh& mesh,
                                const std::vector<render::Camera>& cameras,
                                const std::vector<cv::Mat>& frames,
                                const std::vector<Motion>& motions, const OptimizeOptions& terms,
                                const std::vector<cv::Mat>& masks, bool slid) {
  torch::NoGradGuard no_grad;
  const Scoring s = scoring(skeleton, mesh, cameras, frames, motions, terms, masks);
  const double seen = std::max(1.0, s.targets.has_pixels.sum().item<double>());
  std::vector<double> costs;
  for (const Motion& motion : motions) {
    torch::Tensor px = project(s.rig, posed_points(skeleton, mesh, s.rig, motion)).unsqueeze(1);
    if (slid) px = px + centroid_shift(s.targets, px).unsqueeze(2);  // [L, 1, S, 2]
    costs.push_back(data_terms(s.rig, s.targets, s.options, px).sum().item<double>() / seen);
  }
  return costs;
}

Motion slide_to_silhouette(const Skeleton& skeleton, const SkinnedMesh& mesh,
                           const std::vector<render::Camera>& cameras,
                           const std::vector<cv::Mat>& frames, const Motion& motion,
                           const OptimizeOptions& terms, const std::vector<cv::Mat>& masks) {
  torch::NoGradGuard no_grad;
  const Scoring s = scoring(skeleton, mesh, cameras, frames, {motion}, terms, masks);
  const torch::Tensor world = posed_points(skeleton, mesh, s.rig, motion);  // [L, S, 3]
  const torch::Tensor shift =
      centroid_shift(s.targets, project(s.rig, world).unsqueeze(1)).squeeze(1);  // [L, 2]
  // The shift in camera coordinates at the points' mean depth, back to the world.
  const torch::Tensor depth = (torch::matmul(world, s.rig.camera_rotation.transpose(1, 2)) +
                               s.rig.camera_translation.unsqueeze(1))
                                  .select(2, 2)
                                  .mean(1);  // [L]
  Motion slid = motion;
  for (int l = 0; l < motion.frames; ++l) {
    const render::Camera& cam = cameras[cameras.size() == 1 ? 0 : l];
    slid.root_translations[size_t(l)] += image_move_to_world(
        cam, shift[l][0].item<float>(), shift[l][1].item<float>(), depth[l].item<float>());
  }
  return slid;
}
}  // namespace skelmo::fit
