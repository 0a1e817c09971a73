#include "skelmo/fit/optimize.h"

#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <string>

#include "skelmo/core/error.h"
#include "skelmo/fit/rig.h"
#include "skelmo/fit/targets.h"

namespace skelmo::fit {
namespace {

// The fit's parameters at step 0: rotation offsets delta [L, J, 3] (axis-angle after the rest
// rotation) and root translations [L, 3], of the rest pose or of `start`.
std::pair<torch::Tensor, torch::Tensor> start_parameters(const Skeleton& skeleton, int L,
                                                         const Motion* start) {
  const int J = skeleton.num_joints();
  torch::Tensor delta = torch::zeros({L, J, 3});
  torch::Tensor root = to_tensor(skeleton.rest_local[0].translation).repeat({L, 1});
  if (start) {  // offsets log(rest^-1 * rotation)
    auto d = delta.accessor<float, 3>();
    auto r = root.accessor<float, 2>();
    for (int l = 0; l < L; ++l) {
      for (int c = 0; c < 3; ++c) r[l][c] = start->root_translations[l][c];
      for (int j = 0; j < J; ++j) {
        const Eigen::AngleAxisf offset(skeleton.rest_local[j].rotation.conjugate() *
                                       start->rotation(l, j));
        const Eigen::Vector3f a = offset.angle() * offset.axis();
        for (int c = 0; c < 3; ++c) d[l][j][c] = a[c];
      }
    }
  }
  return {delta.requires_grad_(true), root.requires_grad_(true)};
}

struct Loss {
  torch::Tensor total, silhouette, coverage, flow;  // scalars
};

// The fit's objective at parameters delta [L, J, 3] and root [L, 3]; `visible` [L, S] the
// points' visibility for the flow term (undefined without it).
Loss fit_loss(const Skeleton& skeleton, const Rig& rig, const Targets& targets,
              const OptimizeOptions& o, const torch::Tensor& delta, const torch::Tensor& root,
              const torch::Tensor& visible) {
  const int64_t L = delta.size(0);
  const auto [linear, position] = forward_kinematics(skeleton, rig, delta, root);
  const torch::Tensor px = project(rig, skin(rig, linear, position));  // [L, S, 2] pixels
  Loss loss;
  loss.silhouette = sample_at(rig, targets.outside, px).mean();
  // Coverage: each foreground pixel's distance to its nearest projected point (the nearest
  // found without gradients; the distance to it carries them, as min() would), image units.
  const torch::Tensor near =
      px.gather(1, nearest_points(targets.pixels, px).index.unsqueeze(-1).expand({-1, -1, 2}));
  const torch::Tensor gap = (near - targets.pixels) / rig.size;            // [L, P, 2]
  const torch::Tensor nearest = torch::sqrt((gap * gap).sum(-1) + 1e-10);  // [L, P]
  loss.coverage =
      ((nearest - o.coverage_radius / rig.size).relu().mean(-1) * targets.has_pixels).sum() /
      targets.has_pixels.sum().clamp_min(1);
  loss.total = o.silhouette * loss.silhouette + o.coverage * loss.coverage;
  loss.flow = torch::zeros({});
  if (L > 1 && o.flow > 0) {
    const torch::Tensor from = px.narrow(0, 0, L - 1), to = px.narrow(0, 1, L - 1);
    const torch::Tensor at = from.detach();
    const torch::Tensor moved = sample_at(rig, targets.flow, at);  // [L-1, S, 2]
    const torch::Tensor inside = sample_at(rig, targets.trusted, at, true).squeeze(-1);
    const torch::Tensor weight = visible.narrow(0, 0, L - 1) * inside;  // [L-1, S]
    const torch::Tensor r = (to - from - moved) / rig.size;
    const torch::Tensor robust = torch::sqrt((r * r).sum(-1) + 1e-6) - 1e-3;
    loss.flow = (robust * weight).sum() / weight.sum().clamp_min(1);
    loss.total = loss.total + o.flow * loss.flow;
  }
  if (L > 2) {  // second differences: steady motion costs nothing, only its changes do
    const torch::Tensor dd =
        delta.narrow(0, 2, L - 2) - 2 * delta.narrow(0, 1, L - 2) + delta.narrow(0, 0, L - 2);
    const torch::Tensor dr =
        root.narrow(0, 2, L - 2) - 2 * root.narrow(0, 1, L - 2) + root.narrow(0, 0, L - 2);
    loss.total = loss.total + o.smooth_rotation * (dd * dd).sum(-1).mean() +
                 o.smooth_translation * (dr * dr).sum(-1).mean();
  }
  loss.total = loss.total + o.rest * (delta * delta).sum(-1).mean();
  return loss;
}

}  // namespace

OptimizeResult optimize_motion(const Skeleton& skeleton, const SkinnedMesh& mesh,
                               const std::vector<render::Camera>& cameras,
                               const std::vector<cv::Mat>& frames, float fps,
                               const OptimizeOptions& options, const std::vector<cv::Mat>& masks,
                               const Motion* start) {
  const auto began = std::chrono::steady_clock::now();
  check_inputs(skeleton, mesh, cameras, frames, fps, masks);
  if (start && (start->frames != int(frames.size()) || start->joints != skeleton.num_joints()))
    throw InputError("optimize baseline: the start motion has " + std::to_string(start->frames) +
                     " frames and " + std::to_string(start->joints) + " joints, the video " +
                     std::to_string(frames.size()) + " frames and the skeleton " +
                     std::to_string(skeleton.num_joints()) + " joints");
  const OptimizeOptions& o = options;
  torch::NoGradGuard no_grad;  // precomputation; the fit below turns gradients back on
  const int L = static_cast<int>(frames.size()), J = skeleton.num_joints();
  const Rig rig = make_rig(skeleton, mesh, cameras, L, o);
  const Targets targets = make_targets(frames, masks, rig, o);
  auto [delta, root] = start_parameters(skeleton, L, start);
  // Two groups: the root translation's depth is weakly observed, and Adam moves a parameter by
  // about its learning rate per step whatever the gradient's size, so it gets a smaller one.
  std::vector<torch::optim::OptimizerParamGroup> groups;
  groups.emplace_back(std::vector<torch::Tensor>{delta},
                      std::make_unique<torch::optim::AdamOptions>(o.learning_rate));
  groups.emplace_back(std::vector<torch::Tensor>{root},
                      std::make_unique<torch::optim::AdamOptions>(o.translation_learning_rate));
  torch::optim::Adam adam(std::move(groups), torch::optim::AdamOptions(o.learning_rate));
  const double base_lr[2] = {o.learning_rate, o.translation_learning_rate};
  torch::Tensor visible;
  OptimizeResult result;
  for (int step = 0; step < o.iterations; ++step) {
    if (L > 1 && o.flow > 0 && step % std::max(1, o.visibility_every) == 0)
      visible = visibility(skeleton, mesh, to_motion(skeleton, delta, root, fps), cameras, rig);
    const double progress = double(step) / std::max(1, o.iterations - 1);
    const double decay = 0.1 + 0.45 * (1 + std::cos(M_PI * progress));  // 1 -> 0.1
    for (size_t g = 0; g < adam.param_groups().size(); ++g)
      static_cast<torch::optim::AdamOptions&>(adam.param_groups()[g].options())
          .lr(base_lr[g] * decay);

    torch::AutoGradMode grad(true);
    const Loss loss = fit_loss(skeleton, rig, targets, o, delta, root, visible);
    adam.zero_grad();
    loss.total.backward();
    // Coarse to fine: the root alone first, so the limbs do not bend to make up for a figure
    // placed at the wrong depth (a local minimum the fit does not leave).
    if (step < o.root_only_fraction * o.iterations && J > 1)
      delta.mutable_grad().narrow(1, 1, J - 1).zero_();
    adam.step();
    result.silhouette = loss.silhouette.item<double>();
    result.coverage = loss.coverage.item<double>();
    result.flow = loss.flow.item<double>();
  }
  result.motion = to_motion(skeleton, delta, root, fps);
  result.positions = joint_positions(skeleton, result.motion);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  return result;
}

}  // namespace skelmo::fit
