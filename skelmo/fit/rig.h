#pragma once
// The differentiable skinned surface that the optimization baseline, the root search and the
// video costs pose and project (fit/optimize.h): the skeleton, skin and cameras as tensors, and
// what each of them does with them. S = the surface points the fit skins (area-weighted samples
// of the mesh, asset/surface.h), L = frames.
#include <torch/torch.h>

#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "skelmo/asset/motion.h"
#include "skelmo/asset/surface.h"
#include "skelmo/fit/optimize.h"
#include "skelmo/render/camera.h"

namespace skelmo::fit {

// Rodrigues' formula, R = I + A [a]x + B [a]x^2 with A = sin t / t, B = (1 - cos t) / t^2, and
// their Taylor series near t = 0 (where the closed forms' gradients are not finite).
// a [..., 3] -> [..., 3, 3].
torch::Tensor axis_angle_to_matrix(const torch::Tensor& a);

struct Rig {
  torch::Tensor rest_rotation;            // [J, 3, 3]
  torch::Tensor rest_scale;               // [J, 3]
  torch::Tensor rest_translation;         // [J, 3]
  torch::Tensor inverse_bind;             // [J, 3, 4]
  torch::Tensor weights;                  // [S, J] skin weights of the points
  torch::Tensor bind;                     // [S, 3] bind positions of the points
  SurfaceSamples samples;                 // [S] where the points lie on the mesh
  torch::Tensor camera_rotation;          // [L, 3, 3] world -> camera
  torch::Tensor camera_translation;       // [L, 3]
  torch::Tensor intrinsics;               // [L, 4] fx, fy, cx, cy in pixels
  float width = 0, height = 0, size = 0;  // image size, size = max(width, height)
};

// `o.points` surface points (seed o.seed) and `cameras` [L] or one for all, for `frames` frames.
Rig make_rig(const Skeleton& skeleton, const SkinnedMesh& mesh,
             const std::vector<render::Camera>& cameras, int frames, const OptimizeOptions& o);

// Global joint rotations*scales [L, J, 3, 3] and positions [L, J, 3] of rotation offsets
// `delta` [L, J, 3] (axis-angle, applied after the rest rotation) and root translations [L, 3].
std::pair<torch::Tensor, torch::Tensor> forward_kinematics(const Skeleton& skeleton, const Rig& rig,
                                                           const torch::Tensor& delta,
                                                           const torch::Tensor& root);

// Linear blend skinning of the surface points: [L, S, 3] world positions of global joint
// transforms `linear` [L, J, 3, 3] and `position` [L, J, 3].
torch::Tensor skin(const Rig& rig, const torch::Tensor& linear, const torch::Tensor& position);

// For each query point [L, P, 2], its nearest point of `points` [L, S, 2]: the first index of
// least distance [L, P] int64 and the squared distance [L, P] (inf without points). Brute force
// without autograd (the fit's and the root search's largest cost; as a dense [L, P, S] tensor
// with gradients it would be larger still).
struct Nearest {
  torch::Tensor index, squared_distance;
};
Nearest nearest_points(const torch::Tensor& queries, const torch::Tensor& points);

// Pixel coordinates [L, S, 2] of world points [L, S, 3].
torch::Tensor project(const Rig& rig, const torch::Tensor& world);

// Samples images [L, C, H, W] at pixel coordinates [L, S, 2]: [L, S, C], bilinear or nearest.
torch::Tensor sample_at(const Rig& rig, const torch::Tensor& images, const torch::Tensor& pixels,
                        bool nearest = false);

// v -> [3].
torch::Tensor to_tensor(const Eigen::Vector3f& v);

// CV_32F or CV_32FC2 [H, W, C] -> [C, H, W].
torch::Tensor from_mat(const cv::Mat& m);

// The world move of a point at camera depth z whose projection moves by (du, dv) pixels, plus
// `along` the camera's axis.
Eigen::Vector3f image_move_to_world(const render::Camera& camera, float du, float dv, float z,
                                    float along = 0);

// The surface points of the mesh posed by `motion`, per frame: [L, S, 3] world.
torch::Tensor posed_points(const Skeleton& skeleton, const SkinnedMesh& mesh, const Rig& rig,
                           const Motion& motion);

// The motion of rotation offsets `delta` [L, J, 3] and root translations `root` [L, 3].
Motion to_motion(const Skeleton& skeleton, const torch::Tensor& delta, const torch::Tensor& root,
                 float fps);

// Per frame and surface point, 1 where the point is the surface seen at its pixel in a z-buffer
// of the mesh posed with `motion` (render_views' depth test). [L, S]
torch::Tensor visibility(const Skeleton& skeleton, const SkinnedMesh& mesh, const Motion& motion,
                         const std::vector<render::Camera>& cameras, const Rig& rig);

}  // namespace skelmo::fit
