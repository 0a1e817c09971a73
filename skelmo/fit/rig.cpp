#include "skelmo/fit/rig.h"

#include <torch/torch.h>

#include <cmath>
#include <limits>

#include "skelmo/render/rasterizer.h"
#include "skelmo/render/skinned.h"

namespace skelmo::fit {

namespace F = torch::nn::functional;

namespace {

torch::Tensor to_tensor(const Eigen::Matrix3f& m) {
  torch::Tensor t = torch::empty({3, 3});
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) t[r][c] = m(r, c);
  return t;
}

// grid_sample coordinates (align_corners = false) [L, 1, S, 2] of pixel coordinates [L, S, 2].
torch::Tensor to_grid(const Rig& rig, const torch::Tensor& pixels) {
  const torch::Tensor scale = torch::tensor({2.0f / rig.width, 2.0f / rig.height});
  return (pixels * scale - 1).unsqueeze(1);
}

}  // namespace

torch::Tensor to_tensor(const Eigen::Vector3f& v) {
  return torch::tensor({v.x(), v.y(), v.z()});
}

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

namespace {

// Queries handled together: the inner loop runs across them, which the compiler vectorizes (a
// loop across points with a running argmin does not).
constexpr int64_t kQueryBlock = 32;

// The nearest of S points `x` [S, 2] to each of kQueryBlock queries `qx`, `qy`: the first index
// of least squared distance, and that distance. One clone per instruction set: the default
// build targets baseline x86-64.
__attribute__((target_clones("avx512f", "avx2", "default"))) void nearest_in_block(
    const float* qx, const float* qy, const float* x, int64_t S, int32_t* index, float* squared) {
  float best[kQueryBlock];
  int32_t at[kQueryBlock];
  for (int64_t i = 0; i < kQueryBlock; ++i) best[i] = std::numeric_limits<float>::infinity();
  for (int64_t i = 0; i < kQueryBlock; ++i) at[i] = 0;
  for (int64_t k = 0; k < S; ++k) {
    const float px = x[2 * k], py = x[2 * k + 1];
    for (int64_t i = 0; i < kQueryBlock; ++i) {
      const float dx = px - qx[i], dy = py - qy[i], d = dx * dx + dy * dy;
      const bool closer = d < best[i];
      best[i] = closer ? d : best[i];
      at[i] = closer ? int32_t(k) : at[i];
    }
  }
  for (int64_t i = 0; i < kQueryBlock; ++i) index[i] = at[i], squared[i] = best[i];
}

}  // namespace

Nearest nearest_points(const torch::Tensor& queries, const torch::Tensor& points) {
  const torch::Tensor q = queries.detach().to(torch::kFloat).contiguous(),
                      x = points.detach().to(torch::kFloat).contiguous();
  const int64_t L = q.size(0), P = q.size(1), S = x.size(1);
  TORCH_CHECK(x.size(0) == L && q.size(2) == 2 && x.size(2) == 2 && S < (int64_t(1) << 31),
              "nearest_points: queries ", q.sizes(), " and points ", x.sizes(),
              " must be [L, P, 2] and [L, S, 2]");
  Nearest out{torch::zeros({L, P}, torch::kInt64), torch::full({L, P}, INFINITY)};
  if (S == 0 || P == 0) return out;
  const float* qd = q.data_ptr<float>();
  const float* xd = x.data_ptr<float>();
  int64_t* od = out.index.data_ptr<int64_t>();
  float* sd = out.squared_distance.data_ptr<float>();
  const int64_t blocks = (P + kQueryBlock - 1) / kQueryBlock;
  at::parallel_for(0, L * blocks, 4, [&](int64_t begin, int64_t end) {
    float qx[kQueryBlock], qy[kQueryBlock], squared[kQueryBlock];
    int32_t index[kQueryBlock];
    for (int64_t b = begin; b < end; ++b) {
      const int64_t l = b / blocks, p0 = (b % blocks) * kQueryBlock;
      const int64_t n = std::min(kQueryBlock, P - p0);
      for (int64_t i = 0; i < kQueryBlock; ++i) {  // a short last block repeats its last query
        const float* a = qd + (l * P + p0 + std::min(i, n - 1)) * 2;
        qx[i] = a[0], qy[i] = a[1];
      }
      nearest_in_block(qx, qy, xd + l * S * 2, S, index, squared);
      for (int64_t i = 0; i < n; ++i)
        od[l * P + p0 + i] = index[i], sd[l * P + p0 + i] = squared[i];
    }
  });
  return out;
}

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

torch::Tensor sample_at(const Rig& rig, const torch::Tensor& images, const torch::Tensor& pixels,
                        bool nearest) {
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
Eigen::Vector3f image_move_to_world(const render::Camera& camera, float du, float dv, float z,
                                    float along) {
  return camera.rotation.transpose() *
         Eigen::Vector3f(du * z / camera.fx, dv * z / camera.fy, along);
}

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

}  // namespace skelmo::fit
