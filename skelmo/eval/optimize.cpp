#include "skelmo/eval/optimize.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <random>
#include <string>

#include "skelmo/core/error.h"
#include "skelmo/eval/metrics.h"
#include "skelmo/render/foreground.h"
#include "skelmo/render/rasterizer.h"
#include "skelmo/render/skinned.h"

namespace skelmo::eval {
namespace {

namespace F = torch::nn::functional;

// Rodrigues' formula, R = I + A [a]x + B [a]x^2 with A = sin t / t, B = (1 - cos t) / t^2, and
// their Taylor series near t = 0 (where the closed forms' gradients are not finite).
// a [..., 3] -> [..., 3, 3].
torch::Tensor axis_angle_to_matrix(const torch::Tensor& a) {
  const torch::Tensor t2 = (a * a).sum(-1, true).unsqueeze(-1);  // [..., 1, 1]
  const torch::Tensor safe = t2.clamp_min(1e-6);
  const torch::Tensor t = torch::sqrt(safe);
  const torch::Tensor small = t2 < 1e-6;
  const torch::Tensor A = torch::where(small, 1 - t2 / 6, torch::sin(t) / t);
  const torch::Tensor B = torch::where(small, 0.5 - t2 / 24, (1 - torch::cos(t)) / safe);
  const torch::Tensor x = a.select(-1, 0), y = a.select(-1, 1), z = a.select(-1, 2);
  const torch::Tensor o = torch::zeros_like(x);
  std::vector<int64_t> shape = a.sizes().vec();
  shape.back() = 3;
  shape.push_back(3);
  const torch::Tensor K = torch::stack({o, -z, y, z, o, -x, -y, x, o}, -1).view(shape);
  return torch::eye(3, a.options()) + A * K + B * torch::matmul(K, K);
}

torch::Tensor to_tensor(const Eigen::Matrix3f& m) {
  torch::Tensor t = torch::empty({3, 3});
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) t[r][c] = m(r, c);
  return t;
}

torch::Tensor to_tensor(const Eigen::Vector3f& v) {
  return torch::tensor({v.x(), v.y(), v.z()});
}

// The skeleton, skin and cameras as tensors. S = the surface points the fit skins.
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

// Global joint rotations*scales [L, J, 3, 3] and positions [L, J, 3] of rotation offsets
// `delta` [L, J, 3] (axis-angle, applied after the rest rotation) and root translations [L, 3].
std::pair<torch::Tensor, torch::Tensor> forward_kinematics(const Skeleton& skeleton, const Rig& rig,
                                                           const torch::Tensor& delta,
                                                           const torch::Tensor& root) {
  const torch::Tensor local =
      torch::matmul(rig.rest_rotation.unsqueeze(0), axis_angle_to_matrix(delta)) *
      rig.rest_scale.unsqueeze(0).unsqueeze(2);  // [L, J, 3, 3]: R S (columns scaled)
  std::vector<torch::Tensor> linear(skeleton.num_joints()), position(skeleton.num_joints());
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    const int p = skeleton.parents[j];
    const torch::Tensor l = local.select(1, j);
    if (p < 0) {
      linear[j] = l;
      position[j] = root;
    } else {
      linear[j] = torch::matmul(linear[p], l);
      position[j] = torch::matmul(linear[p], rig.rest_translation[j]) + position[p];
    }
  }
  return {torch::stack(linear, 1), torch::stack(position, 1)};
}

// Linear blend skinning of the surface points: [L, S, 3] world positions.
torch::Tensor skin(const Rig& rig, const torch::Tensor& linear, const torch::Tensor& position) {
  // G * inverse_bind per joint: [L, J, 3, 4].
  const torch::Tensor skinning =
      torch::cat({torch::matmul(linear, rig.inverse_bind.narrow(2, 0, 3).unsqueeze(0)),
                  torch::matmul(linear, rig.inverse_bind.narrow(2, 3, 1).unsqueeze(0)) +
                      position.unsqueeze(-1)},
                 -1);
  const int64_t L = skinning.size(0), J = skinning.size(1), S = rig.weights.size(0);
  // Blended per point by one GEMM [S, J] x [J, L * 12] (a broadcast matmul would expand the
  // weights to [L, S, J]), then applied to the bind positions elementwise.
  const torch::Tensor blended =
      torch::matmul(rig.weights, skinning.reshape({L, J, 12}).transpose(0, 1).reshape({J, L * 12}))
          .view({S, L, 3, 4})
          .transpose(0, 1);  // [L, S, 3, 4]
  return (blended.narrow(3, 0, 3) * rig.bind.view({1, S, 1, 3})).sum(-1) + blended.select(3, 3);
}

// For each query point [L, P, 2] the index of its nearest point of `points` [L, S, 2]: [L, P]
// int64. Brute force without autograd (the fit's largest cost if done as a dense [L, P, S]
// tensor with gradients).
torch::Tensor nearest_indices(const torch::Tensor& queries, const torch::Tensor& points) {
  const torch::Tensor q = queries.contiguous(), x = points.detach().contiguous();
  const int64_t L = q.size(0), P = q.size(1), S = x.size(1);
  torch::Tensor out = torch::empty({L, P}, torch::kInt64);
  const float* qd = q.data_ptr<float>();
  const float* xd = x.data_ptr<float>();
  int64_t* od = out.data_ptr<int64_t>();
  at::parallel_for(0, L * P, 64, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      const float* a = qd + i * 2;
      const float* base = xd + (i / P) * S * 2;
      float best = std::numeric_limits<float>::infinity();
      int64_t best_index = 0;
      for (int64_t k = 0; k < S; ++k) {
        const float dx = base[2 * k] - a[0], dy = base[2 * k + 1] - a[1];
        const float d = dx * dx + dy * dy;
        if (d < best) best = d, best_index = k;
      }
      od[i] = best_index;
    }
  });
  return out;
}

// Pixel coordinates [L, S, 2] of world points [L, S, 3].
torch::Tensor project(const Rig& rig, const torch::Tensor& world) {
  const torch::Tensor c = torch::matmul(world, rig.camera_rotation.transpose(1, 2)) +
                          rig.camera_translation.unsqueeze(1);
  const torch::Tensor z = c.select(2, 2).clamp_min(1e-3);
  const torch::Tensor& k = rig.intrinsics;
  const torch::Tensor u =
      k.select(1, 0).unsqueeze(1) * c.select(2, 0) / z + k.select(1, 2).unsqueeze(1);
  const torch::Tensor v =
      k.select(1, 1).unsqueeze(1) * c.select(2, 1) / z + k.select(1, 3).unsqueeze(1);
  return torch::stack({u, v}, -1);
}

// grid_sample coordinates (align_corners = false) [L, 1, S, 2] of pixel coordinates [L, S, 2].
torch::Tensor to_grid(const Rig& rig, const torch::Tensor& pixels) {
  const torch::Tensor scale = torch::tensor({2.0f / rig.width, 2.0f / rig.height});
  return (pixels * scale - 1).unsqueeze(1);
}

// Samples images [L, C, H, W] at pixel coordinates [L, S, 2]: [L, S, C].
torch::Tensor sample(const Rig& rig, const torch::Tensor& images, const torch::Tensor& pixels,
                     bool nearest = false) {
  auto options = F::GridSampleFuncOptions().padding_mode(torch::kBorder).align_corners(false);
  if (nearest) options.mode(torch::kNearest);
  return F::grid_sample(images, to_grid(rig, pixels), options).squeeze(2).transpose(1, 2);
}

torch::Tensor from_mat(const cv::Mat& m) {  // CV_32F or CV_32FC2 [H, W, C] -> [C, H, W]
  const cv::Mat c = m.isContinuous() ? m : m.clone();
  return torch::from_blob(c.data, {c.rows, c.cols, c.channels()}, torch::kFloat32)
      .permute({2, 0, 1})
      .clone();
}

Rig make_rig(const Skeleton& skeleton, const SkinnedMesh& mesh,
             const std::vector<render::Camera>& cameras, int frames, const OptimizeOptions& o) {
  const int J = skeleton.num_joints();
  Rig rig;
  std::vector<torch::Tensor> rotation, scale, translation, inverse_bind;
  for (int j = 0; j < J; ++j) {
    const Transform& t = skeleton.rest_local[j];
    rotation.push_back(to_tensor(t.rotation.toRotationMatrix()));
    scale.push_back(to_tensor(t.scale));
    translation.push_back(to_tensor(t.translation));
    torch::Tensor ib = torch::empty({3, 4});
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) ib[r][c] = mesh.inverse_bind[j](r, c);
    inverse_bind.push_back(ib);
  }
  rig.rest_rotation = torch::stack(rotation);
  rig.rest_scale = torch::stack(scale);
  rig.rest_translation = torch::stack(translation);
  rig.inverse_bind = torch::stack(inverse_bind);

  // Points drawn on the surface by area (vertices are far too uneven: a tube's rings can lie
  // many pixels apart), each skinned with its face's bind positions and weights interpolated.
  rig.samples = sample_surface(mesh.vertices, mesh.faces, o.points, o.seed);
  const int S = o.points;
  rig.weights = torch::zeros({S, J});
  rig.bind = torch::zeros({S, 3});
  auto w = rig.weights.accessor<float, 2>();
  auto b = rig.bind.accessor<float, 2>();
  for (int i = 0; i < S; ++i) {
    const Eigen::Vector3i& f = mesh.faces[rig.samples.faces[i]];
    const Eigen::Vector2f& bary = rig.samples.barycentrics[i];
    const float share[3] = {1 - bary[0] - bary[1], bary[0], bary[1]};
    for (int corner = 0; corner < 3; ++corner) {
      const int v = f[corner];
      for (int k = mesh.influence_offsets[v]; k < mesh.influence_offsets[v + 1]; ++k)
        w[i][mesh.influence_joints[k]] += share[corner] * mesh.influence_weights[k];
      for (int c = 0; c < 3; ++c) b[i][c] += share[corner] * mesh.bind_vertices[v][c];
    }
  }

  std::vector<torch::Tensor> camera_rotation, camera_translation, intrinsics;
  for (int l = 0; l < frames; ++l) {
    const render::Camera& c = cameras[cameras.size() == 1 ? 0 : l];
    camera_rotation.push_back(to_tensor(c.rotation));
    camera_translation.push_back(to_tensor(c.translation));
    intrinsics.push_back(torch::tensor({c.fx, c.fy, c.cx, c.cy}));
  }
  rig.camera_rotation = torch::stack(camera_rotation);
  rig.camera_translation = torch::stack(camera_translation);
  rig.intrinsics = torch::stack(intrinsics);
  rig.width = float(cameras[0].width);
  rig.height = float(cameras[0].height);
  rig.size = std::max(rig.width, rig.height);
  return rig;
}

// Pixels by which a flow vector and the backward flow at its end may fail to cancel.
constexpr float kFlowConsistency = 0.5f;

// What the video gives the fit, precomputed once.
struct Targets {
  torch::Tensor outside;     // [L, 1, H, W] distance to the foreground, image units
  torch::Tensor pixels;      // [L, P, 2] foreground pixel centres, pixels
  torch::Tensor has_pixels;  // [L] 1 where the frame has foreground
  torch::Tensor centroid;    // [L, 2] the foreground's centroid (x, y), pixels; 0 without any
  torch::Tensor flow;        // [L-1, 2, H, W] Farneback flow t -> t+1, pixels
  // [L-1, 1, H, W] 1 where the flow is used: foreground at least flow_margin inside the outline
  // and passing the forward-backward check.
  torch::Tensor trusted;
};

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
    const cv::Mat m = given_masks.empty()
                          ? render::foreground_mask(frames[l], o.background_threshold)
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

// The fit's silhouette and coverage terms per frame and hypothesis [L, N] of N point sets per
// frame, projected [L, N, S, 2] pixels; 0 on frames without foreground.
torch::Tensor data_terms(const Rig& rig, const Targets& targets, const OptimizeOptions& o,
                         const torch::Tensor& px) {
  const int64_t L = px.size(0), N = px.size(1), S = px.size(2);
  const torch::Tensor silhouette =
      sample(rig, targets.outside, px.reshape({L, N * S, 2})).view({L, N, S}).mean(-1);
  const int64_t P = targets.pixels.size(1);
  const torch::Tensor queries =
      targets.pixels.unsqueeze(1).expand({L, N, P, 2}).reshape({L * N, P, 2});
  const torch::Tensor flat = px.reshape({L * N, S, 2});
  const torch::Tensor near = flat.gather(
      1, nearest_indices(queries, flat).unsqueeze(-1).expand({-1, -1, 2}));  // [L * N, P, 2]
  const torch::Tensor gap = ((near - queries) / rig.size).norm(2, -1);
  const torch::Tensor coverage = (gap - o.coverage_radius / rig.size).relu().mean(-1).view({L, N});
  return (o.silhouette * silhouette + o.coverage * coverage) * targets.has_pixels.view({L, 1});
}

// Per frame and point set of projected points [L, N, S, 2], the image shift [L, N, 2] that moves
// the points' centroid onto the foreground's (0 on frames without foreground).
torch::Tensor centroid_shift(const Targets& targets, const torch::Tensor& px) {
  const int64_t L = px.size(0);
  return (targets.centroid.view({L, 1, 2}) - px.mean(2)) * targets.has_pixels.view({L, 1, 1});
}

// The world move of a point at camera depth z whose projection moves by (du, dv) pixels, plus
// `along` the camera's axis.
Eigen::Vector3f image_move_to_world(const render::Camera& camera, float du, float dv, float z,
                                    float along = 0) {
  return camera.rotation.transpose() *
         Eigen::Vector3f(du * z / camera.fx, dv * z / camera.fy, along);
}

// The surface points of the mesh posed by `motion`, per frame: [L, S, 3] world.
torch::Tensor posed_points(const Skeleton& skeleton, const SkinnedMesh& mesh, const Rig& rig,
                           const Motion& motion) {
  const int64_t S = rig.weights.size(0);
  torch::Tensor world = torch::empty({motion.frames, S, 3});
  auto w = world.accessor<float, 3>();
  for (int l = 0; l < motion.frames; ++l) {
    const Points points =
        rig.samples.place(skin_vertices(mesh, global_transforms(skeleton, motion, l)), mesh.faces);
    for (int64_t i = 0; i < S; ++i)
      for (int c = 0; c < 3; ++c) w[l][i][c] = points[size_t(i)][c];
  }
  return world;
}

// The motion of the current parameters.
Motion to_motion(const Skeleton& skeleton, const torch::Tensor& delta, const torch::Tensor& root,
                 float fps) {
  const int L = int(delta.size(0)), J = int(delta.size(1));
  Motion m = Motion::rest(skeleton, L, fps);
  const torch::Tensor d = delta.detach().contiguous(), r = root.detach().contiguous();
  auto da = d.accessor<float, 3>();
  auto ra = r.accessor<float, 2>();
  for (int l = 0; l < L; ++l) {
    m.root_translations[l] = Eigen::Vector3f(ra[l][0], ra[l][1], ra[l][2]);
    for (int j = 0; j < J; ++j) {
      const Eigen::Vector3f a(da[l][j][0], da[l][j][1], da[l][j][2]);
      const float angle = a.norm();
      const Eigen::Quaternionf offset =
          angle > 0 ? Eigen::Quaternionf(Eigen::AngleAxisf(angle, a / angle))
                    : Eigen::Quaternionf::Identity();
      m.rotation(l, j) = (skeleton.rest_local[j].rotation * offset).normalized();
    }
  }
  return m;
}

// Per frame and surface point, 1 where the point is the surface seen at its pixel in a z-buffer
// of the mesh posed with `motion` (within `kDepthTolerance`, render_views' test). [L, S]
torch::Tensor visibility(const Skeleton& skeleton, const SkinnedMesh& mesh, const Motion& motion,
                         const std::vector<render::Camera>& cameras, const Rig& rig) {
  constexpr float kDepthTolerance = 0.01f;  // normalized units, as render_views
  render::RenderMesh posed = render::to_render_mesh(mesh);
  posed.uvs.clear();  // depth only: no textures
  posed.materials.clear();
  posed.face_materials.clear();
  render::RenderOptions options;
  options.shading = false;
  render::Rasterizer rasterizer;
  torch::Tensor visible = torch::zeros({motion.frames, int64_t(rig.samples.faces.size())});
  auto a = visible.accessor<float, 2>();
  for (int l = 0; l < motion.frames; ++l) {
    const render::Camera& camera = cameras[cameras.size() == 1 ? 0 : l];
    posed.positions = skin_vertices(mesh, global_transforms(skeleton, motion, l));
    const cv::Mat& depth = rasterizer.render(posed, camera, options).depth;
    const Points points = rig.samples.place(posed.positions, mesh.faces);
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3f c = camera.to_camera(points[i]);
      if (c.z() <= options.near) continue;
      const Eigen::Vector2f px = camera.project_camera(c);
      const int x = int(std::floor(px.x())), y = int(std::floor(px.y()));
      if (x < 0 || y < 0 || x >= depth.cols || y >= depth.rows) continue;
      a[l][i] = c.z() <= depth.at<float>(y, x) + kDepthTolerance ? 1.0f : 0.0f;
    }
  }
  return visible;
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
  delta.requires_grad_(true);
  root.requires_grad_(true);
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
    const auto [linear, position] = forward_kinematics(skeleton, rig, delta, root);
    const torch::Tensor px = project(rig, skin(rig, linear, position));  // [L, S, 2] pixels
    const torch::Tensor silhouette = sample(rig, targets.outside, px).mean();
    // Coverage: each foreground pixel's distance to its nearest projected point (the nearest
    // found without gradients; the distance to it carries them, as min() would), image units.
    const torch::Tensor near =
        px.gather(1, nearest_indices(targets.pixels, px).unsqueeze(-1).expand({-1, -1, 2}));
    const torch::Tensor gap = (near - targets.pixels) / rig.size;            // [L, P, 2]
    const torch::Tensor nearest = torch::sqrt((gap * gap).sum(-1) + 1e-10);  // [L, P]
    const torch::Tensor coverage =
        ((nearest - o.coverage_radius / rig.size).relu().mean(-1) * targets.has_pixels).sum() /
        targets.has_pixels.sum().clamp_min(1);
    torch::Tensor loss = o.silhouette * silhouette + o.coverage * coverage;
    torch::Tensor flow = torch::zeros({});
    if (L > 1) {
      const torch::Tensor from = px.narrow(0, 0, L - 1), to = px.narrow(0, 1, L - 1);
      if (o.flow > 0) {
        const torch::Tensor at = from.detach();
        const torch::Tensor moved = sample(rig, targets.flow, at);  // [L-1, S, 2]
        const torch::Tensor inside = sample(rig, targets.trusted, at, true).squeeze(-1);
        const torch::Tensor weight = visible.narrow(0, 0, L - 1) * inside;  // [L-1, S]
        const torch::Tensor r = (to - from - moved) / rig.size;
        const torch::Tensor robust = torch::sqrt((r * r).sum(-1) + 1e-6) - 1e-3;
        flow = (robust * weight).sum() / weight.sum().clamp_min(1);
        loss = loss + o.flow * flow;
      }
    }
    if (L > 2) {  // second differences: steady motion costs nothing, only its changes do
      const torch::Tensor dd =
          delta.narrow(0, 2, L - 2) - 2 * delta.narrow(0, 1, L - 2) + delta.narrow(0, 0, L - 2);
      const torch::Tensor dr =
          root.narrow(0, 2, L - 2) - 2 * root.narrow(0, 1, L - 2) + root.narrow(0, 0, L - 2);
      loss = loss + o.smooth_rotation * (dd * dd).sum(-1).mean() +
             o.smooth_translation * (dr * dr).sum(-1).mean();
    }
    loss = loss + o.rest * (delta * delta).sum(-1).mean();
    adam.zero_grad();
    loss.backward();
    // Coarse to fine: the root alone first, so the limbs do not bend to make up for a figure
    // placed at the wrong depth (a local minimum the fit does not leave).
    if (step < o.root_only_fraction * o.iterations && J > 1)
      delta.mutable_grad().narrow(1, 1, J - 1).zero_();
    adam.step();
    result.silhouette = silhouette.item<double>();
    result.coverage = coverage.item<double>();
    result.flow = flow.item<double>();
  }
  result.motion = to_motion(skeleton, delta, root, fps);
  result.positions = joint_positions(skeleton, result.motion);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  return result;
}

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

  // The hypotheses: H headings x D depths, N = H * D, heading-major.
  const int H = search.headings, D = int(search.depths.size()), N = H * D;
  std::vector<float> heading(N), depth(N);
  for (int h = 0; h < H; ++h)
    for (int d = 0; d < D; ++d) {
      heading[h * D + d] = float(std::remainder(2 * M_PI * h / H, 2 * M_PI));
      depth[h * D + d] = search.depths[d];
    }
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  for (const Eigen::Vector3f& p : skeleton.rest_positions()) centre += p;
  centre /= float(J);
  const torch::Tensor c = to_tensor(centre);

  // The rest surface points [S, 3], turned [N, S, 3] (x' = x cos + z sin, z' = -x sin + z cos).
  const torch::Tensor rest_root = to_tensor(skeleton.rest_local[0].translation).view({1, 3});
  const auto [linear, position] =
      forward_kinematics(skeleton, rig, torch::zeros({1, J, 3}), rest_root);
  const torch::Tensor d = skin(rig, linear, position)[0] - c;  // [S, 3]
  const torch::Tensor cs = torch::tensor(heading).cos().view({N, 1}),
                      sn = torch::tensor(heading).sin().view({N, 1});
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
  camera.select(3, 2).add_(torch::tensor(depth).view({1, N, 1}));
  const torch::Tensor zc = camera.select(3, 2).clamp_min(1e-3);  // [L, N, S]
  const torch::Tensor k = rig.intrinsics.view({L, 1, 1, 4});
  torch::Tensor px = torch::stack({k.select(3, 0) * camera.select(3, 0) / zc + k.select(3, 2),
                                   k.select(3, 1) * camera.select(3, 1) / zc + k.select(3, 3)},
                                  -1);                      // [L, N, S, 2]
  const torch::Tensor shift = centroid_shift(targets, px);  // [L, N, 2]
  px = px + shift.unsqueeze(2);
  const torch::Tensor score = data_terms(rig, targets, o, px).contiguous();  // [L, N]
  const auto sc = score.accessor<float, 2>();

  // Viterbi over the frames: cost[l][n] the least total cost of a sequence ending in n at l.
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

  // The rest pose turned and moved per frame: the slide and depth in camera coordinates, at the
  // points' mean depth, back to the world.
  Motion motion = Motion::rest(skeleton, L, fps);
  const torch::Tensor mean_depth = zc.mean(-1);  // [L, N]
  for (int l = 0; l < L; ++l) {
    const int n = chosen[l];
    const render::Camera& cam = cameras[cameras.size() == 1 ? 0 : l];
    const float zm = mean_depth[l][n].item<float>();
    const Eigen::Quaternionf turn(Eigen::AngleAxisf(heading[n], Eigen::Vector3f::UnitY()));
    motion.rotation(l, 0) = turn * motion.rotation(l, 0);
    Eigen::Vector3f& root = motion.root_translations[size_t(l)];
    root = turn * (root - centre) + centre +
           image_move_to_world(cam, shift[l][n][0].item<float>(), shift[l][n][1].item<float>(), zm,
                               depth[n]);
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

}  // namespace skelmo::eval
